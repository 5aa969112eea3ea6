/* The floating type of lighting and interpolation: float, or double with CLSHADE_FP64 (needs cl_khr_fp64).
 * Geometry buffers stay float32 either way; only the arithmetic of shading changes. */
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

#endif
