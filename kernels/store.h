/* The colour image's pixels: packed RGB, three values a pixel, as the host returns it (no alpha to read back or
 * strip), in rows padded to whole LANES pixels. OUTPUT_UCHAR: the PNG's 8-bit values, else float.
 * Build options: LANES (4 or 8), OUTPUT_UCHAR. */
#ifndef CLSHADE_STORE_H
#define CLSHADE_STORE_H

#include "lanes.h"
#include "rounding.h"

#ifdef OUTPUT_UCHAR
typedef uchar channel;
/* The PNG's 8-bit value: value * 255 saturated, then rounded as rounding.h does; in [0, 255] + 2^23 the float's
 * low mantissa bits are the rounded value, so its bits minus 2^23's are the integer, with no conversion. */
int_lanes channel_lanes(float_lanes v)
{
    /* clamp(v * 255, 0, 255), NaN to 0, written out as lanes.h's clamp_lanes(), which is real's */
    float_lanes scaled = v * 255.0f, floored = scaled > 0.0f ? scaled : (float_lanes)0.0f;
    float_lanes saturated = floored < 255.0f ? floored : (float_lanes)255.0f;
    return WITH_LANES(as_int)(saturated + ROUNDING_BIAS) - as_int(ROUNDING_BIAS);
}

/* Writes the colours of the LANES pixels from `first` on (a multiple of LANES in a padded row). Each lane's
 * three values are packed into the first three bytes of an int, so that interleaving them is a byte shuffle of
 * each four pixels' ints, rather than a three-way swizzle of separate channels (three times the instructions). */
void store_pixels(__global channel *image, int first, float_lanes r, float_lanes g, float_lanes b)
{
#ifdef __ENDIAN_LITTLE__
    int_lanes rgb = channel_lanes(r) | channel_lanes(g) << 8 | channel_lanes(b) << 16;
#else
    int_lanes rgb = channel_lanes(r) << 24 | channel_lanes(g) << 16 | channel_lanes(b) << 8;
#endif
    /* LANES pixels are 3 LANES bytes, and rows are whole LANES pixels: `out` is aligned to LANES bytes */
#if LANES == 8
    __global uchar8 *out = (__global uchar8 *)(image + 3 * first);
    uchar16 lo = as_uchar16(rgb.lo), hi = as_uchar16(rgb.hi);
    out[0] = (uchar8)(lo.s0, lo.s1, lo.s2, lo.s4, lo.s5, lo.s6, lo.s8, lo.s9);
    out[1] = (uchar8)(lo.sa, lo.sc, lo.sd, lo.se, hi.s0, hi.s1, hi.s2, hi.s4);
    out[2] = (uchar8)(hi.s5, hi.s6, hi.s8, hi.s9, hi.sa, hi.sc, hi.sd, hi.se);
#else
    __global uchar4 *out = (__global uchar4 *)(image + 3 * first);
    uchar16 bytes = as_uchar16(rgb);
    out[0] = bytes.s0124;
    out[1] = bytes.s5689;
    out[2] = bytes.sacde;
#endif
}
#else
typedef float channel;

/* Writes the colours of the LANES pixels from `first` on (a multiple of LANES in a padded row), interleaved
 * R, G, B, by component swizzles rather than through memory. */
void store_pixels(__global channel *image, int first, float_lanes r, float_lanes g, float_lanes b)
{
    __global float_lanes *out = (__global float_lanes *)(image + 3 * first);
#if LANES == 8
    out[0] = (float_lanes)(r.s0, g.s0, b.s0, r.s1, g.s1, b.s1, r.s2, g.s2);
    out[1] = (float_lanes)(b.s2, r.s3, g.s3, b.s3, r.s4, g.s4, b.s4, r.s5);
    out[2] = (float_lanes)(g.s5, b.s5, r.s6, g.s6, b.s6, r.s7, g.s7, b.s7);
#else
    out[0] = (float_lanes)(r.s0, g.s0, b.s0, r.s1);
    out[1] = (float_lanes)(g.s1, b.s1, r.s2, g.s2);
    out[2] = (float_lanes)(b.s2, r.s3, g.s3, b.s3);
#endif
}
#endif


#endif
