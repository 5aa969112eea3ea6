/* Edge functions of a raster_tri_t, exact in 64-bit integers on the screen grid (types.h).
 * E_k is the edge opposite vertex k; E_k(vertex k) = 2 * area > 0 and E_0 + E_1 + E_2 = 2 * area everywhere. */
#ifndef CLSHADE_RASTER_TRI_H
#define CLSHADE_RASTER_TRI_H

#include "hints.h"
#include "samples.h"
#include "types.h"

/* min() and max() of ints, written out: PyPI's PoCL 3.0 makes the builtins calls, and these run for every
 * triangle, in setup and in each tile the raster stage draws it in */
ALWAYS_INLINE int min_int(int a, int b)
{
    return a < b ? a : b;
}

ALWAYS_INLINE int max_int(int a, int b)
{
    return a > b ? a : b;
}

/* Pixel (i, j)'s sample at `offset` grid units from its top-left corner is at (SUBPIXEL i + offset.x,
 * SUBPIXEL j + offset.y) on the grid; its centre at offset HALF_PIXEL. */
#define SAMPLE_POINT(i, offset) ((long)SUBPIXEL * (i) + (offset))
#define PIXEL_CENTER(i) SAMPLE_POINT(i, HALF_PIXEL)

/* The first pixel index whose sample at `offset` (0 ..= SUBPIXEL - 1) is at or right of lo (at least 0), and the
 * last whose sample is at or left of hi (at most size - 1), in grid units. Written without shifting negative
 * numbers, whose right shift C leaves implementation-defined. */
int first_sampled(int lo, int offset)
{
    return (max_int(lo, 0) + SUBPIXEL - 1 - offset) >> SUBPIXEL_BITS;
}

int last_sampled(int hi, int size, int offset)
{
    return hi < offset ? -1 : min_int(size - 1, (hi - offset) >> SUBPIXEL_BITS);
}

/* The screen triangle's bounding box on the grid: (x min, y min, x max, y max) */
int4 bounding_box(const raster_tri_t *rt)
{
    return (int4)(min_int(min_int(rt->x.x, rt->x.y), rt->x.z), min_int(min_int(rt->y.x, rt->y.y), rt->y.z),
                  max_int(max_int(rt->x.x, rt->x.y), rt->x.z), max_int(max_int(rt->y.x, rt->y.y), rt->y.z));
}

/* The pixels of a width x height region whose sample at `offset` the bounding box holds (SAMPLE_POINT within
 * [min, max]): (first column, first row, last column, last row), empty when a first is past its last, and then
 * the triangle covers no such sample of the region. */
int4 sampled_pixel_range(int4 box, int width, int height, int2 offset)
{
    return (int4)(first_sampled(box.x, offset.x), first_sampled(box.y, offset.y),
                  last_sampled(box.z, width, offset.x), last_sampled(box.w, height, offset.y));
}

/* The pixels whose samples the bounding box may hold, any of samples.h's: where setup and binning look */
int4 covered_pixel_range(int4 box, int width, int height)
{
    return (int4)(first_sampled(box.x, SAMPLE_HI), first_sampled(box.y, SAMPLE_HI),
                  last_sampled(box.z, width, SAMPLE_LO), last_sampled(box.w, height, SAMPLE_LO));
}

typedef struct {
    long dx, dy;        /* edge vector b - a */
    long ax, ay;        /* its start */
    long bias;          /* 0 for a top or left edge, -1 otherwise: a centre exactly on the edge belongs only to
                         * a top or left edge (y grows down), so shared edges are covered exactly once */
} edge_t;

edge_t make_edge(long ax, long ay, long bx, long by)
{
    edge_t e;
    e.dx = bx - ax;
    e.dy = by - ay;
    e.ax = ax;
    e.ay = ay;
    /* interior is where E > 0; a left edge has it to the right (dE/dx = -dy > 0), a top edge below it */
    int top_left = e.dy < 0 || (e.dy == 0 && e.dx > 0);
    e.bias = top_left ? 0 : -1;
    return e;
}

/* E(px, py) = dx (py - ay) - dy (px - ax), in grid units squared: |coordinates| < 2^29 keeps it below 2^61 */
long edge_value(const edge_t *e, long px, long py)
{
    return e->dx * (py - e->ay) - e->dy * (px - e->ax);
}

void triangle_edges(const raster_tri_t *rt, edge_t e[3])
{
    e[0] = make_edge(rt->x.y, rt->y.y, rt->x.z, rt->y.z);
    e[1] = make_edge(rt->x.z, rt->y.z, rt->x.x, rt->y.x);
    e[2] = make_edge(rt->x.x, rt->y.x, rt->x.y, rt->y.y);
}

#endif
