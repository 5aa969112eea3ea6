/* Stage 4, rasterization: scanline traversal of each binned triangle's rows inside a tile, with a depth test,
 * into a visibility buffer (the original triangle index and its perspective-correct barycentrics per pixel).
 * One work-item per row of a tile, so tiles and rows run in parallel and none writes another's pixels.
 * Build options: TILE_W, TILE_H; COVERAGE_COUNT: a debug output instead, how many screen triangles cover each
 * pixel centre (no depth test), written to vis_tri, so that watertightness can be tested directly. */
#include "raster_tri.h"

/* floor(a / b) and ceil(a / b) for b > 0: C's division truncates toward zero */
inline long floor_div(long a, long b)
{
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

inline long ceil_div(long a, long b)
{
    return -floor_div(-a, b);
}

/* Narrows [*lo, *hi] to the pixels of row centre py inside edge e: E(i) = k - 256 dy i, covered when
 * E(i) + bias >= 0, solved exactly for i. */
inline void clip_span(const edge_t *e, long py, long *lo, long *hi)
{
    long k = edge_value(e, PIXEL_CENTER(0), py) + e->bias;
    long step = 256 * e->dy;
    if (step == 0) {
        if (k < 0)
            *hi = *lo - 1;      /* a horizontal edge with this row outside it */
    } else if (step > 0) {
        *hi = min(*hi, floor_div(k, step));
    } else {
        *lo = max(*lo, ceil_div(-k, -step));
    }
}

__kernel void rasterize_tiles(__global const raster_tri_t *raster_tris,
                              __global const int *tile_offsets,   /* tile t's list is [offsets[t], offsets[t+1]) */
                              __global const int *tile_lists,
                              int width, int height, int tiles_x,
                              __global int *vis_tri,              /* original triangle index, -1: background */
                              __global float2 *vis_bary)          /* barycentrics 1 and 2; 0 is 1 - both */
{
    int gid = get_global_id(0);
    int tile = gid / TILE_H;
    int row = tile / tiles_x * TILE_H + gid % TILE_H;
    int x_first = tile % tiles_x * TILE_W;
    if (row >= height)
        return;
    int x_last = min(x_first + TILE_W, width) - 1;
    long py = PIXEL_CENTER(row);

    /* depth 2 is beyond every accepted fragment (window depth <= 1) */
    float best_z[TILE_W];
    int best_tri[TILE_W], best_slot[TILE_W];
    for (int i = 0; i < TILE_W; ++i) {
        best_z[i] = 2.0f;
        best_tri[i] = -1;
        best_slot[i] = -1;
#ifdef COVERAGE_COUNT
        best_tri[i] = 0;    /* the count */
#endif
    }

    for (int k = tile_offsets[tile]; k < tile_offsets[tile + 1]; ++k) {
        int slot = tile_lists[k];
        raster_tri_t rt = raster_tris[slot];
        edge_t e[3];
        triangle_edges(&rt, e);
        long lo = x_first, hi = x_last;
        clip_span(&e[0], py, &lo, &hi);
        clip_span(&e[1], py, &lo, &hi);
        clip_span(&e[2], py, &lo, &hi);
        if (lo > hi)
            continue;
        float area2 = (float)(edge_value(&e[0], rt.x.x, rt.y.x));
        float3 z_over_area = rt.z.xyz / area2;
        for (long i = lo; i <= hi; ++i) {
            long px = PIXEL_CENTER(i);
            /* window depth is affine on screen: the screen-space barycentric blend of the vertices' */
            float z = (float)edge_value(&e[0], px, py) * z_over_area.x +
                      (float)edge_value(&e[1], px, py) * z_over_area.y +
                      (float)edge_value(&e[2], px, py) * z_over_area.z;
            int at = (int)(i - x_first);
#ifdef COVERAGE_COUNT
            best_tri[at] += z <= 1.0f;
#else
            /* nearest wins, the lower triangle index on exact ties; nothing beyond far */
            if (z <= 1.0f && (z < best_z[at] || (z == best_z[at] && rt.tri < best_tri[at]))) {
                best_z[at] = z;
                best_tri[at] = rt.tri;
                best_slot[at] = slot;
            }
#endif
        }
    }

    for (int x = x_first; x <= x_last; ++x) {
        int at = x - x_first;
        int pixel = row * width + x;
        vis_tri[pixel] = best_tri[at];
        if (best_slot[at] < 0)
            continue;
        raster_tri_t rt = raster_tris[best_slot[at]];
        edge_t e[3];
        triangle_edges(&rt, e);
        long px = PIXEL_CENTER(x);
        /* perspective-correct: blend the vertices' original-triangle barycentrics weighted by 1/w */
        float3 q = (float3)((float)edge_value(&e[0], px, py), (float)edge_value(&e[1], px, py),
                            (float)edge_value(&e[2], px, py)) * rt.inv_w.xyz;
        float3 bary = (q.x * rt.bary[0].xyz + q.y * rt.bary[1].xyz + q.z * rt.bary[2].xyz) / (q.x + q.y + q.z);
        vis_bary[pixel] = bary.yz;
    }
}
