/* The floating type of lighting and interpolation: float, or double with CLSHADE_FP64 (needs cl_khr_fp64).
 * Geometry buffers stay float32 either way; only the arithmetic of shading changes.
 * MATH_FAST takes the native_ functions where they are faster, in float only. */
#ifndef CLSHADE_PRECISION_H
#define CLSHADE_PRECISION_H

#ifdef CLSHADE_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#define to_real3(v) convert_double3(v)
#define REAL_MAX DBL_MAX
#else
typedef float real;
typedef float3 real3;
#define to_real3(v) (v)
#define REAL_MAX FLT_MAX
#endif

#if defined(MATH_FAST) && !defined(CLSHADE_FP64)
/* sqrt of the dot product: no overflow-safe scaling as length() does, which fast math gives up anyway */
#define LENGTH(v) native_sqrt(dot((v), (v)))
/* native_powr is exp2(e log2 x): undefined at x = 0, which the caller guards */
#define POSITIVE_POW(x, e) native_powr((x), (e))
#else
#define LENGTH(v) length(v)
#define POSITIVE_POW(x, e) pow((x), (e))
#endif

#endif
