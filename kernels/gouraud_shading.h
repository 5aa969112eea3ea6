/* Gouraud shading: the vertices' colours, lit per vertex by the light stage (light.cl), blended by each pixel's
 * perspective-correct barycentrics. */
#ifndef CLSHADE_GOURAUD_SHADING_H
#define CLSHADE_GOURAUD_SHADING_H

#include "inputs.h"
#include "interpolate.h"
#include "lighting.h"

/* The colours of triangle t (faces f) where some vertex has no normal, so no colour from the light stage
 * (w = 0): such a vertex is lit here with the face normal. The barycentrics come as three lanes, not their
 * struct: the compiler may inline this call, and a struct by value would then stop Oclgrind (shade.h). */
vec3_lanes blend_unlit_vertices(int t, int4 f, real_lanes b0, real_lanes b1, real_lanes b2,
                                const shading_inputs_t *in)
{
    int vertex[3] = {f.x, f.y, f.z};
    surface_lanes s = uniform_surface(&in->materials[f.w]);
    vec3_lanes c[3];
    for (int v = 0; v < 3; ++v) {
        float4 lit = in->lit_colors[vertex[v]];
        c[v] = lit.w > 0.0f ? uniform3(lit)
                            : clamp3(illuminate(uniform3(in->vertices[vertex[v]].position),
                                                uniform3(in->tri_normals[t]), &s, in->lights, in->n_lights,
                                                in->view_axis), 0, 1);
    }
    barycentrics_lanes b = {b0, b1, b2};
    return blend3(c[0], c[1], c[2], &b);
}

ALWAYS_INLINE void gouraud_shading(const tile_t *tile, int r, int c, int_lanes tri_lanes, mask_lanes drawn,
                                   vec3_lanes *color, const shading_inputs_t *in)
{
    const int *tri = &tile->tri[r].s[c];
    barycentrics_lanes b = pixel_barycentrics(tile, r, c);
    vec3_lanes colors = *color;
    for (int k = 0; k < LANES; ++k) {
        if (!starts_run(tri, k))
            continue;
        int t = tri[k];
        int4 f = in->faces[t];
        float4 c0 = in->lit_colors[f.x], c1 = in->lit_colors[f.y], c2 = in->lit_colors[f.z];
        vec3_lanes blended = c0.w > 0.0f && c1.w > 0.0f && c2.w > 0.0f
                                 ? blend3(uniform3(c0), uniform3(c1), uniform3(c2), &b)
                                 : blend_unlit_vertices(t, f, b.b0, b.b1, b.b2, in);
        colors = select3(colors, blended, MASK_OF_INT(tri_lanes == t));
    }
    *color = colors;
}

#define METHOD_SHADING gouraud_shading
/* its colouring is short: a call per LANES pixels would cost more than the work */
#define SHADE_PIXELS_INLINING ALWAYS_INLINE

#endif
