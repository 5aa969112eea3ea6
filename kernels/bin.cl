/* Stage 3, binning: each screen triangle's slot is listed in every tile it may cover (bin.h), at the offsets a
 * scan made of the counts that triangle setup took. The host waits on none of it: the lists have a capacity,
 * and a frame that outgrows it is drawn again.
 * Build options: TILE_W, TILE_H. */
#include "bin.h"

__kernel void bin_triangles(frame_params_t frame,
                            __global const raster_tri_t *raster_tris,
                            __global const int *slot_words,       /* setup's word per slot (bin.h) */
                            __global const frame_counts_t *counts,
                            __global tile_bin_t *tile_bins,       /* the scan's cursors */
                            __global int *tile_lists)
{
    int s = get_global_id(0);
    if (s >= frame.n_tris + min(counts->overflow_pieces, frame.overflow_capacity))
        return;
    bins_t lists = {0, tile_bins, tile_lists, frame.tile_list_capacity};
    int word = slot_words[s];
    if (word >= 0) {
        bin_in_block(word, s, frame.tiles_x, &lists);
    } else if (word == SLOT_MANY_TILES) {
        raster_tri_t rt = raster_tris[s];
        int4 pixels = covered_pixel_range(bounding_box(&rt), frame.region_size.x, frame.region_size.y);
        bin_in_tiles(&rt, pixels, s, frame.tiles_x, &lists);
    }
}

/* Lists from counts, in one work-item: a few thousand tiles, in order, so the lists are the same every frame.
 * A total past 2^31 - 1 is counted as 2^31 - 1, for the host to refuse. */
__kernel void scan_tile_counts(frame_params_t frame,
                               __global const int *tile_counts,
                               __global tile_bin_t *tile_bins,
                               __global frame_counts_t *counts)
{
    long total = 0;
    for (int t = 0; t < frame.n_tiles; ++t) {
        tile_bin_t bin;
        bin.start = (int)min(total, (long)INT_MAX);
        bin.count = tile_counts[t];
        total += bin.count;
        bin.front = bin.start;
        bin.back = (int)min(total, (long)INT_MAX);
        tile_bins[t] = bin;
    }
    counts->tile_entries = (int)min(total, (long)INT_MAX);
}
