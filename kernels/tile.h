/* A tile's visibility buffer: what the raster stage keeps of the nearest fragment at each pixel, in the
 * work-item's private memory, and what the shading, the per-pixel outputs (outputs.h) or the debug output then
 * read, each pixel once.
 * INTERPOLATES: the frame blends the vertices' values (Gouraud and Phong colours; the depth, position,
 * barycentrics and interpolated normal outputs), so the buffer keeps barycentrics; flat colours, triangle and
 * mesh ids and masks need none. */
#ifndef CLSHADE_TILE_H
#define CLSHADE_TILE_H

#if (defined(OUTPUT_COLOR) && !defined(METHOD_FLAT)) || defined(OUTPUT_DEPTH) || defined(OUTPUT_POSITION) || \
    defined(OUTPUT_BARYCENTRICS) || (defined(OUTPUT_NORMAL) && !defined(FACE_NORMALS))
#define INTERPOLATES
#endif

typedef struct {
    float z[TILE_H][TILE_W];       /* window depth; 2, beyond every accepted one, where empty */
    int tri[TILE_H][TILE_W];       /* the original triangle's index, -1 where empty; COVERAGE_COUNT: the count */
    int piece[TILE_H][TILE_W];     /* its RT_PIECE, the depth test's last tie-break */
#ifdef INTERPOLATES
    /* perspective-correct barycentrics b1 = b1_sum / weight and b2 likewise, left undivided: the shading divides
     * once a pixel, instead of the raster stage once for every triangle that meets the pixel's row */
    float b1_sum[TILE_H][TILE_W], b2_sum[TILE_H][TILE_W], weight[TILE_H][TILE_W];
#endif
} tile_t;

#endif
