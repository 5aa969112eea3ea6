/* Multisampling's resolve (sample_shading "pixel"): each triangle that a pixel's samples show is lit once, at the
 * mean of those samples' positions, and its colour counts for each of them; the background counts likewise.
 * The barycentric sums a sample keeps are affine on screen, and raster.cl scales them to the triangle's plane
 * (the same for each piece of a clipped triangle), so their sum over a triangle's samples, divided as for one
 * sample, is the perspective-correct barycentrics at those samples' mean. The triangles are lit from the
 * visibility buffer's RESOLVE_ROW, the lanes of one row holding one triangle of each pixel.
 * Most chunks show one triangle at every sample of every lane (edges are where samples differ): those are lit
 * once, as a single sample is. */
#ifndef CLSHADE_RESOLVE_H
#define CLSHADE_RESOLVE_H

#include "hints.h"
#include "raster_tri.h"
#include "tile.h"

/* Puts the LANES sums of one triangle per lane into RESOLVE_ROW from column c */
ALWAYS_INLINE void put_resolved(tile_t *tile, int c, int_lanes tri, float_lanes b1_sum, float_lanes b2_sum,
                                float_lanes weight)
{
    ROW_LANES(tile->tri[RESOLVE_ROW], c) = tri;
    ROW_LANES(tile->b1_sum[RESOLVE_ROW], c) = b1_sum;
    ROW_LANES(tile->b2_sum[RESOLVE_ROW], c) = b2_sum;
    ROW_LANES(tile->weight[RESOLVE_ROW], c) = weight;
}

/* The mean colours of the LANES pixels of tile row r (of the band) from column c, each triangle lit once */
ALWAYS_INLINE void resolve_multisample(tile_t *tile, int r, int c, const shading_inputs_t *in, vec3_lanes *color)
{
    int_lanes tri = ROW_LANES(tile->tri[LAYER_ROW(0, r)], c);
    int one_triangle = 1;
    for (int s = 1; s < SAMPLES; ++s)
        one_triangle &= !ANY(ROW_LANES(tile->tri[LAYER_ROW(s, r)], c) != tri);
    if (one_triangle) {
        float_lanes b1_sum = 0.0f, b2_sum = 0.0f, weight = 0.0f;
        for (int s = 0; s < SAMPLES; ++s) {
            b1_sum += ROW_LANES(tile->b1_sum[LAYER_ROW(s, r)], c);
            b2_sum += ROW_LANES(tile->b2_sum[LAYER_ROW(s, r)], c);
            weight += ROW_LANES(tile->weight[LAYER_ROW(s, r)], c);
        }
        put_resolved(tile, c, tri, b1_sum, b2_sum, weight);
        shade_lanes(tile, RESOLVE_ROW, c, in, color);
        return;
    }
    /* each lane's triangles in the order its samples first show them, with their sums and sample counts; the
     * sums are added in sample order, as above */
    int group_tri[SAMPLES][LANES], group_count[SAMPLES][LANES], groups[LANES];
    float group_b1[SAMPLES][LANES], group_b2[SAMPLES][LANES], group_weight[SAMPLES][LANES];
    int most = 0;
    for (int k = 0; k < LANES; ++k) {
        int n = 0;
        for (int s = 0; s < SAMPLES; ++s) {
            int row = LAYER_ROW(s, r), t = tile->tri[row].s[c + k], g = 0;
            while (g < n && group_tri[g][k] != t)
                ++g;
            if (g == n) {
                group_tri[g][k] = t;
                group_count[g][k] = 0;
                group_b1[g][k] = group_b2[g][k] = group_weight[g][k] = 0.0f;
                ++n;
            }
            group_count[g][k] += 1;
            group_b1[g][k] += tile->b1_sum[row].s[c + k];
            group_b2[g][k] += tile->b2_sum[row].s[c + k];
            group_weight[g][k] += tile->weight[row].s[c + k];
        }
        groups[k] = n;
        most = max_int(most, n);
    }
    vec3_lanes sum = splat3(0);
    for (int g = 0; g < most; ++g) {
        /* a lane with fewer triangles lights the background's zeros with a weight of 1, and counts for none */
        float share[LANES];
        for (int k = 0; k < LANES; ++k) {
            int has = g < groups[k];
            tile->tri[RESOLVE_ROW].s[c + k] = has ? group_tri[g][k] : -1;
            tile->b1_sum[RESOLVE_ROW].s[c + k] = has ? group_b1[g][k] : 0.0f;
            tile->b2_sum[RESOLVE_ROW].s[c + k] = has ? group_b2[g][k] : 0.0f;
            tile->weight[RESOLVE_ROW].s[c + k] = has ? group_weight[g][k] : 1.0f;
            share[k] = has ? (float)group_count[g][k] / SAMPLES : 0.0f;
        }
        vec3_lanes lit;
        shade_lanes(tile, RESOLVE_ROW, c, in, &lit);
        sum = add3(sum, scale3(lit, REAL_OF_FLOAT(WITH_LANES(vload)(0, share))));
    }
    *color = sum;
}

#endif
