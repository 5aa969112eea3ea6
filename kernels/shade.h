/* Stage 5, shading, run by the raster stage at the end of each tile: each pixel of the tile's visibility
 * buffer is coloured once, however deep the overdraw was. Flat and Gouraud take their colours from the earlier
 * stages; Phong shading interpolates the normal and position, renormalizes and lights per fragment.
 * A tile row is shaded LANES pixels at a time in vector lanes. The pixels of a run of lanes that show one
 * triangle share its vertices, so each run loads them once and interpolates for all its lanes together: a few
 * runs per LANES pixels, instead of a gather per pixel.
 * Build options: LANES (4 or 8), METHOD_FLAT | METHOD_GOURAUD | METHOD_PHONG, RENORMALIZE, OUTPUT_UCHAR, plus
 * lighting.h's. */
#ifndef CLSHADE_SHADE_H
#define CLSHADE_SHADE_H

#include "hints.h"
#include "lighting.h"
#include "rounding.h"

typedef WITH_LANES(float) float_lanes;
#ifdef CLSHADE_FP64
#define REAL_OF_FLOAT(v) WITH_LANES(convert_double)(v)
#define FLOAT_OF_REAL(v) WITH_LANES(convert_float)(v)
#else
#define REAL_OF_FLOAT(v) (v)
#define FLOAT_OF_REAL(v) (v)
#endif

/* The scene's data a fragment is shaded from: the transform and setup stages' outputs, and the materials and
 * lights. */
typedef struct {
    __global const int4 *faces;
    __global const float4 *world;
    __global const float4 *normals;
    __global const float4 *vertex_colors;
    __global const float4 *tri_normals;
    __global const float4 *tri_colors;
    __global const material_t *materials;
    __global const light_t *lights;
    int n_lights;
    float4 background;
} shading_inputs_t;

/* The image is packed RGB, three values a pixel, as the host returns it (no alpha to read back or strip), in
 * rows padded to whole LANES pixels. */
#ifdef OUTPUT_UCHAR
typedef uchar channel;
/* The PNG's 8-bit value: value * 255 saturated, then rounded as rounding.h does; in [0, 255] + 2^23 the float's
 * low mantissa bits are the rounded value, so its bits minus 2^23's are the integer, with no conversion. */
int_lanes channel_lanes(float_lanes v)
{
    return WITH_LANES(as_int)(clamp(v * 255.0f, 0.0f, 255.0f) + ROUNDING_BIAS) - as_int(ROUNDING_BIAS);
}

/* Writes the colours of the LANES pixels from `first` on (a multiple of LANES in a padded row). Each lane's
 * three values are packed into the first three bytes of an int, so that interleaving them is a byte shuffle of
 * each four pixels' ints, rather than a three-way swizzle of separate channels (three times the instructions). */
void store_pixels(__global channel *image, int first, float_lanes r, float_lanes g, float_lanes b)
{
#ifdef __ENDIAN_LITTLE__
    int_lanes rgb = channel_lanes(r) | channel_lanes(g) << 8 | channel_lanes(b) << 16;
#else
    int_lanes rgb = channel_lanes(r) << 24 | channel_lanes(g) << 16 | channel_lanes(b) << 8;
#endif
    /* LANES pixels are 3 LANES bytes, and rows are whole LANES pixels: `out` is aligned to LANES bytes */
#if LANES == 8
    __global uchar8 *out = (__global uchar8 *)(image + 3 * first);
    uchar16 lo = as_uchar16(rgb.lo), hi = as_uchar16(rgb.hi);
    out[0] = (uchar8)(lo.s0, lo.s1, lo.s2, lo.s4, lo.s5, lo.s6, lo.s8, lo.s9);
    out[1] = (uchar8)(lo.sa, lo.sc, lo.sd, lo.se, hi.s0, hi.s1, hi.s2, hi.s4);
    out[2] = (uchar8)(hi.s5, hi.s6, hi.s8, hi.s9, hi.sa, hi.sc, hi.sd, hi.se);
#else
    __global uchar4 *out = (__global uchar4 *)(image + 3 * first);
    uchar16 bytes = as_uchar16(rgb);
    out[0] = bytes.s0124;
    out[1] = bytes.s5689;
    out[2] = bytes.sacde;
#endif
}
#else
typedef float channel;

/* Writes the colours of the LANES pixels from `first` on (a multiple of LANES in a padded row), interleaved
 * R, G, B, by component swizzles rather than through memory. */
