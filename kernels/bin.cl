/* Stage 3, binning: each screen triangle's slot is listed in every tile it may cover (bin.h), at the offsets a
 * scan made of the counts that triangle setup took. The host waits on none of it: the lists have a capacity,
 * and a frame that outgrows it is drawn again.
 * Build options: TILE_W, TILE_H. */
#include "bin.h"

__kernel void bin_triangles(__global const raster_tri_t *raster_tris,
                            __global const int *slot_words,       /* setup's word per slot (bin.h) */
                            int n_tris,                           /* slots [0, n_tris), then the overflow's */
                            int overflow_capacity, int width, int height, int tiles_x, int n_tiles,
                            __global volatile int *counters,      /* setup's overflow count, then each tile's
                                                                   * front and then back cursor (the scan's) */
                            __global int *tile_lists, int tile_list_capacity)
{
    int s = get_global_id(0);
    if (s >= n_tris + min(counters[0], overflow_capacity))
        return;
    bins_t lists = {counters + 1, counters + 1 + n_tiles, tile_lists, tile_list_capacity};
    int word = slot_words[s];
    if (word >= 0) {
        bin_in_block(word, s, tiles_x, &lists);
    } else if (word == SLOT_MANY_TILES) {
        raster_tri_t rt = raster_tris[s];
        bin_in_tiles(&rt, covered_pixel_range(bounding_box(&rt), width, height), s, tiles_x, &lists);
    }
}

/* Offsets from counts, in one work-item: a few thousand tiles, in order, so the lists are the same every frame.
 * Each list's start and end become the write pass's front and back cursors (bins_t in bin.h). After the offsets
 * come the lists' total and setup's overflow count, which the host reads in one copy. A total past 2^31 - 1 is
 * written as 2^31 - 1 for the host to refuse. */
__kernel void scan_tile_counts(int n_tiles,
                               __global int *counters,     /* the overflow count, then triangles per tile, then
                                                            * n_tiles more for the back cursors */
                               __global int *tile_offsets) /* n_tiles + 2 */
{
    __global int *tile_counters = counters + 1, *back_cursors = counters + 1 + n_tiles;
    long total = 0;
    for (int t = 0; t < n_tiles; ++t) {
        int offset = (int)min(total, (long)INT_MAX);
        total += tile_counters[t];
        tile_offsets[t] = offset;
        tile_counters[t] = offset;
        back_cursors[t] = (int)min(total, (long)INT_MAX);
    }
    tile_offsets[n_tiles] = (int)min(total, (long)INT_MAX);
    tile_offsets[n_tiles + 1] = counters[0];
}
