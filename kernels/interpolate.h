/* What Gouraud and Phong shading share: the lanes' perspective-correct barycentrics, and the runs of lanes that
 * show one triangle. Such a run shares its vertices, so it loads them once and blends them for all its lanes
 * together: a few runs per LANES pixels, instead of a gather per pixel. */
#ifndef CLSHADE_INTERPOLATE_H
#define CLSHADE_INTERPOLATE_H

#include "lanes.h"
#include "tile.h"

typedef struct {
    real_lanes b0, b1, b2;
} barycentrics_lanes;

/* The barycentrics of the LANES pixels of tile row r from column c, in the triangle each shows */
barycentrics_lanes pixel_barycentrics(const tile_t *tile, int r, int c)
{
    float_lanes w = ROW_LANES(tile->weight[r], c);
    barycentrics_lanes b;
    b.b1 = REAL_OF_FLOAT(ROW_LANES(tile->b1_sum[r], c) / w);
    b.b2 = REAL_OF_FLOAT(ROW_LANES(tile->b2_sum[r], c) / w);
    b.b0 = 1 - b.b1 - b.b2;
    return b;
}

/* Does lane k start a run of one triangle? (A triangle seen again after another, A B A, starts a second run,
 * shaded again to the same values.) */
int starts_run(const int tri[LANES], int k)
{
    return tri[k] >= 0 && (k == 0 || tri[k] != tri[k - 1]);
}

/* The vertices' values blended by the lanes' barycentrics */
vec3_lanes blend3(vec3_lanes v0, vec3_lanes v1, vec3_lanes v2, const barycentrics_lanes *b)
{
    return add3(add3(scale3(v0, b->b0), scale3(v1, b->b1)), scale3(v2, b->b2));
}

#endif
