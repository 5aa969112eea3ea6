/* Stage 5, shading, run by the raster stage at the end of each band of a tile: each pixel of the visibility
 * buffer is coloured once, however deep the overdraw was, LANES pixels of a row at a time in vector lanes: from
 * its one sample, or from several (supersampling here, multisampling in resolve.h). The
 * method's file gives the lanes' colours: flat_shading.h, gouraud_shading.h or phong_shading.h, one of which
 * the build includes; this file does what they share (the background, clamping, the store). Each defines
 *   void METHOD_SHADING(const tile_t *tile, int r, int c, int_lanes tri, mask_lanes drawn, vec3_lanes *color,
 *                       const shading_inputs_t *in)
 * which sets the unclamped colours of the LANES pixels of visibility buffer row r from column c that show a
 * triangle (`tri` at least 0, `drawn`), leaving the background's in the others, and SHADE_PIXELS_INLINING, the
 * inlining of shade_lanes() around it. Structs go into and
 * out of these inlined functions by pointer: inlining one that takes or returns a struct by value leaves an LLVM
 * intrinsic that Oclgrind 21.10 cannot run.
 * Build options: LANES (4 or 8), METHOD_FLAT | METHOD_GOURAUD | METHOD_PHONG, RENORMALIZE, OUTPUT_UCHAR, plus
 * lighting.h's; SAMPLES, SAMPLE_SHADING_PIXEL (samples.h, resolve.h). */
#ifndef CLSHADE_SHADE_H
#define CLSHADE_SHADE_H

#include "hints.h"
#include "inputs.h"
#include "store.h"
#include "tile.h"

#if defined(METHOD_FLAT)
#include "flat_shading.h"
#elif defined(METHOD_GOURAUD)
#include "gouraud_shading.h"
#elif defined(METHOD_PHONG)
#include "phong_shading.h"
#else
#error "the shading needs METHOD_FLAT, METHOD_GOURAUD or METHOD_PHONG"
#endif

#if TILE_W % LANES != 0
#error "TILE_W must be a multiple of LANES: a tile row is shaded LANES pixels at a time"
#endif

/* The clamped colours of the LANES pixels of visibility buffer row `row` from column c: the fragments', or the
 * background's where none */
SHADE_PIXELS_INLINING void shade_lanes(const tile_t *tile, int row, int c, const shading_inputs_t *in,
                                       vec3_lanes *color)
{
    int_lanes tri = ROW_LANES(tile->tri[row], c);
    mask_lanes drawn = MASK_OF_INT(tri >= 0);
    *color = uniform3(in->background);
    if (ANY(drawn)) {
        METHOD_SHADING(tile, row, c, tri, drawn, color, in);
        *color = clamp3(*color, 0, 1);
    }
}

#if SAMPLES > 1 && !defined(MULTISAMPLE)
/* Supersampling: the mean of the colours lit at each sample, summed in pairs, so that samples of one colour
 * give that colour exactly */
ALWAYS_INLINE void shade_samples(const tile_t *tile, int r, int c, const shading_inputs_t *in, vec3_lanes *color)
{
    vec3_lanes sums[SAMPLES];
    for (int s = 0; s < SAMPLES; ++s)
        shade_lanes(tile, LAYER_ROW(s, r), c, in, &sums[s]);
    for (int step = 1; step < SAMPLES; step *= 2)
        for (int s = 0; s < SAMPLES; s += 2 * step)
            sums[s] = add3(sums[s], sums[s + step]);
    *color = scale3(sums[0], (real_lanes)((real)1 / SAMPLES));
}
#endif

#ifdef MULTISAMPLE
#include "resolve.h"
#endif

/* Colours the LANES pixels of tile row r (of the band) from column c and stores them at pixel `first` of the
 * image. */
ALWAYS_INLINE void shade_pixels(tile_t *tile, int r, int c, const shading_inputs_t *in, __global channel *image,
                                int first)
{
    vec3_lanes color;
#if SAMPLES == 1
    shade_lanes(tile, r, c, in, &color);
#elif defined(MULTISAMPLE)
    resolve_multisample(tile, r, c, in, &color);
#else
    shade_samples(tile, r, c, in, &color);
#endif
    store_pixels(image, first, FLOAT_OF_REAL(color.x), FLOAT_OF_REAL(color.y), FLOAT_OF_REAL(color.z));
}

/* The pixels [x_first, x_last] x [y_first, y_last] of the image, all background, as shade_pixels() colours
 * those that show no triangle; whole runs of LANES pixels, as write_colors() writes them */
void write_background(int x_first, int y_first, int x_last, int y_last, int row_pitch, float4 background,
                      __global channel *image)
{
    vec3_lanes color = uniform3(background);
    for (int row = y_first; row <= y_last; ++row)
        for (int c = 0; c <= x_last - x_first; c += LANES)
            store_pixels(image, row * row_pitch + x_first + c, FLOAT_OF_REAL(color.x), FLOAT_OF_REAL(color.y),
                         FLOAT_OF_REAL(color.z));
}

/* The tile's pixels [x_first, x_last] x [y_first, y_last] of the image, shaded; whole runs of LANES pixels,
 * which past the image's right edge fall in the row's padding. */
ALWAYS_INLINE void write_colors(tile_t *tile, int x_first, int y_first, int x_last, int y_last,
                              const shading_inputs_t *in, __global channel *image)
{
    for (int row = y_first; row <= y_last; ++row)
        for (int c = 0; c <= x_last - x_first; c += LANES)
            shade_pixels(tile, row - y_first, c, in, image, row * in->row_pitch + x_first + c);
}

#endif
