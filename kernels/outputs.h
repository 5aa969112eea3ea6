/* The per-pixel outputs besides colour (docs/outputs.md), read from the tile's visibility buffer: each is the
 * nearest fragment's at the pixel centre, the one the colour shows. Each output is a plane of `planes`, of one
 * int per pixel of the drawn region (three, interleaved, for a vector), at the plane index its build option
 * gives, so that only what the frame asks for is computed and written:
 *   OUTPUT_DEPTH, OUTPUT_NORMAL, OUTPUT_POSITION, OUTPUT_BARYCENTRICS: floats, stored by their bits;
 *   OUTPUT_TRIANGLE_ID, OUTPUT_MESH_ID, OUTPUT_MASK: ints.
 * FACE_NORMALS: the normal output is the face normal (flat shading's), else the interpolated vertex normal,
 * renormalized, as Phong shading lights with it. samples.h defines PER_PIXEL_OUTPUTS from these. */
#ifndef CLSHADE_OUTPUTS_H
#define CLSHADE_OUTPUTS_H

#include "hints.h"
#include "inputs.h"
#include "tile.h"

#define INFINITY_BITS 0x7f800000   /* +inf as int bits: -cl-fast-relaxed-math may assume no float is infinite */

/* Writes v's components at pixel `pixel` of the vector output whose planes start at int `base`. */
void store_vector(__global int *planes, int base, int pixel, float3 v)
{
    planes[base + 3 * pixel] = as_int(v.x);
    planes[base + 3 * pixel + 1] = as_int(v.y);
    planes[base + 3 * pixel + 2] = as_int(v.z);
}

/* The outputs of tile pixel (r, c), which is pixel `pixel` of the region's n_pixels. */
void write_pixel_outputs(const tile_t *tile, int r, int c, const shading_inputs_t *in, __global int *planes,
                         int pixel, int n_pixels)
{
    int t = tile->tri[r].s[c];
    int mesh = -1, depth_bits = INFINITY_BITS;
    float3 normal = (float3)0.0f, position = normal, bary = normal;
    if (t >= 0) {
        int4 f = in->faces[t];
        mesh = f.w;
#ifdef INTERPOLATES
        float w = tile->weight[r].s[c];
        float b1 = tile->b1_sum[r].s[c] / w, b2 = tile->b2_sum[r].s[c] / w;
        bary = (float3)(1.0f - b1 - b2, b1, b2);
        float3 relative = bary.x * in->vertices[f.x].position.xyz + bary.y * in->vertices[f.y].position.xyz +
                          bary.z * in->vertices[f.z].position.xyz;
        depth_bits = as_int(dot(relative, in->view_axis.xyz));
        /* the eye-relative point keeps a scene far from the origin precise; the eye's low part goes in first,
         * while the sum is small, so that the world point is rounded to float32 about once */
        position = (relative + in->eye_low.xyz) + in->eye_high.xyz;
#endif
#ifdef OUTPUT_NORMAL
        float4 face_n = in->tri_normals[t];
#ifdef FACE_NORMALS
        normal = face_n.xyz;
#else
        float4 n[3];
        vertex_normals(in, f, face_n, n);
        float3 blended = bary.x * n[0].xyz + bary.y * n[1].xyz + bary.z * n[2].xyz;
        float len = length(blended);
        /* opposite vertex normals can interpolate to zero length: the face normal, as the shading falls back */
        normal = len > 0.0f ? blended / len : face_n.xyz;
#endif
#endif
    }
#ifdef OUTPUT_DEPTH
    planes[OUTPUT_DEPTH * n_pixels + pixel] = depth_bits;
#endif
#ifdef OUTPUT_NORMAL
    store_vector(planes, OUTPUT_NORMAL * n_pixels, pixel, normal);
#endif
#ifdef OUTPUT_POSITION
    store_vector(planes, OUTPUT_POSITION * n_pixels, pixel, position);
#endif
#ifdef OUTPUT_BARYCENTRICS
    store_vector(planes, OUTPUT_BARYCENTRICS * n_pixels, pixel, bary);
#endif
#ifdef OUTPUT_TRIANGLE_ID
    planes[OUTPUT_TRIANGLE_ID * n_pixels + pixel] = t;
#endif
#ifdef OUTPUT_MESH_ID
    planes[OUTPUT_MESH_ID * n_pixels + pixel] = mesh;
#endif
#ifdef OUTPUT_MASK
    planes[OUTPUT_MASK * n_pixels + pixel] = t >= 0;
#endif
}

/* The outputs of the tile's pixels [x_first, x_last] x [y_first, y_last] of the region */
ALWAYS_INLINE void write_outputs(const tile_t *tile, int x_first, int y_first, int x_last, int y_last,
                                 const shading_inputs_t *in, __global int *planes)
{
    int n_pixels = in->region_size.x * in->region_size.y;
    for (int row = y_first; row <= y_last; ++row)
        for (int x = x_first; x <= x_last; ++x)
            write_pixel_outputs(tile, LAYER_ROW(CENTER_LAYER, row - y_first), x - x_first, in, planes,
                                row * in->region_size.x + x, n_pixels);
}

#endif
