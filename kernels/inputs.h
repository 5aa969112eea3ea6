/* The buffers a tile's pixels are coloured from: the transform, light and setup stages' outputs, and the
 * materials and lights. */
#ifndef CLSHADE_INPUTS_H
#define CLSHADE_INPUTS_H

#include "types.h"

typedef struct {
    __global const int4 *faces;           /* vertex indices, .w = mesh index */
    __global const shading_vertex_t *vertices;
    __global const float4 *tri_normals;   /* unit world face normals */
    __global const float4 *lit_colors;    /* the light stage's: per vertex (Gouraud) or per triangle (flat) */
    __global const material_t *materials;
    __global const light_t *lights;
    /* frame_params_t's, copied by value as setup's are (setup.cl says why) */
    int n_lights;
    int row_pitch;
    float4 background;
} shading_inputs_t;

#endif
