/* Stage 5, shading: each work-item colours LANES consecutive pixels from the visibility buffer, each pixel
 * once, however deep the overdraw was. Flat and Gouraud take their colours from the earlier stages; Phong
 * shading interpolates the normal and position, renormalizes and lights per fragment. The fragments' data
 * are gathered pixel by pixel, then lit LANES at a time in vector lanes.
 * Build options: LANES (pixels per work-item), METHOD_FLAT | METHOD_GOURAUD | METHOD_PHONG, RENORMALIZE,
 * OUTPUT_UCHAR, plus lighting.h's. */
#include "lighting.h"

/* The image is packed RGB, three values a pixel, as the host returns it: no alpha to read back or strip.
 * A work-item's LANES pixels are 3 * LANES consecutive values, written as three aligned vectors; the host pads
 * the image buffer to whole work-items and reads back only the image. */
#ifdef OUTPUT_UCHAR
typedef WITH_LANES(uchar) channel_lanes;
/* the PNG's 8-bit value: value * 255 rounded to nearest (even on ties), saturated; rint() rather than a
 * convert_*_sat_rte(), which PoCL emulates in about 25 instructions */
#define CHANNEL_LANES(v) \
    WITH_LANES(convert_uchar)(WITH_LANES(convert_int)(clamp(rint((v) * 255.0f), 0.0f, 255.0f)))
#else
typedef WITH_LANES(float) channel_lanes;
#define CHANNEL_LANES(v) (v)
#endif

void store_pixels(__global channel_lanes *image, int group, const float rgb[3 * LANES])
{
    for (int c = 0; c < 3; ++c)
        image[3 * group + c] = CHANNEL_LANES(WITH_LANES(vload)(c, rgb));
}

void put_rgb(float3 c, int k, float rgb[3 * LANES])
{
    rgb[3 * k] = c.x;
    rgb[3 * k + 1] = c.y;
    rgb[3 * k + 2] = c.z;
}

#ifndef METHOD_FLAT
/* Per-lane arrays of three components, one element per lane. */
typedef real lane_vec3[3][LANES];

vec3_lanes load3(const lane_vec3 a)
{
    vec3_lanes v = {LOAD_LANES(a[0]), LOAD_LANES(a[1]), LOAD_LANES(a[2])};
    return v;
}

void put3(real3 v, int k, lane_vec3 a)
{
    a[0][k] = v.x;
    a[1][k] = v.y;
    a[2][k] = v.z;
}

/* Each lane's material: a single load when the lanes share one (one mesh, or most pixels of several). */
surface_lanes lane_surfaces(const int material[LANES], __global const material_t *materials)
{
    int shared = 1;
    for (int k = 1; k < LANES; ++k)
        shared &= material[k] == material[0];
    if (shared)
        return uniform_surface(&materials[material[0]]);
    lane_vec3 ambient, kd, ks;
    real exponent[LANES];
    for (int k = 0; k < LANES; ++k) {
        __global const material_t *m = &materials[material[k]];
        put3(to_real3(m->ambient.xyz), k, ambient);
        put3(to_real3(m->kd.xyz), k, kd);
        put3(to_real3(m->ks.xyz), k, ks);
#ifdef MODEL_BLINN
        exponent[k] = m->beta;
#else
        exponent[k] = m->alpha;
#endif
    }
    surface_lanes s = {load3(ambient), load3(kd), load3(ks), LOAD_LANES(exponent)};
    return s;
}

/* Each lane's face normal, gathered only where some lane needs it (a vertex or an interpolated normal without
 * a direction); background lanes take triangle 0's. */
vec3_lanes lane_face_normals(const int tri[LANES], __global const float4 *tri_normals)
{
    lane_vec3 face_normal;
    for (int k = 0; k < LANES; ++k)
        put3(to_real3(tri_normals[max(tri[k], 0)].xyz), k, face_normal);
    return load3(face_normal);
}
#endif

