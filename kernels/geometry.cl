/* The geometry stages, transform, setup and binning, built as one program: none of them depends on the
 * shading, so every variant of a frame with the same culling shares it, and a build's fixed cost (on PoCL
 * about 0.14 s, as much as a small stage's code costs) is paid once for the three.
 * Build options: MATH_FAST, CULL_BACK, TILE_W, TILE_H. */
#include "transform.cl"
#include "setup.cl"
#include "bin.cl"
