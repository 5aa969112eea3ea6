/* Stage 2, triangle setup: per triangle, its world face normal, the flat colour (flat shading), culling,
 * clipping, and the fixed-point screen triangles the raster stage bins and scans.
 * Build options: METHOD_FLAT, CULL_BACK, plus lighting.h's. */
#include "lighting.h"
#include "clip.h"

#define SUBPIXEL 256.0f   /* the contract allows snapping to a grid no coarser than 1/256 pixel */

/* Writes one fan triangle (v0, v_a, v_b) of the clipped polygon; returns 0 when it covers nothing. */
inline int make_raster_tri(const clip_polygon_t *poly, int a, int b, int tri, int width, int height,
                           raster_tri_t *out)
{
    int idx[3] = {0, a, b};
    long X[3], Y[3];
    float z[3], inv_w[3];
    for (int k = 0; k < 3; ++k) {
        float4 c = poly->pos[idx[k]];
        inv_w[k] = 1.0f / c.w;
        float xs = (c.x * inv_w[k] + 1.0f) * (0.5f * width);
        float ys = (1.0f - c.y * inv_w[k]) * (0.5f * height);   /* NDC y = +1 is the top row */
        X[k] = convert_long_rte(xs * SUBPIXEL);
        Y[k] = convert_long_rte(ys * SUBPIXEL);
        z[k] = 0.5f * (c.z * inv_w[k] + 1.0f);
    }
    /* in y-down coordinates a counter-clockwise (front-facing) triangle has negative signed area */
    long area2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area2 == 0)
        return 0;           /* zero area on screen: no pixel */
#ifdef CULL_BACK
    if (area2 > 0)
        return 0;           /* clockwise on screen: a back face */
#endif
    /* the raster stage wants positive area: a front face swaps two vertices */
    int i1 = area2 < 0 ? 2 : 1, i2 = area2 < 0 ? 1 : 2;
    out->x = (int4)((int)X[0], (int)X[i1], (int)X[i2], 0);
    out->y = (int4)((int)Y[0], (int)Y[i1], (int)Y[i2], 0);
    out->z = (float4)(z[0], z[i1], z[i2], 0.0f);
    out->inv_w = (float4)(inv_w[0], inv_w[i1], inv_w[i2], 0.0f);
    out->bary[0] = poly->bary[idx[0]];
    out->bary[1] = poly->bary[idx[i1]];
    out->bary[2] = poly->bary[idx[i2]];
    out->tri = tri;
    return 1;
}

__kernel void setup_triangles(int n_tris,
                              __global const int4 *faces,            /* vertex indices, .w = mesh index */
                              __global const float4 *clip,
                              __global const float4 *world,
                              __global const float4 *face_normals,   /* object space, unit or zero */
                              __global const mesh_xform_t *xforms,
                              __global const material_t *materials,
                              __global const light_t *lights, int n_lights,
                              int width, int height, float guard_x, float guard_y,
                              __global raster_tri_t *raster_tris,    /* n_tris slots, then the overflow */
                              __global volatile int *overflow_count, int overflow_capacity,
                              __global float4 *tri_normal_out,       /* unit world face normal */
                              __global float4 *tri_color_out)        /* flat shading's colour */
{
    int t = get_global_id(0);
    if (t >= n_tris)
        return;
    int4 f = faces[t];
    __global const mesh_xform_t *xf = &xforms[f.w];
    raster_tris[t].tri = -1;

    float4 n_obj = (float4)(face_normals[t].xyz, 0.0f);
    float3 n = (float3)(dot(xf->normal[0], n_obj), dot(xf->normal[1], n_obj), dot(xf->normal[2], n_obj));
    float n_len = length(n);
    if (!(n_len > 0.0f))
        return;             /* zero area in space: covers no pixel */
    n /= n_len;
    tri_normal_out[t] = (float4)(n, 0.0f);

#ifdef METHOD_FLAT
    /* lit at the original triangle's centroid, also when the near plane clips it */
    float3 centroid = (world[f.x].xyz + world[f.y].xyz + world[f.z].xyz) / 3.0f;
    real3 color = illuminate(to_real3(centroid), to_real3(n), &materials[f.w], lights, n_lights);
    tri_color_out[t] = (float4)(convert_float3(clamp(color, (real)0, (real)1)), 1.0f);
#endif

    float4 c[3] = {clip[f.x], clip[f.y], clip[f.z]};
    if (c[0].z > c[0].w && c[1].z > c[1].w && c[2].z > c[2].w)
        return;             /* wholly beyond the far plane */
    clip_polygon_t poly = clip_triangle(c, guard_x, guard_y);

    /* the fan's first triangle takes this triangle's slot, the rest go to the overflow area */
    int slot = t;
    for (int k = 1; k + 1 < poly.count; ++k) {
        raster_tri_t rt;
        if (!make_raster_tri(&poly, k, k + 1, t, width, height, &rt))
            continue;
        if (slot < 0) {
            int extra = atomic_inc(overflow_count);
            if (extra >= overflow_capacity)
                continue;   /* the host sees the count pass the capacity, grows the area and redoes the frame */
            slot = n_tris + extra;
        }
        raster_tris[slot] = rt;
        slot = -1;
    }
}
