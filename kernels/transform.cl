/* Stage 1, vertex transform: object space to clip space and to eye-relative world space, normals to world
 * space by the inverse transpose, and for Gouraud shading the per-vertex colour.
 * Build options: METHOD_GOURAUD (light each vertex), plus lighting.h's. */
#include "lighting.h"

/* The first three rows of a row-major matrix applied to p, w = 0 */
float4 row_transform(const __global float4 *rows, float4 p)
{
    return (float4)(dot(rows[0], p), dot(rows[1], p), dot(rows[2], p), 0.0f);
}

__kernel void transform_vertices(int n_vertices,
                                 __global const float4 *positions,   /* recentred object space, w = 1 */
                                 __global const float4 *normals,     /* object space, unit or zero */
                                 __global const int *vertex_mesh,
                                 __global const mesh_xform_t *xforms,
                                 __global const material_t *materials,
                                 __global const light_t *lights, int n_lights,
                                 __global float4 *clip_out,
                                 __global float4 *world_out,         /* eye-relative world position */
                                 __global float4 *normal_out,        /* unit world normal; w = 0: none */
                                 __global float4 *color_out)         /* Gouraud: clamped colour; w = 0: none */
{
    int i = get_global_id(0);
    if (i >= n_vertices)
        return;
    int mesh = vertex_mesh[i];
    __global const mesh_xform_t *xf = &xforms[mesh];
    float4 p = positions[i];

    float4 clip = row_transform(xf->mvp, p);
    clip.w = dot(xf->mvp[3], p);
    clip_out[i] = clip;
    float4 world = row_transform(xf->model, p);
    world_out[i] = world;

    float4 n = row_transform(xf->normal, (float4)(normals[i].xyz, 0.0f));
    float n_len = LENGTH(n.xyz);
    /* a vertex normal with no direction is marked (w = 0): later stages use the face normal of the
     * triangle being drawn, which this per-vertex stage cannot know */
    int has_normal = n_len > 0.0f;
    n = has_normal ? (float4)(n.xyz / n_len, 1.0f) : (float4)(0.0f);
    normal_out[i] = n;

#ifdef METHOD_GOURAUD
    float4 color = (float4)(0.0f);
    if (has_normal) {
        surface_lanes s = uniform_surface(&materials[mesh]);
        color = float4_of(clamp3(illuminate(uniform3(world), uniform3(n), &s, lights, n_lights), 0, 1), 1.0f);
    }
    color_out[i] = color;
#endif
}
