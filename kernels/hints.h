/* Compiler hints that change speed, never results. */
#ifndef CLSHADE_HINTS_H
#define CLSHADE_HINTS_H

/* Inlining is the compiler's choice in OpenCL C. LLVM's cost model sometimes keeps a call on a hot path, where
 * passing vectors and structs through the stack costs more than the work (raster.cl's draw_chunk, setup.cl's
 * helpers). Clang-based compilers (PoCL, Oclgrind and the GPU vendors' OpenCL) honour this attribute; others get
 * nothing. */
#ifdef __clang__
#define ALWAYS_INLINE __attribute__((always_inline))
#else
#define ALWAYS_INLINE
#endif

#endif
