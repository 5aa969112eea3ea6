/* Where a pixel is sampled (the contract's "Samples"): its centre, or with SAMPLES 4 or 16 the contract's
 * positions, in grid units from the pixel's top-left corner. The raster stage keeps one layer of its visibility
 * buffer per sample, and one more at the centre where a frame with a colour image also writes per-pixel
 * outputs, which stay at the centre (CENTER_LAYER).
 * Build options: SAMPLES (1, 4 or 16; 1 if not given), outputs.h's OUTPUT_*. */
#ifndef CLSHADE_SAMPLES_H
#define CLSHADE_SAMPLES_H

#include "types.h"

/* the frame writes outputs.h's per-pixel outputs: defined here, where it decides the centre's layer */
#if defined(OUTPUT_DEPTH) || defined(OUTPUT_NORMAL) || defined(OUTPUT_POSITION) || defined(OUTPUT_BARYCENTRICS) || \
    defined(OUTPUT_TRIANGLE_ID) || defined(OUTPUT_MESH_ID) || defined(OUTPUT_MASK)
#define PER_PIXEL_OUTPUTS
#endif

#ifndef SAMPLES
#define SAMPLES 1
#endif

#if SAMPLES == 1
#define SAMPLE_LO HALF_PIXEL   /* the samples' least offset in a pixel, either way */
#define SAMPLE_HI HALF_PIXEL   /* and their largest */
#elif SAMPLES == 4 || SAMPLES == 16
/* the 4 x 4 grid ((i + 0.5) / 4, (j + 0.5) / 4), and the rotated grid of 4 on its diagonals' cells, both within
 * [1/8, 7/8] of a pixel: exact on the 1/256 grid */
#define SAMPLE_LO (SUBPIXEL / 8)
#define SAMPLE_HI (SUBPIXEL * 7 / 8)
#else
#error "SAMPLES must be 1, 4 or 16"
#endif

#if SAMPLES > 1 && defined(PER_PIXEL_OUTPUTS)
#define CENTER_LAYER SAMPLES
#define RASTER_LAYERS (SAMPLES + 1)
#else
#define CENTER_LAYER 0         /* with one sample, the centre is the sample */
#define RASTER_LAYERS SAMPLES
#endif

/* A tile is drawn in bands of BAND_H rows, each band with all its layers at once, so that the visibility buffer
 * holds as many samples (TILE_W x TILE_H) whatever SAMPLES is: a few kilobytes of private memory. */
#define BAND_H (TILE_H / SAMPLES)
#if BAND_H * SAMPLES != TILE_H
#error "TILE_H must be a multiple of SAMPLES"
#endif

#if SAMPLES == 4
__constant int SAMPLE_X[SAMPLES] = {96, 224, 32, 160};
__constant int SAMPLE_Y[SAMPLES] = {32, 96, 160, 224};
#elif SAMPLES == 16
__constant int SAMPLE_X[SAMPLES] = {32, 96, 160, 224, 32, 96, 160, 224, 32, 96, 160, 224, 32, 96, 160, 224};
__constant int SAMPLE_Y[SAMPLES] = {32, 32, 32, 32, 96, 96, 96, 96, 160, 160, 160, 160, 224, 224, 224, 224};
#endif

/* The layer's sample in a pixel, (x, y) in grid units from its top-left corner: CENTER_LAYER's, past the
 * samples', is the centre */
int2 sample_offset(int layer)
{
#if SAMPLES == 1
    return (int2)(HALF_PIXEL, HALF_PIXEL);
#else
    return layer < SAMPLES ? (int2)(SAMPLE_X[layer], SAMPLE_Y[layer]) : (int2)(HALF_PIXEL, HALF_PIXEL);
#endif
}

/* The visibility buffer's row of tile row r in a layer, and the rows of all the layers */
#define LAYER_ROW(layer, r) ((layer) * BAND_H + (r))
#define LAYER_ROWS (BAND_H * RASTER_LAYERS)

#endif
