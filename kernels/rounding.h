/* Rounding to the nearest integer, ties to even, without PoCL's emulated rint() and convert_*_rte() (a branchy
 * sequence of 10 to 25 instructions). Adding 2^23 to a float of smaller magnitude leaves it where the float's
 * spacing is 1, so the addition itself rounds, in the default rounding mode OpenCL requires; subtracting 2^23
 * again is exact. Floats of 2^23 and more are integers already. */
#ifndef CLSHADE_ROUNDING_H
#define CLSHADE_ROUNDING_H

#define ROUNDING_BIAS 0x1.0p23f

/* v rounded in each of 8 lanes, for |v| < 2^31 */
int8 round_to_int8(float8 v)
{
    float8 bias = v < 0.0f ? (float8)-ROUNDING_BIAS : (float8)ROUNDING_BIAS;
    return convert_int8(((v > -ROUNDING_BIAS) & (v < ROUNDING_BIAS)) ? (v + bias) - bias : v);
}

#endif
