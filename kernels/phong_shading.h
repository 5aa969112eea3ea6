/* Phong shading: the vertices' normals and positions blended by each pixel's perspective-correct barycentrics,
 * the normal renormalized, and the pixel lit. */
#ifndef CLSHADE_PHONG_SHADING_H
#define CLSHADE_PHONG_SHADING_H

/* per-pixel lighting is the whole of the work: a call would pass its lane vectors through the stack */
#define ILLUMINATE_INLINING ALWAYS_INLINE

#include "hints.h"
#include "inputs.h"
#include "interpolate.h"
#include "lighting.h"

surface_lanes select_surface(surface_lanes a, surface_lanes b, mask_lanes mask)
{
    surface_lanes s = {select3(a.ambient, b.ambient, mask), select3(a.kd, b.kd, mask), select3(a.ks, b.ks, mask),
                       SELECT(a.exponent, b.exponent, mask)};
    return s;
}

/* The background's lanes are lit too, from zeros, and then not used. */
ALWAYS_INLINE void phong_shading(const tile_t *tile, int r, int c, int_lanes tri_lanes, mask_lanes drawn,
                                 vec3_lanes *color, const shading_inputs_t *in)
{
    const int *tri = &tile->tri[r].s[c];
    barycentrics_lanes b = pixel_barycentrics(tile, r, c);
    vec3_lanes position = splat3(0), normal = position, face_normal = position;
    surface_lanes s;
    int first_material = -1;
    for (int k = 0; k < LANES; ++k) {
        if (!starts_run(tri, k))
            continue;
        int t = tri[k];
        mask_lanes run = MASK_OF_INT(tri_lanes == t);
        int4 f = in->faces[t];
        if (first_material < 0) {
            first_material = f.w;
            s = uniform_surface(&in->materials[f.w]);
        } else if (f.w != first_material) {
            s = select_surface(s, uniform_surface(&in->materials[f.w]), run);
        }
        __global const shading_vertex_t *v0 = &in->vertices[f.x], *v1 = &in->vertices[f.y], *v2 = &in->vertices[f.z];
        float4 face_n = in->tri_normals[t], n[3];
        vertex_normals(in, f, face_n, n);
        vec3_lanes p = blend3(uniform3(v0->position), uniform3(v1->position), uniform3(v2->position), &b);
        position = select3(position, p, run);
        normal = select3(normal, blend3(uniform3(n[0]), uniform3(n[1]), uniform3(n[2]), &b), run);
        face_normal = select3(face_normal, uniform3(face_n), run);
    }
    real_lanes n_len = length3(normal);
    /* opposite vertex normals can interpolate to zero length: fall back to the face normal */
    mask_lanes no_direction = !(n_len > 0);
#ifdef RENORMALIZE
    normal = div3(normal, n_len);
#endif
    normal = select3(normal, face_normal, no_direction);
    *color = select3(*color, illuminate(position, normal, &s, in->lights, in->n_lights, in->view_axis),
                     drawn);
}

#define METHOD_SHADING phong_shading
/* long: a call per LANES pixels costs less than inlining it into the traversal loop (docs/performance.md) */
#define SHADE_PIXELS_INLINING

#endif
