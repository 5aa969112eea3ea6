/* The debug output COVERAGE_COUNT, an int image instead of colours: how many screen triangles cover each pixel
 * centre (no depth test), so that watertightness can be tested directly. */
#ifndef CLSHADE_DEBUG_OUTPUT_H
#define CLSHADE_DEBUG_OUTPUT_H

#include "hints.h"
#include "tile.h"

typedef int channel;

/* The tile's pixels [x_first, x_last] x [y_first, y_last] of the image, whose rows are row_pitch long */
ALWAYS_INLINE void write_coverage(const tile_t *tile, int x_first, int y_first, int x_last, int y_last,
                                  int row_pitch, __global channel *image)
{
    for (int row = y_first; row <= y_last; ++row)
        for (int c = 0; c <= x_last - x_first; ++c)
            image[row * row_pitch + x_first + c] = tile->tri[row - y_first].s[c];
}

#endif
