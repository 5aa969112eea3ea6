/* Stage 5, shading: one work-item per pixel reads the visibility buffer and colours the pixel once, however deep
 * the overdraw was. Flat and Gouraud take their colours from the earlier stages; Phong shading interpolates
 * the normal and position, renormalizes and lights per fragment.
 * Build options: METHOD_FLAT | METHOD_GOURAUD | METHOD_PHONG, RENORMALIZE, OUTPUT_UCHAR, plus lighting.h's. */
#include "lighting.h"

/* The image is packed RGB, three values a pixel, as the host returns it: no alpha to read back or strip. */
#ifdef OUTPUT_UCHAR
typedef uchar channel_t;
/* the PNG's 8-bit value: value * 255 rounded to nearest */
#define STORE(c) vstore3(convert_uchar3_sat_rte((c) * 255.0f), pixel, image)
#else
typedef float channel_t;
#define STORE(c) vstore3((c), pixel, image)
#endif

#ifndef METHOD_FLAT
/* A vertex's normal, or where it has none (w = 0) the face normal of the triangle being drawn. */
real3 vertex_normal(float4 n, float4 face_n)
{
    return to_real3(n.w > 0.0f ? n.xyz : face_n.xyz);
}
#endif

__kernel void shade_pixels(int n_pixels,
                           __global const int *vis_tri,
                           __global const float2 *vis_bary,
                           __global const int4 *faces,
                           __global const float4 *world,
                           __global const float4 *normals,
                           __global const float4 *vertex_colors,
                           __global const float4 *tri_normals,
                           __global const float4 *tri_colors,
                           __global const material_t *materials,
                           __global const light_t *lights, int n_lights,
                           float4 background,
                           __global channel_t *image)
{
    int pixel = get_global_id(0);
    if (pixel >= n_pixels)
        return;
    int t = vis_tri[pixel];
    if (t < 0) {
        STORE(background.xyz);
        return;
    }
#ifdef METHOD_FLAT
    STORE(tri_colors[t].xyz);
#else
    int4 f = faces[t];
    float2 b12 = vis_bary[pixel];
    real3 b = (real3)((real)1 - (real)b12.x - (real)b12.y, (real)b12.x, (real)b12.y);
    float4 face_n = tri_normals[t];
    __global const material_t *m = &materials[f.w];
    int v[3] = {f.x, f.y, f.z};
#ifdef METHOD_GOURAUD
    real3 c[3];
    for (int k = 0; k < 3; ++k) {
        float4 vc = vertex_colors[v[k]];
        /* w = 0: the vertex has no normal of its own; light it with this triangle's face normal */
        c[k] = vc.w > 0.0f ? to_real3(vc.xyz)
                           : clamp(illuminate(to_real3(world[v[k]].xyz), to_real3(face_n.xyz), m, lights,
                                              n_lights), (real)0, (real)1);
    }
    real3 color = b.x * c[0] + b.y * c[1] + b.z * c[2];
#else
    real3 p = b.x * to_real3(world[v[0]].xyz) + b.y * to_real3(world[v[1]].xyz) + b.z * to_real3(world[v[2]].xyz);
    real3 n = b.x * vertex_normal(normals[v[0]], face_n) + b.y * vertex_normal(normals[v[1]], face_n) +
              b.z * vertex_normal(normals[v[2]], face_n);
    real n_len = LENGTH(n);
    /* opposite vertex normals can interpolate to zero length: fall back to the face normal */
    if (!(n_len > 0))
        n = to_real3(face_n.xyz);
#ifdef RENORMALIZE
    else
        n /= n_len;
#endif
    real3 color = illuminate(p, n, m, lights, n_lights);
#endif
    STORE(convert_float3(clamp(color, (real)0, (real)1)));
#endif
}
