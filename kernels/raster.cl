/* Stage 4, rasterization: scanline traversal of each binned triangle's rows inside a tile, with a depth test,
 * into a visibility buffer (the original triangle index and its perspective-correct barycentrics per pixel).
 * One work-item per tile, its depths in private memory: tiles run in parallel and none writes another's
 * pixels. Each triangle is walked only over the tile rows its bounding box spans, its edge functions stepped
 * from row to row.
 * Build options: TILE_W, TILE_H; COVERAGE_COUNT: a debug output instead, how many screen triangles cover each
 * pixel centre (no depth test), written to vis_tri, so that watertightness can be tested directly. */
#include "raster_tri.h"

/* Narrows [*lo, *hi] to the pixels i of one row inside an edge: E(i) + bias = k - step i >= 0, with k the
 * biased edge value at pixel 0 of the row. A float quotient (k times the triangle's 1 / step) places the
 * bound, exact integer tests settle it: where the bound falls inside the image (below 2^14) float's 24 bits
 * put it within a pixel, and a bound outside the span is clamped to it before any test. */
void clip_span(long k, long step, float inv_step, long *lo, long *hi)
{
    if (step == 0) {
        if (k < 0)
            *hi = *lo - 1;      /* a horizontal edge with this row outside it */
        return;
    }
    float bound = (float)k * inv_step;
    if (step > 0) {             /* covered up to the bound: the last covered i in [lo - 1, hi] */
        long c = bound < (float)(*lo - 1) ? *lo - 1 : bound > (float)*hi ? *hi : (long)floor(bound);
        while (c >= *lo && k - step * c < 0)
            c--;
        while (c < *hi && k - step * (c + 1) >= 0)
            c++;
        *hi = c;
    } else {                    /* covered from the bound on: the first covered i in [lo, hi + 1] */
        long c = bound > (float)(*hi + 1) ? *hi + 1 : bound < (float)*lo ? *lo : (long)ceil(bound);
        while (c <= *hi && k - step * c < 0)
            c++;
        while (c > *lo && k - step * (c - 1) >= 0)
            c--;
        *lo = c;
    }
}

__kernel void rasterize_tiles(__global const raster_tri_t *raster_tris,
                              __global const int *tile_offsets,   /* tile t's list is [offsets[t], offsets[t+1]) */
                              __global const int *tile_lists,
                              int width, int height, int tiles_x, int n_tiles,
                              __global int *vis_tri,              /* original triangle index, -1: background */
                              __global float2 *vis_bary)          /* barycentrics 1 and 2; 0 is 1 - both */
{
    int tile = get_global_id(0);
    if (tile >= n_tiles)
        return;
    int x_first = tile % tiles_x * TILE_W, y_first = tile / tiles_x * TILE_H;
    int x_last = min(x_first + TILE_W, width) - 1, y_last = min(y_first + TILE_H, height) - 1;

    /* depth 2 is beyond every accepted fragment (window depth <= 1) */
    float best_z[TILE_H][TILE_W];
    int best_tri[TILE_H][TILE_W], best_slot[TILE_H][TILE_W], best_piece[TILE_H][TILE_W];
    for (int r = 0; r < TILE_H; ++r) {
        for (int c = 0; c < TILE_W; ++c) {
            best_z[r][c] = 2.0f;
            best_slot[r][c] = -1;
            best_piece[r][c] = 0;
#ifdef COVERAGE_COUNT
            best_tri[r][c] = 0;     /* the count */
#else
            best_tri[r][c] = -1;
#endif
        }
    }

    for (int k = tile_offsets[tile]; k < tile_offsets[tile + 1]; ++k) {
        int slot = tile_lists[k];
        raster_tri_t rt = raster_tris[slot];
        edge_t e[3];
        triangle_edges(&rt, e);
        int row_first = max(y_first, first_center(min(min(rt.y.x, rt.y.y), rt.y.z)));
        int row_last = min(y_last, last_center(max(max(rt.y.x, rt.y.y), rt.y.z), height));
        /* biased edge values at pixel 0 of the first row; each row down adds 256 dx */
        long k_row[3], step[3];
        float inv_step[3];
        for (int j = 0; j < 3; ++j) {
            k_row[j] = edge_value(&e[j], PIXEL_CENTER(0), PIXEL_CENTER(row_first)) + e[j].bias;
            step[j] = 256 * e[j].dy;
            inv_step[j] = step[j] != 0 ? 1.0f / (float)step[j] : 0.0f;
        }
        float area2 = (float)(edge_value(&e[0], rt.x.x, rt.y.x));
        float3 z_over_area = rt.z.xyz / area2;
        for (int row = row_first; row <= row_last; ++row) {
            long lo = x_first, hi = x_last;
            clip_span(k_row[0], step[0], inv_step[0], &lo, &hi);
            clip_span(k_row[1], step[1], inv_step[1], &lo, &hi);
            clip_span(k_row[2], step[2], inv_step[2], &lo, &hi);
            /* the unbiased edge values at the span's first pixel, stepped exactly along it */
            long e0 = k_row[0] - e[0].bias - step[0] * lo, e1 = k_row[1] - e[1].bias - step[1] * lo,
                 e2 = k_row[2] - e[2].bias - step[2] * lo;
            for (long i = lo; i <= hi; ++i, e0 -= step[0], e1 -= step[1], e2 -= step[2]) {
                /* window depth is affine on screen: the screen-space barycentric blend of the vertices' */
                float z = (float)e0 * z_over_area.x + (float)e1 * z_over_area.y + (float)e2 * z_over_area.z;
                int r = row - y_first, c = (int)(i - x_first);
#ifdef COVERAGE_COUNT
                best_tri[r][c] += z <= 1.0f;
#else
                /* nearest wins, the lower triangle index on exact ties, then the earlier piece of one clipped
                 * triangle (pieces never overlap but where snapping folded one away): never the list order,
                 * which is the scheduling's; nothing beyond far */
                if (z <= 1.0f && (z < best_z[r][c] ||
                                  (z == best_z[r][c] && (rt.tri < best_tri[r][c] ||
                                                         (rt.tri == best_tri[r][c] && rt.piece < best_piece[r][c]))))) {
                    best_piece[r][c] = rt.piece;
                    best_z[r][c] = z;
                    best_tri[r][c] = rt.tri;
                    best_slot[r][c] = slot;
                }
#endif
            }
            for (int j = 0; j < 3; ++j)
                k_row[j] += 256 * e[j].dx;
        }
    }

    for (int row = y_first; row <= y_last; ++row) {
        long py = PIXEL_CENTER(row);
        for (int x = x_first; x <= x_last; ++x) {
            int r = row - y_first, c = x - x_first;
            int pixel = row * width + x;
            vis_tri[pixel] = best_tri[r][c];
            if (best_slot[r][c] < 0)
                continue;
            raster_tri_t rt = raster_tris[best_slot[r][c]];
            edge_t e[3];
            triangle_edges(&rt, e);
            long px = PIXEL_CENTER(x);
            /* perspective-correct: blend the vertices' original-triangle barycentrics weighted by 1/w */
            float3 q = (float3)((float)edge_value(&e[0], px, py), (float)edge_value(&e[1], px, py),
                                (float)edge_value(&e[2], px, py)) * rt.inv_w.xyz;
            float3 bary = (q.x * rt.bary[0].xyz + q.y * rt.bary[1].xyz + q.z * rt.bary[2].xyz) /
                          (q.x + q.y + q.z);
            vis_bary[pixel] = bary.yz;
        }
    }
}