__kernel void shade_pixels(int n_pixels,
                           __global const int *vis_tri,
                           __global const float *vis_b1,
                           __global const float *vis_b2,
                           __global const int4 *faces,
                           __global const float4 *world,
                           __global const float4 *normals,
                           __global const float4 *vertex_colors,
                           __global const float4 *tri_normals,
                           __global const float4 *tri_colors,
                           __global const material_t *materials,
                           __global const light_t *lights, int n_lights,
                           float4 background,
                           __global channel_lanes *image)
{
    int first = get_global_id(0) * LANES;
    if (first >= n_pixels)
        return;
    int count = min(LANES, n_pixels - first);
    int tri[LANES];
    int drawn = 0;
    for (int k = 0; k < LANES; ++k) {
        tri[k] = k < count ? vis_tri[first + k] : -1;
        drawn |= tri[k] >= 0;
    }
    float rgb[3 * LANES];
    if (!drawn) {
        for (int k = 0; k < LANES; ++k)
            put_rgb(background.xyz, k, rgb);
        store_pixels(image, get_global_id(0), rgb);
        return;
    }
#ifdef METHOD_FLAT
    for (int k = 0; k < LANES; ++k)
        put_rgb(tri[k] >= 0 ? tri_colors[tri[k]].xyz : background.xyz, k, rgb);
#else
    /* background lanes gather a harmless fragment: triangle 0's first vertex, lit and then discarded */
    int material[LANES];
#ifdef METHOD_GOURAUD
    real weight[3][LANES];
    lane_vec3 color_sum;
    int unlit_vertices = 0;   /* some vertex has no colour (no normal): lit here with the face normal */
#else
    lane_vec3 position, normal;
#endif
    for (int k = 0; k < LANES; ++k) {
        int t = max(tri[k], 0);
        int4 f = faces[t];
        real b1 = tri[k] >= 0 ? vis_b1[first + k] : 0, b2 = tri[k] >= 0 ? vis_b2[first + k] : 0;
        real3 b = (real3)((real)1 - b1 - b2, b1, b2);
        material[k] = f.w;
#ifdef METHOD_GOURAUD
        weight[0][k] = b.x;
        weight[1][k] = b.y;
        weight[2][k] = b.z;
        float4 c0 = vertex_colors[f.x], c1 = vertex_colors[f.y], c2 = vertex_colors[f.z];
        /* w = 0: no colour (0 here), the vertex is lit below */
        put3(b.x * to_real3(c0.xyz) + b.y * to_real3(c1.xyz) + b.z * to_real3(c2.xyz), k, color_sum);
        unlit_vertices |= c0.w == 0.0f || c1.w == 0.0f || c2.w == 0.0f;
#else
        put3(b.x * to_real3(world[f.x].xyz) + b.y * to_real3(world[f.y].xyz) + b.z * to_real3(world[f.z].xyz),
             k, position);
        float4 n0 = normals[f.x], n1 = normals[f.y], n2 = normals[f.z];
        if (n0.w == 0.0f || n1.w == 0.0f || n2.w == 0.0f) {
            /* a vertex without a normal (w = 0) takes the face normal of the triangle being drawn */
            float4 face_n = tri_normals[t];
            n0 = n0.w > 0.0f ? n0 : face_n;
            n1 = n1.w > 0.0f ? n1 : face_n;
            n2 = n2.w > 0.0f ? n2 : face_n;
        }
        put3(b.x * to_real3(n0.xyz) + b.y * to_real3(n1.xyz) + b.z * to_real3(n2.xyz), k, normal);
#endif
    }
#ifdef METHOD_GOURAUD
    vec3_lanes color = load3(color_sum);
    if (unlit_vertices) {
        vec3_lanes face_n = lane_face_normals(tri, tri_normals);
        surface_lanes s = lane_surfaces(material, materials);
        for (int v = 0; v < 3; ++v) {
            lane_vec3 vertex_position;
            real unlit_weight[LANES];
            for (int k = 0; k < LANES; ++k) {
                int4 f = faces[max(tri[k], 0)];
                int vertex = v == 0 ? f.x : v == 1 ? f.y : f.z;
                put3(to_real3(world[vertex].xyz), k, vertex_position);
                unlit_weight[k] = vertex_colors[vertex].w == 0.0f ? weight[v][k] : 0;
            }
            real_lanes w = LOAD_LANES(unlit_weight);
            if (!ANY(w > 0))
                continue;
            vec3_lanes c = clamp3(illuminate(load3(vertex_position), face_n, &s, lights, n_lights), 0, 1);
            color = select3(color, add3(color, scale3(c, w)), w > 0);
        }
    }
#else
    surface_lanes s = lane_surfaces(material, materials);
    vec3_lanes n = load3(normal);
    real_lanes n_len = length3(n);
    /* opposite vertex normals can interpolate to zero length: fall back to the face normal */
    mask_lanes no_direction = !(n_len > 0);
#ifdef RENORMALIZE
    n = div3(n, n_len);
#endif
    if (ANY(no_direction))
        n = select3(n, lane_face_normals(tri, tri_normals), no_direction);
    vec3_lanes color = illuminate(load3(position), n, &s, lights, n_lights);
#endif
    color = clamp3(color, 0, 1);
    real r[LANES], g[LANES], b[LANES];
    STORE_LANES(color.x, r);
    STORE_LANES(color.y, g);
    STORE_LANES(color.z, b);
    for (int k = 0; k < LANES; ++k)
        put_rgb(tri[k] >= 0 ? (float3)((float)r[k], (float)g[k], (float)b[k]) : background.xyz, k, rgb);
#endif
    store_pixels(image, get_global_id(0), rgb);
}
