/* Stage 1, vertex transform: object space to clip space and to eye-relative world space, normals to world
 * space by the inverse transpose. Gouraud shading's vertex colours follow in light.cl.
 * Build options: MATH_FAST. */
#include "types.h"
#include "precision.h"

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
                                 __global float4 *clip_out,
                                 __global float4 *world_out,         /* eye-relative world position */
                                 __global float4 *normal_out)        /* unit world normal; w = 0: none */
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
    normal_out[i] = n_len > 0.0f ? (float4)(n.xyz / n_len, 1.0f) : (float4)(0.0f);
}
