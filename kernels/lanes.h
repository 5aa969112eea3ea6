/* Lanes: shading arithmetic on LANES points at once, one per vector component, so that a CPU compiler maps it
 * onto SIMD instructions (PoCL does not vectorize these kernels across work-items): 8 floats or 4 doubles, 256
 * bits (wider vectors in function arguments break PyPI's PoCL 3.0). Conditions are masks (comparison results)
 * and choices are SELECT()s, so that lanes never branch apart; a branch is taken only when no lane (ANY) needs
 * the other side. */
#ifndef CLSHADE_LANES_H
#define CLSHADE_LANES_H

#include "masks.h"
#include "precision.h"

#if LANES == 4 || LANES == 8
#define PASTE(a, b) a##b
#define EXPAND_PASTE(a, b) PASTE(a, b)               /* expands LANES before pasting */
#define WITH_LANES(name) EXPAND_PASTE(name, LANES)   /* float -> float8 */
typedef WITH_LANES(int) int_lanes;
typedef WITH_LANES(float) float_lanes;
#ifdef CLSHADE_FP64
typedef WITH_LANES(double) real_lanes;
typedef WITH_LANES(long) mask_lanes;     /* a double comparison's result */
#define MASK_OF_INT(m) WITH_LANES(convert_long)(m)   /* an int comparison's result as a mask of real lanes */
#define REAL_OF_FLOAT(v) WITH_LANES(convert_double)(v)
#define FLOAT_OF_REAL(v) WITH_LANES(convert_float)(v)
#else
typedef WITH_LANES(float) real_lanes;
typedef WITH_LANES(int) mask_lanes;
#define MASK_OF_INT(m) (m)
#define REAL_OF_FLOAT(v) (v)
#define FLOAT_OF_REAL(v) (v)
#endif
#define ANY(mask) WITH_LANES(ANY)(mask)
/* the ternary operator on vectors is select() (OpenCL C 6.3), without the call PyPI's PoCL 3.0 makes of that */
#define SELECT(a, b, mask) ((mask) ? (b) : (a))
/* lanes from and to an array of LANES reals, one element per lane */
#define LOAD_LANES(array) WITH_LANES(vload)(0, array)
#define STORE_LANES(lanes, array) WITH_LANES(vstore)(lanes, 0, array)
#else
#error "LANES must be 4 or 8"
#endif

typedef struct {
    real_lanes x, y, z;
} vec3_lanes;

/* the same vector in every lane */
vec3_lanes uniform3(float4 v)
{
    vec3_lanes u = {(real_lanes)(real)v.x, (real_lanes)(real)v.y, (real_lanes)(real)v.z};
    return u;
}

vec3_lanes splat3(real_lanes s)
{
    vec3_lanes u = {s, s, s};
    return u;
}

vec3_lanes add3(vec3_lanes a, vec3_lanes b)
{
    vec3_lanes u = {a.x + b.x, a.y + b.y, a.z + b.z};
    return u;
}

vec3_lanes sub3(vec3_lanes a, vec3_lanes b)
{
    vec3_lanes u = {a.x - b.x, a.y - b.y, a.z - b.z};
    return u;
}

vec3_lanes mul3(vec3_lanes a, vec3_lanes b)
{
    vec3_lanes u = {a.x * b.x, a.y * b.y, a.z * b.z};
    return u;
}

vec3_lanes scale3(vec3_lanes a, real_lanes s)
{
    vec3_lanes u = {a.x * s, a.y * s, a.z * s};
    return u;
}

/* a / s rather than a * (1 / s): one rounding, so that unit vectors come out as exact as the scalar code's */
vec3_lanes div3(vec3_lanes a, real_lanes s)
{
    vec3_lanes u = {a.x / s, a.y / s, a.z / s};
    return u;
}

real_lanes dot3(vec3_lanes a, vec3_lanes b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

vec3_lanes select3(vec3_lanes a, vec3_lanes b, mask_lanes mask)
{
    vec3_lanes u = {SELECT(a.x, b.x, mask), SELECT(a.y, b.y, mask), SELECT(a.z, b.z, mask)};
    return u;
}

/* max(), min(), fabs() and clamp() of lanes written out, as compilers make them single instructions: PyPI's PoCL
 * 3.0 makes the builtins calls. max_lanes(NaN, b) is b, as max() has it (and clamp(), NaN to lo); a NaN b gives
 * NaN, which no caller passes on other than as a NaN. */
real_lanes max_lanes(real_lanes a, real_lanes b)
{
    return SELECT(b, a, a > b);
}

real_lanes min_lanes(real_lanes a, real_lanes b)
{
    return SELECT(b, a, a < b);
}

real_lanes clamp_lanes(real_lanes a, real lo, real hi)
{
    return min_lanes(max_lanes(a, (real_lanes)lo), (real_lanes)hi);
}

#ifdef CLSHADE_FP64
#define ABS_LANES(v) WITH_LANES(as_double)(WITH_LANES(as_long)(v) & 0x7fffffffffffffffL)
#else
#define ABS_LANES(v) WITH_LANES(as_float)(WITH_LANES(as_int)(v) & 0x7fffffff)
#endif

vec3_lanes clamp3(vec3_lanes a, real lo, real hi)
{
    vec3_lanes u = {clamp_lanes(a.x, lo, hi), clamp_lanes(a.y, lo, hi), clamp_lanes(a.z, lo, hi)};
    return u;
}

#if defined(MATH_FAST) && !defined(CLSHADE_FP64)
/* no overflow-safe scaling, which fast math gives up anyway */
real_lanes length3(vec3_lanes v)
{
    return native_sqrt(dot3(v, v));
}
#else
/* Squares of components beyond about 2^63 overflow and below 2^-63 underflow: such lanes are first scaled by
 * their largest component, as length() does. */
#define LENGTH_SAFE_MAX ((real)9.2233720e18)    /* 2^63 */
#define LENGTH_SAFE_MIN ((real)1.0842022e-19)   /* 2^-63 */
real_lanes length3(vec3_lanes v)
{
    real_lanes largest = max_lanes(max_lanes(ABS_LANES(v.x), ABS_LANES(v.y)), ABS_LANES(v.z));
    real_lanes length = sqrt(dot3(v, v));
    mask_lanes extreme = (largest > LENGTH_SAFE_MAX) | ((largest < LENGTH_SAFE_MIN) & (largest > 0));
    if (ANY(extreme)) {
        vec3_lanes unit_scale = {v.x / largest, v.y / largest, v.z / largest};
        length = SELECT(length, largest * sqrt(dot3(unit_scale, unit_scale)), extreme);
    }
    return length;
}
#endif

#endif