void store_pixels(__global channel *image, int first, float_lanes r, float_lanes g, float_lanes b)
{
    __global float_lanes *out = (__global float_lanes *)(image + 3 * first);
#if LANES == 8
    out[0] = (float_lanes)(r.s0, g.s0, b.s0, r.s1, g.s1, b.s1, r.s2, g.s2);
    out[1] = (float_lanes)(b.s2, r.s3, g.s3, b.s3, r.s4, g.s4, b.s4, r.s5);
    out[2] = (float_lanes)(g.s5, b.s5, r.s6, g.s6, b.s6, r.s7, g.s7, b.s7);
#else
    out[0] = (float_lanes)(r.s0, g.s0, b.s0, r.s1);
    out[1] = (float_lanes)(g.s1, b.s1, r.s2, g.s2);
    out[2] = (float_lanes)(b.s2, r.s3, g.s3, b.s3);
#endif
}
#endif

#ifdef METHOD_FLAT
/* The flat colours of triangles tri[k], a load a lane and no branch (the background's lanes load triangle 0's,
 * unused). The runs of lanes that show one triangle, which the other methods share their vertices over, would
 * save little for one load and mispredict: frames took 3-4 % longer that way. */
vec3_lanes flat_colors(const int tri[LANES], const shading_inputs_t *in)
{
    float4 c[LANES];
    for (int k = 0; k < LANES; ++k)
        c[k] = in->tri_colors[max(tri[k], 0)];
#if LANES == 8
    vec3_lanes colors = {(real_lanes)(c[0].x, c[1].x, c[2].x, c[3].x, c[4].x, c[5].x, c[6].x, c[7].x),
                         (real_lanes)(c[0].y, c[1].y, c[2].y, c[3].y, c[4].y, c[5].y, c[6].y, c[7].y),
                         (real_lanes)(c[0].z, c[1].z, c[2].z, c[3].z, c[4].z, c[5].z, c[6].z, c[7].z)};
#else
    vec3_lanes colors = {(real_lanes)(c[0].x, c[1].x, c[2].x, c[3].x),
                         (real_lanes)(c[0].y, c[1].y, c[2].y, c[3].y),
                         (real_lanes)(c[0].z, c[1].z, c[2].z, c[3].z)};
#endif
    return colors;
}
#else
/* The vertices' values blended by the lanes' barycentrics. */
vec3_lanes blend3(vec3_lanes v0, vec3_lanes v1, vec3_lanes v2, real_lanes b0, real_lanes b1, real_lanes b2)
{
    return add3(add3(scale3(v0, b0), scale3(v1, b1)), scale3(v2, b2));
}

#ifdef METHOD_GOURAUD
/* Gouraud colours of triangle t (faces f) where some vertex has no normal, so no colour from the light stage
 * (w = 0): such a vertex is lit here with the face normal. */
vec3_lanes blend_unlit_vertices(int t, int4 f, real_lanes b0, real_lanes b1, real_lanes b2,
                                const shading_inputs_t *in)
{
    int vertex[3] = {f.x, f.y, f.z};
    surface_lanes s = uniform_surface(&in->materials[f.w]);
    vec3_lanes c[3];
    for (int v = 0; v < 3; ++v) {
        float4 lit = in->vertex_colors[vertex[v]];
        c[v] = lit.w > 0.0f ? uniform3(lit)
                            : clamp3(illuminate(uniform3(in->world[vertex[v]]), uniform3(in->tri_normals[t]), &s,
                                                in->lights, in->n_lights), 0, 1);
    }
    return blend3(c[0], c[1], c[2], b0, b1, b2);
}
#else
vec3_lanes select_float4(vec3_lanes a, float4 b, mask_lanes mask)
{
    return select3(a, uniform3(b), mask);
}

surface_lanes select_surface(surface_lanes a, surface_lanes b, mask_lanes mask)
{
    surface_lanes s = {select3(a.ambient, b.ambient, mask), select3(a.kd, b.kd, mask), select3(a.ks, b.ks, mask),
                       SELECT(a.exponent, b.exponent, mask)};
    return s;
}
#endif
#endif

/* shade_pixels() is inlined into the raster stage's loop for flat and Gouraud shading, whose colouring is short:
 * the call per LANES pixels cost Gouraud frames 2-5 %. Phong's is long: inlined, its frames took 1-2 % longer
 * (7-12 % while illuminate() was a call of its own). */
