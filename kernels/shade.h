/* Stage 5, shading, run by the raster stage at the end of each tile: each pixel of the tile's visibility
 * buffer is coloured once, however deep the overdraw was, LANES pixels of a row at a time in vector lanes. The
 * method's file gives the lanes' colours: flat_shading.h, gouraud_shading.h or phong_shading.h, one of which
 * the build includes; this file does what they share (the background, clamping, the store). Each defines
 *   void METHOD_SHADING(const tile_t *tile, int r, int c, int_lanes tri, mask_lanes drawn, vec3_lanes *color,
 *                       const shading_inputs_t *in)
 * which sets the unclamped colours of the LANES pixels of tile row r from column c that show a triangle (`tri`
 * at least 0, `drawn`), leaving the background's in the others, and SHADE_PIXELS_INLINING. Structs go into and
 * out of these inlined functions by pointer: inlining one that takes or returns a struct by value leaves an LLVM
 * intrinsic that Oclgrind 21.10 cannot run.
 * Build options: LANES (4 or 8), METHOD_FLAT | METHOD_GOURAUD | METHOD_PHONG, RENORMALIZE, OUTPUT_UCHAR, plus
 * lighting.h's. */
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

/* Colours the LANES pixels of tile row r from column c and stores them at pixel `first` of the image. */
SHADE_PIXELS_INLINING void shade_pixels(const tile_t *tile, int r, int c, const shading_inputs_t *in,
                                        __global channel *image, int first)
{
    int_lanes tri = ROW_LANES(tile->tri[r], c);
    mask_lanes drawn = MASK_OF_INT(tri >= 0);
    vec3_lanes color = uniform3(in->background);
    if (ANY(drawn)) {
        METHOD_SHADING(tile, r, c, tri, drawn, &color, in);
        color = clamp3(color, 0, 1);
    }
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
ALWAYS_INLINE void write_colors(const tile_t *tile, int x_first, int y_first, int x_last, int y_last,
                              const shading_inputs_t *in, __global channel *image)
{
    for (int row = y_first; row <= y_last; ++row)
        for (int c = 0; c <= x_last - x_first; c += LANES)
            shade_pixels(tile, row - y_first, c, in, image, row * in->row_pitch + x_first + c);
}

#endif
