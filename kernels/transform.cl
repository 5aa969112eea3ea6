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

__kernel void transform_vertices(frame_params_t frame,
                                 __global const float4 *object_positions,   /* recentred, w = 1 */
                                 __global const float4 *object_normals,     /* unit or zero */
                                 __global const int *vertex_mesh,
                                 __global const mesh_xform_t *xforms,
                                 __global float4 *clip,
                                 __global shading_vertex_t *vertices)
{
    int i = get_global_id(0);
    if (i >= frame.n_vertices)
        return;
    __global const mesh_xform_t *xf = &xforms[vertex_mesh[i]];
    float4 p = object_positions[i];

    float4 clip_position = row_transform(xf->mvp, p);
    clip_position.w = dot(xf->mvp[3], p);
    clip[i] = clip_position;
    shading_vertex_t vertex;
    vertex.position = row_transform(xf->model, p);
    float4 n = row_transform(xf->normal, (float4)(object_normals[i].xyz, 0.0f));
    float n_len = LENGTH(n.xyz);
    /* a vertex normal with no direction is marked (w = 0): later stages use the face normal of the
     * triangle being drawn, which this per-vertex stage cannot know */
    vertex.normal = n_len > 0.0f ? (float4)(n.xyz / n_len, 1.0f) : (float4)(0.0f);
    vertices[i] = vertex;
}
