/* A tile's visibility buffer: what the raster stage keeps of the nearest fragment at each sample of a band of the
 * tile's rows (samples.h), in the work-item's private memory, and what the shading, the per-pixel outputs
 * (outputs.h) or the debug output then read, each pixel once.
 * INTERPOLATES: the frame blends the vertices' values (Gouraud and Phong colours; the depth, position,
 * barycentrics and interpolated normal outputs), so the buffer keeps barycentrics; flat colours, triangle and
 * mesh ids and masks need none. */
#ifndef CLSHADE_TILE_H
#define CLSHADE_TILE_H

#include "samples.h"

#if (defined(OUTPUT_COLOR) && !defined(METHOD_FLAT)) || defined(OUTPUT_DEPTH) || defined(OUTPUT_POSITION) || \
    defined(OUTPUT_BARYCENTRICS) || (defined(OUTPUT_NORMAL) && !defined(FACE_NORMALS))
#define INTERPOLATES
#endif

/* A tile row: its values one by one (.s[c]), or 8 or 4 of them from a column c that is a multiple of 8 or 4, as
 * one aligned vector (ROW_CHUNK, ROW_LANES). Vectors read and written as members, rather than by vload8() and
 * vstore8(): PyPI's PoCL 3.0 makes those a function call each, in the raster stage's innermost loop. */
typedef union {
    float s[TILE_W];
    float8 v8[TILE_W / 8];
    float4 v4[TILE_W / 4];
} float_row_t;

typedef union {
    int s[TILE_W];
    int8 v8[TILE_W / 8];
    int4 v4[TILE_W / 4];
} int_row_t;

/* multisampling (resolve.h) lights a pixel's triangles from one more row, after the layers' */
#if SAMPLES > 1 && defined(SAMPLE_SHADING_PIXEL) && defined(OUTPUT_COLOR) && !defined(METHOD_FLAT)
#define MULTISAMPLE
#define RESOLVE_ROW LAYER_ROWS
#define TILE_ROWS (LAYER_ROWS + 1)
#else
#define TILE_ROWS LAYER_ROWS
#endif

#define ROW_CHUNK(row, c) ((row).v8[(c) / 8])
#define ROW_LANES(row, c) ((row).WITH_LANES(v)[(c) / LANES])   /* lanes.h's LANES */

typedef struct {
    float_row_t z[TILE_ROWS];      /* window depth; 2, beyond every accepted one, where empty */
    int_row_t tri[TILE_ROWS];      /* the original triangle's index, -1 where empty; COVERAGE_COUNT: the count */
    int_row_t piece[TILE_ROWS];    /* its RT_PIECE, the depth test's last tie-break */
#ifdef INTERPOLATES
    /* perspective-correct barycentrics b1 = b1_sum / weight and b2 likewise, left undivided: the shading divides
     * once a pixel, instead of the raster stage once for every triangle that meets the pixel's row */
    float_row_t b1_sum[TILE_ROWS], b2_sum[TILE_ROWS], weight[TILE_ROWS];
#endif
} tile_t;

#endif
