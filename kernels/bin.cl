/* Stage 3, binning: each screen triangle is listed in every TILE_W x TILE_H tile it may cover. Two passes over
 * the same traversal: the first counts per tile, a scan turns counts into offsets, the second writes. The host
 * waits on none of it: the lists have a capacity, and a frame that outgrows it is drawn again.
 * The order inside a tile's list depends on scheduling; the raster stage's (depth, triangle index) rule makes
 * the image independent of it.
 * Build options: TILE_W, TILE_H. */
#include "raster_tri.h"

/* Can the tile's pixel centres [x0, x1] x [y0, y1] (grid units) lie inside the edge? Tests the corner where
 * E is largest; E is linear, so if it is negative there it is negative on the whole tile. */
int tile_touches_edge(const edge_t *e, long x0, long y0, long x1, long y1)
{
    long px = -e->dy > 0 ? x1 : x0;
    long py = e->dx > 0 ? y1 : y0;
    return edge_value(e, px, py) + e->bias >= 0;
}

__kernel void bin_triangles(__global const raster_tri_t *raster_tris,
                            int n_tris,                           /* slots [0, n_tris), then the overflow's */
                            __global const int *overflow_count, int overflow_capacity,
                            int width, int height, int tiles_x,
                            int write_pass,
                            /* count pass: triangles per tile; write pass: each tile's next free slot */
                            __global volatile int *tile_counters,
                            __global int *tile_lists, int tile_list_capacity)
{
    int s = get_global_id(0);
    if (s >= n_tris + min(*overflow_count, overflow_capacity))
        return;
    raster_tri_t rt = raster_tris[s];
    if (rt.tri < 0)
        return;

    /* the pixels whose centres the bounding box holds: centre 256 i + 128 within [min, max] */
    int xmin = min(min(rt.x.x, rt.x.y), rt.x.z), xmax = max(max(rt.x.x, rt.x.y), rt.x.z);
    int ymin = min(min(rt.y.x, rt.y.y), rt.y.z), ymax = max(max(rt.y.x, rt.y.y), rt.y.z);
    int i0 = first_center(xmin), i1 = last_center(xmax, width);
    int j0 = first_center(ymin), j1 = last_center(ymax, height);
    if (i0 > i1 || j0 > j1)
        return;

    edge_t e[3];
    triangle_edges(&rt, e);
    for (int ty = j0 / TILE_H; ty <= j1 / TILE_H; ++ty) {
        for (int tx = i0 / TILE_W; tx <= i1 / TILE_W; ++tx) {
            long x0 = PIXEL_CENTER(tx * TILE_W), x1 = PIXEL_CENTER(tx * TILE_W + TILE_W - 1);
            long y0 = PIXEL_CENTER(ty * TILE_H), y1 = PIXEL_CENTER(ty * TILE_H + TILE_H - 1);
            if (!(tile_touches_edge(&e[0], x0, y0, x1, y1) && tile_touches_edge(&e[1], x0, y0, x1, y1) &&
                  tile_touches_edge(&e[2], x0, y0, x1, y1)))
                continue;
            int tile = ty * tiles_x + tx;
            if (write_pass) {
                int entry = atomic_inc(&tile_counters[tile]);
                if (entry < tile_list_capacity)
                    tile_lists[entry] = s;
            } else
                atomic_inc(&tile_counters[tile]);
        }
    }
}

/* Offsets from counts, in one work-item: a few thousand tiles, in order, so the lists are the same every frame.
 * The counters become the write pass's cursors. A total past 2^31 - 1 is written as 2^31 - 1 for the host to
 * refuse. */
__kernel void scan_tile_counts(int n_tiles, __global int *tile_counters, __global int *tile_offsets)
{
    long total = 0;
    for (int t = 0; t < n_tiles; ++t) {
        int offset = (int)min(total, (long)INT_MAX);
        total += tile_counters[t];
        tile_offsets[t] = offset;
        tile_counters[t] = offset;
    }
    tile_offsets[n_tiles] = (int)min(total, (long)INT_MAX);
}
