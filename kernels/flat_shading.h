/* Flat shading: each pixel takes its triangle's colour, lit once per triangle by the light stage (light.cl) at
 * its centroid with its face normal. */
#ifndef CLSHADE_FLAT_SHADING_H
#define CLSHADE_FLAT_SHADING_H

#include "hints.h"
#include "inputs.h"
#include "lanes.h"
#include "tile.h"

/* A load a lane and no branch (the background's lanes load triangle 0's colour, unused): sharing the load over
 * runs of one triangle, as the other methods share their vertices, saves little for one load and mispredicts. */
ALWAYS_INLINE void flat_shading(const tile_t *tile, int r, int c, int_lanes tri, mask_lanes drawn,
                                vec3_lanes *color, const shading_inputs_t *in)
{
    float4 lit[LANES];
    for (int k = 0; k < LANES; ++k)
        lit[k] = in->lit_colors[max(tile->tri[r].s[c + k], 0)];
#if LANES == 8
    vec3_lanes colors = {(real_lanes)(lit[0].x, lit[1].x, lit[2].x, lit[3].x, lit[4].x, lit[5].x, lit[6].x, lit[7].x),
                         (real_lanes)(lit[0].y, lit[1].y, lit[2].y, lit[3].y, lit[4].y, lit[5].y, lit[6].y, lit[7].y),
                         (real_lanes)(lit[0].z, lit[1].z, lit[2].z, lit[3].z, lit[4].z, lit[5].z, lit[6].z, lit[7].z)};
#else
    vec3_lanes colors = {(real_lanes)(lit[0].x, lit[1].x, lit[2].x, lit[3].x),
                         (real_lanes)(lit[0].y, lit[1].y, lit[2].y, lit[3].y),
                         (real_lanes)(lit[0].z, lit[1].z, lit[2].z, lit[3].z)};
#endif
    *color = select3(*color, colors, drawn);
}

#define METHOD_SHADING flat_shading
/* its colouring is short: a call per LANES pixels would cost more than the work */
#define SHADE_PIXELS_INLINING ALWAYS_INLINE

#endif
