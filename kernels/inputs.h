/* The buffers a tile's pixels are coloured from (and its per-pixel outputs computed from): the transform,
 * light and setup stages' outputs, and the materials and lights. */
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
    float4 view_axis;
    float4 eye_high, eye_low;
    int2 region_size;
} shading_inputs_t;

/* The normals triangle t's vertices (faces f) are shaded with: a vertex without one (w = 0) takes the face
 * normal of the triangle being drawn, face_n. */
void vertex_normals(const shading_inputs_t *in, int4 f, float4 face_n, float4 n[3])
{
    n[0] = in->vertices[f.x].normal;
    n[1] = in->vertices[f.y].normal;
    n[2] = in->vertices[f.z].normal;
    for (int v = 0; v < 3; ++v)
        n[v] = n[v].w > 0.0f ? n[v] : face_n;
}

#endif