#ifdef METHOD_PHONG
#define SHADE_PIXELS_INLINING
#else
#define SHADE_PIXELS_INLINING ALWAYS_INLINE
#endif

/* Colours LANES pixels of a tile row, triangle tri[k] (-1: the background), and stores them from pixel `first`
 * on. Gouraud and Phong take the pixels' perspective-correct barycentrics undivided, b1 = b1_sum[k] / weight[k]
 * and b2 likewise: dividing here does it once a pixel, not once for every triangle that meets the pixel's row. */
SHADE_PIXELS_INLINING void shade_pixels(const int tri[LANES],
#ifndef METHOD_FLAT
                  const float b1_sum[LANES], const float b2_sum[LANES], const float weight[LANES],
#endif
                  const shading_inputs_t *in, __global channel *image, int first)
{
    int_lanes tri_lanes = WITH_LANES(vload)(0, tri);
    mask_lanes drawn = MASK_OF_INT(tri_lanes >= 0);
    vec3_lanes color = uniform3(in->background);
    if (ANY(drawn)) {
#ifndef METHOD_FLAT
        float_lanes w = WITH_LANES(vload)(0, weight);
        real_lanes b1 = REAL_OF_FLOAT(WITH_LANES(vload)(0, b1_sum) / w);
        real_lanes b2 = REAL_OF_FLOAT(WITH_LANES(vload)(0, b2_sum) / w);
        real_lanes b0 = 1 - b1 - b2;
#endif
#ifdef METHOD_PHONG
        /* the background's lanes are lit too, from zeros, and then not used */
        vec3_lanes position = splat3(0), normal = position, face_normal = position;
        surface_lanes s;
        int first_material = -1;
#endif
#ifdef METHOD_FLAT
        color = select3(color, flat_colors(tri, in), drawn);
#else
        /* a triangle seen again after another (A B A) is shaded again, to the same values */
        for (int k = 0; k < LANES; ++k) {
            int t = tri[k];
            if (t < 0 || (k > 0 && t == tri[k - 1]))
                continue;
            mask_lanes run = MASK_OF_INT(tri_lanes == t);
            int4 f = in->faces[t];
#ifdef METHOD_GOURAUD
            float4 c0 = in->vertex_colors[f.x], c1 = in->vertex_colors[f.y], c2 = in->vertex_colors[f.z];
            vec3_lanes blended = c0.w > 0.0f && c1.w > 0.0f && c2.w > 0.0f
                                     ? blend3(uniform3(c0), uniform3(c1), uniform3(c2), b0, b1, b2)
                                     : blend_unlit_vertices(t, f, b0, b1, b2, in);
            color = select3(color, blended, run);
#else
            if (first_material < 0) {
                first_material = f.w;
                s = uniform_surface(&in->materials[f.w]);
            } else if (f.w != first_material) {
                s = select_surface(s, uniform_surface(&in->materials[f.w]), run);
            }
            float4 n[3] = {in->normals[f.x], in->normals[f.y], in->normals[f.z]};
            float4 face_n = in->tri_normals[t];
            /* a vertex without a normal (w = 0) takes the face normal of the triangle being drawn */
            for (int v = 0; v < 3; ++v)
                n[v] = n[v].w > 0.0f ? n[v] : face_n;
            vec3_lanes p = blend3(uniform3(in->world[f.x]), uniform3(in->world[f.y]), uniform3(in->world[f.z]), b0,
                                  b1, b2);
            position = select3(position, p, run);
            normal = select3(normal, blend3(uniform3(n[0]), uniform3(n[1]), uniform3(n[2]), b0, b1, b2), run);
            face_normal = select_float4(face_normal, face_n, run);
#endif
        }
#endif
#ifdef METHOD_PHONG
        real_lanes n_len = length3(normal);
        /* opposite vertex normals can interpolate to zero length: fall back to the face normal */
        mask_lanes no_direction = !(n_len > 0);
#ifdef RENORMALIZE
        normal = div3(normal, n_len);
#endif
        normal = select3(normal, face_normal, no_direction);
        color = select3(color, illuminate(position, normal, &s, in->lights, in->n_lights), drawn);
#endif
        color = clamp3(color, 0, 1);
    }
    store_pixels(image, first, FLOAT_OF_REAL(color.x), FLOAT_OF_REAL(color.y), FLOAT_OF_REAL(color.z));
}

#endif
