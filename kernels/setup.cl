/* Stage 2, triangle setup: per triangle, its world face normal, culling, clipping, and the fixed-point screen
 * triangles the raster stage scans, each counted in the tiles it may cover (the first half of binning, done
 * here while the triangle is at hand).
 * Build options: CULL_BACK, TILE_W, TILE_H, MATH_FAST. */
#include "precision.h"
#include "clip.h"
#include "bin.h"

#define SUBPIXEL 256.0f   /* the contract allows snapping to a grid no coarser than 1/256 pixel */

/* The clipped polygon on the 1/256-pixel grid of the drawn region: the image, or a crop of it whose top-left
 * pixel is `origin` (the same grid shifted by whole pixels, so a crop's pixels are the full image's bits). */
typedef struct {
    long x[CLIP_MAX_VERTICES], y[CLIP_MAX_VERTICES];
    float z[CLIP_MAX_VERTICES], inv_w[CLIP_MAX_VERTICES];
} screen_polygon_t;

void to_screen(const clip_polygon_t *poly, int image_width, int image_height, int2 origin,
                      screen_polygon_t *out)
{
    for (int k = 0; k < poly->count; ++k) {
        float4 c = poly->pos[k];
        float inv_w = 1.0f / c.w;
        float xs = (c.x * inv_w + 1.0f) * (0.5f * image_width);
        float ys = (1.0f - c.y * inv_w) * (0.5f * image_height);   /* NDC y = +1 is the top row */
        out->x[k] = convert_long_rte(xs * SUBPIXEL) - 256L * origin.x;
        out->y[k] = convert_long_rte(ys * SUBPIXEL) - 256L * origin.y;
        out->z[k] = 0.5f * (c.z * inv_w + 1.0f);
        out->inv_w[k] = inv_w;
    }
}

/* Twice the signed area of fan piece (0, a, b), y down: below 2^61 inside the guard band */
long fan_area2(const screen_polygon_t *s, int a, int b)
{
    return (s->x[a] - s->x[0]) * (s->y[b] - s->y[0]) - (s->x[b] - s->x[0]) * (s->y[a] - s->y[0]);
}

/* Fan piece (0, a, b) as the raster stage wants it: positive area, so a front face swaps its last two. Its
 * vertices' barycentrics go to *bary where clipping made it. */
raster_tri_t make_raster_tri(const clip_polygon_t *poly, const screen_polygon_t *s, int a, int b, int tri,
                             piece_bary_t *bary)
{
    int swapped = fan_area2(s, a, b) < 0;
    if (swapped) {
        int t = a;
        a = b;
        b = t;
    }
    /* a + b: distinct for each piece of the fan (a = k, b = k + 1 in either order), and above 0 */
    int piece = poly->clipped ? a + b : -swapped;
    raster_tri_t rt;
    rt.x = (int4)((int)s->x[0], (int)s->x[a], (int)s->x[b], tri);
    rt.y = (int4)((int)s->y[0], (int)s->y[a], (int)s->y[b], piece);
    rt.z = (float4)(s->z[0], s->z[a], s->z[b], 0.0f);
    rt.inv_w = (float4)(s->inv_w[0], s->inv_w[a], s->inv_w[b], 0.0f);
    bary->vertex[0] = poly->bary[0];
    bary->vertex[1] = poly->bary[a];
    bary->vertex[2] = poly->bary[b];
    return rt;
}

__kernel void setup_triangles(int n_tris,
                              __global const int4 *faces,            /* vertex indices, .w = mesh index */
                              __global const float4 *clip,
                              __global const float4 *face_normals,   /* object space, unit or zero */
                              __global const mesh_xform_t *xforms,
                              int image_width, int image_height, int2 origin,
                              int width, int height, int tiles_x,    /* the drawn region and its tiles */
                              float guard_x, float guard_y,
                              __global raster_tri_t *raster_tris,    /* n_tris slots, then the overflow */
                              __global piece_bary_t *piece_barys,    /* a clipped piece's, at its slot */
                              __global volatile int *overflow_count, int overflow_capacity,
                              __global volatile int *tile_counters,  /* triangles per tile */
                              __global float4 *tri_normal_out)       /* unit world face normal; .w: 1 where
                                                                      * some of the triangle is drawn, else 0 */
{
    int t = get_global_id(0);
    if (t >= n_tris)
        return;
    int4 f = faces[t];
    __global const mesh_xform_t *xf = &xforms[f.w];
    RT_TRI(raster_tris[t]) = -1;

    float4 n_obj = (float4)(face_normals[t].xyz, 0.0f);
    float3 n = (float3)(dot(xf->normal[0], n_obj), dot(xf->normal[1], n_obj), dot(xf->normal[2], n_obj));
    float n_len = LENGTH(n);
    if (!(n_len > 0.0f)) {
        tri_normal_out[t] = (float4)0.0f;
        return;             /* zero area in space: covers no pixel */
    }
    n /= n_len;
    tri_normal_out[t] = (float4)(n, 0.0f);

    float4 c[3] = {clip[f.x], clip[f.y], clip[f.z]};
    if (c[0].z > c[0].w && c[1].z > c[1].w && c[2].z > c[2].w)
        return;             /* wholly beyond the far plane */
    clip_polygon_t poly;
    clip_triangle(c, guard_x, guard_y, &poly);
    if (poly.count < 3)
        return;
    screen_polygon_t screen;
    to_screen(&poly, image_width, image_height, origin, &screen);

    /* facing is the whole polygon's: in y-down coordinates a counter-clockwise (front) face has negative area */
    long area2 = 0;
    for (int k = 1; k + 1 < poly.count; ++k)
        area2 += fan_area2(&screen, k, k + 1);
    if (area2 == 0)
        return;             /* zero area on screen: no pixel */
#ifdef CULL_BACK
    if (area2 > 0)
        return;             /* clockwise on screen: a back face */
#endif

    /* the fan's first triangle takes this triangle's slot, the rest go to the overflow area */
    int slot = t;
    for (int k = 1; k + 1 < poly.count; ++k) {
        long piece = fan_area2(&screen, k, k + 1);
        /* a piece of zero area covers nothing; one folded over by snapping (its orientation against the
         * polygon's) would cover pixels twice */
        if (piece == 0 || (piece > 0) != (area2 > 0))
            continue;
        piece_bary_t bary;
        raster_tri_t rt = make_raster_tri(&poly, &screen, k, k + 1, t, &bary);
        int4 pixels = covered_pixel_range(bounding_box(&rt), width, height);
        if (pixels.x > pixels.z || pixels.y > pixels.w)
            continue;       /* no pixel centre of the region in its bounding box: nothing to bin or scan */
        if (slot < 0) {
            int extra = atomic_inc(overflow_count);
            if (extra >= overflow_capacity)
                continue;   /* the host sees the count pass the capacity, grows the area and redoes the frame */
            slot = n_tris + extra;
        }
        raster_tris[slot] = rt;
        if (poly.clipped)
            piece_barys[slot] = bary;
        bin_triangle(&rt, pixels, slot, tiles_x, 0, tile_counters, 0, 0);
        slot = -1;
    }
    if (slot < 0)
        tri_normal_out[t].w = 1.0f;
}
