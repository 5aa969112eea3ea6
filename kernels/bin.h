/* Binning: the TILE_W x TILE_H tiles of the drawn region that a screen triangle may cover. Triangle setup counts
 * them per tile as it makes each screen triangle, a scan turns the counts into offsets, and the bin stage
 * writes the lists. The order inside a tile's list depends on scheduling; the raster stage's (depth, triangle
 * index) rule makes the image independent of it. */
#ifndef CLSHADE_BIN_H
#define CLSHADE_BIN_H

#include "raster_tri.h"

/* Can the tile's pixel centres [x0, x1] x [y0, y1] (grid units) lie inside the edge? Tests the corner where
 * E is largest; E is linear, so if it is negative there it is negative on the whole tile. */
int tile_touches_edge(const edge_t *e, long x0, long y0, long x1, long y1)
{
    long px = -e->dy > 0 ? x1 : x0;
    long py = e->dx > 0 ? y1 : y0;
    return edge_value(e, px, py) + e->bias >= 0;
}

/* Counts the screen triangle in each tile it may cover (write_lists = 0), or lists its slot there (1): the
 * count's tile_counters are the tiles' sizes, the write's their next free entries. pixels: its
 * covered_pixel_range(), not empty (setup makes no screen triangle of an empty one). */
void bin_triangle(const raster_tri_t *rt, int4 pixels, int slot, int tiles_x, int write_lists,
                  __global volatile int *tile_counters, __global int *tile_lists, int tile_list_capacity)
{
    int tx_first = pixels.x / TILE_W, tx_last = pixels.z / TILE_W;
    int ty_first = pixels.y / TILE_H, ty_last = pixels.w / TILE_H;
    /* a bounding box inside one tile needs no edge tests: the raster stage's are exact (most triangles of a
     * dense mesh are such) */
    int one_tile = tx_first == tx_last && ty_first == ty_last;
    edge_t e[3];
    if (!one_tile)
        triangle_edges(rt, e);
    for (int ty = ty_first; ty <= ty_last; ++ty) {
        for (int tx = tx_first; tx <= tx_last; ++tx) {
            long x0 = PIXEL_CENTER(tx * TILE_W), x1 = PIXEL_CENTER(tx * TILE_W + TILE_W - 1);
            long y0 = PIXEL_CENTER(ty * TILE_H), y1 = PIXEL_CENTER(ty * TILE_H + TILE_H - 1);
            int touches = one_tile || (tile_touches_edge(&e[0], x0, y0, x1, y1) &&
                                       tile_touches_edge(&e[1], x0, y0, x1, y1) &&
                                       tile_touches_edge(&e[2], x0, y0, x1, y1));
            if (!touches)
                continue;
            int tile = ty * tiles_x + tx;
            if (write_lists) {
                int entry = atomic_inc(&tile_counters[tile]);
                if (entry < tile_list_capacity)   /* past it, the host draws the frame again with more */
                    tile_lists[entry] = slot;
            } else {
                atomic_inc(&tile_counters[tile]);
            }
        }
    }
}

#endif
