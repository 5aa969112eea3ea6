/* Homogeneous clipping of one triangle (Sutherland-Hodgman) against the near plane and a guard band.
 * The guard band keeps snapped screen coordinates below 2^21 pixels, so that the raster stage's 64-bit edge
 * functions cannot overflow; it lies far outside the image, so it never moves a covered pixel. Far and the
 * image's sides are not clipped: the raster stage discards depth > 1 and scissors to the image. */
#ifndef CLSHADE_CLIP_H
#define CLSHADE_CLIP_H

/* 3 vertices, each of 5 planes adds at most one */
#define CLIP_MAX_VERTICES 8
#define CLIP_PLANES 5

typedef struct {
    float4 pos[CLIP_MAX_VERTICES];    /* clip space */
    float4 bary[CLIP_MAX_VERTICES];   /* barycentrics in the original triangle (.xyz) */
    int count;
} clip_polygon_t;

/* Signed distance to plane `plane` (inside when >= 0). guard_x and guard_y are the band's half-widths in NDC. */
float plane_distance(float4 c, int plane, float guard_x, float guard_y)
{
    switch (plane) {
    case 0: return c.z + c.w;            /* near: z_ndc >= -1 */
    case 1: return guard_x * c.w - c.x;
    case 2: return guard_x * c.w + c.x;
    case 3: return guard_y * c.w - c.y;
    default: return guard_y * c.w + c.y;
    }
}

/* Puts the crossing point exactly on the plane (clip z = -w on the near plane), so that the window depth a
 * clipped vertex gets is 0 up to the rounding of z / w, and no guard-band vertex strays past the band. */
float4 snap_to_plane(float4 c, int plane, float guard_x, float guard_y)
{
    switch (plane) {
    case 0: c.z = -c.w; break;
    case 1: c.x = guard_x * c.w; break;
    case 2: c.x = -guard_x * c.w; break;
    case 3: c.y = guard_y * c.w; break;
    default: c.y = -guard_y * c.w; break;
    }
    return c;
}

/* The clipped polygon of a triangle that is not inside every plane (setup.cl's lanes_place()), written to *poly
 * (not returned: a struct copy costs more than the clipping); count < 3 when nothing is left. */
void clip_triangle(const float4 c[3], float guard_x, float guard_y, clip_polygon_t *poly)
{
    poly->count = 3;
    for (int k = 0; k < 3; ++k) {
        poly->pos[k] = c[k];
        poly->bary[k] = (float4)((float)(k == 0), (float)(k == 1), (float)(k == 2), 0.0f);
    }
    for (int plane = 0; plane < CLIP_PLANES && poly->count >= 3; ++plane) {
        clip_polygon_t out;
        out.count = 0;
        for (int k = 0; k < poly->count; ++k) {
            int next = k + 1 == poly->count ? 0 : k + 1;
            float d_a = plane_distance(poly->pos[k], plane, guard_x, guard_y);
            float d_b = plane_distance(poly->pos[next], plane, guard_x, guard_y);
            int in_a = d_a >= 0.0f, in_b = d_b >= 0.0f;
            /* each plane adds at most one vertex to a convex polygon; the bound also holds should rounding
             * make a sliver's distances change sign more often */
            if (in_a && out.count < CLIP_MAX_VERTICES) {
                out.pos[out.count] = poly->pos[k];
                out.bary[out.count] = poly->bary[k];
                out.count++;
            }
            if (in_a != in_b && out.count < CLIP_MAX_VERTICES) {
                /* interpolate from the inside vertex, so that the two triangles sharing this edge make the
                 * same crossing point whichever way round they list it: the clipped edge stays watertight */
                int in = in_a ? k : next, out_v = in_a ? next : k;
                float d_in = in_a ? d_a : d_b, d_out = in_a ? d_b : d_a;
                float t = d_in / (d_in - d_out);
                float4 p = poly->pos[in] + t * (poly->pos[out_v] - poly->pos[in]);
                out.pos[out.count] = snap_to_plane(p, plane, guard_x, guard_y);
                out.bary[out.count] = poly->bary[in] + t * (poly->bary[out_v] - poly->bary[in]);
                out.count++;
            }
        }
        *poly = out;
    }
}

#endif
