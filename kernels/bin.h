/* Binning: the TILE_W x TILE_H tiles of the drawn region that a screen triangle may cover. Triangle setup counts
 * them per tile as it makes each screen triangle, a scan turns the counts into offsets, and the bin stage
 * writes the lists, each tile's front faces first. The order among them, and among the rest, depends on
 * scheduling; the raster stage's (depth, triangle index) rule makes the image independent of it. */
#ifndef CLSHADE_BIN_H
#define CLSHADE_BIN_H

#include "hints.h"
#include "raster_tri.h"

/* Setup's word per screen-triangle slot, for the bin stage: the tiles the slot's triangle may cover where they
 * lie in one 2 x 2 block (as most of a dense mesh's do: one tile, or two or four around a tile corner), so that
 * binning reads 4 bytes rather than the 64-byte record; or one of these. */
#define SLOT_EMPTY (-1)        /* no screen triangle in the slot */
#define SLOT_MANY_TILES (-2)   /* its box spans more than 2 x 2 tiles: the bin stage tests them on the record */
/* A block's word: bit k of the mask (4 bits from BLOCK_MASK_SHIFT) is the tile (first + k % 2, first + k / 2 rows
 * down); BLOCK_FRONT_BIT is RT_FRONT_FACE(); the first tile's index is below 2^24 (images have at most 2^26
 * pixels) */
#define BLOCK_MASK_SHIFT 24
#define BLOCK_FRONT_BIT (1 << 28)

/* Where binning puts a slot. Counting (setup) adds it to its tiles' counts. Listing (the bin stage) writes it into
 * its tiles' lists (tile_bin_t in types.h): a front face at the front cursor, anything else at the back cursor,
 * so that each list holds its front faces first, which the raster stage draws first. */
typedef struct {
    __global int *tile_counts;             /* counting only */
    __global tile_bin_t *tiles;            /* listing only */
    __global int *lists;                   /* listing only: 0 when counting, which then folds the listing away */
    int capacity;                          /* of the lists: past it, the host draws the frame again with more */
} bins_t;

void bin_in_tile(int tile, int slot, int front, const bins_t *bins)
{
    if (bins->lists == 0) {
        atomic_inc(&bins->tile_counts[tile]);
        return;
    }
    __global tile_bin_t *bin = &bins->tiles[tile];
    int entry = front ? atomic_inc(&bin->front) : atomic_dec(&bin->back) - 1;
    if (entry < bins->capacity)
        bins->lists[entry] = slot;
}

/* Can the tile's samples [x0, x1] x [y0, y1] (grid units) lie inside the edge? Tests the corner where
 * E is largest; E is linear, so if it is negative there it is negative on the whole tile. */
int tile_touches_edge(const edge_t *e, long x0, long y0, long x1, long y1)
{
    long px = -e->dy > 0 ? x1 : x0;
    long py = e->dx > 0 ? y1 : y0;
    return edge_value(e, px, py) + e->bias >= 0;
}

int tile_touches_triangle(const edge_t e[3], int tx, int ty)
{
    long x0 = SAMPLE_POINT(tx * TILE_W, SAMPLE_LO), x1 = SAMPLE_POINT(tx * TILE_W + TILE_W - 1, SAMPLE_HI);
    long y0 = SAMPLE_POINT(ty * TILE_H, SAMPLE_LO), y1 = SAMPLE_POINT(ty * TILE_H + TILE_H - 1, SAMPLE_HI);
    return tile_touches_edge(&e[0], x0, y0, x1, y1) && tile_touches_edge(&e[1], x0, y0, x1, y1) &&
           tile_touches_edge(&e[2], x0, y0, x1, y1);
}

/* The slot word of a screen triangle whose pixel range (covered_pixel_range(), not empty) this is. A block word
 * lists every tile of the range, with no edge tests: the raster stage's are exact, and a triangle that spans two
 * tiles nearly always touches both, so testing each tile costs setup more than it saves the raster stage. */
ALWAYS_INLINE int slot_word(const raster_tri_t *rt, int4 pixels, int tiles_x)
{
    int tx = pixels.x / TILE_W, ty = pixels.y / TILE_H;
    int wide = pixels.z / TILE_W - tx, tall = pixels.w / TILE_H - ty;
    if (wide > 1 || tall > 1)
        return SLOT_MANY_TILES;
    int mask = 1 | wide << 1 | tall << 2 | (wide & tall) << 3;   /* wide, tall: 0 or 1 */
    return (RT_FRONT_FACE(*rt) ? BLOCK_FRONT_BIT : 0) | mask << BLOCK_MASK_SHIFT | (ty * tiles_x + tx);
}

/* bin_in_tile() for each tile of a block word */
ALWAYS_INLINE void bin_in_block(int word, int slot, int tiles_x, const bins_t *bins)
{
    int first = word & ((1 << BLOCK_MASK_SHIFT) - 1), mask = word >> BLOCK_MASK_SHIFT & 15;
    int front = (word & BLOCK_FRONT_BIT) != 0;
    for (int k = 0; k < 4; ++k)
        if (mask & (1 << k))
            bin_in_tile(first + k % 2 + k / 2 * tiles_x, slot, front, bins);
}

/* bin_in_tile() for each tile of a larger pixel range that the screen triangle may cover */
void bin_in_tiles(const raster_tri_t *rt, int4 pixels, int slot, int tiles_x, const bins_t *bins)
{
    edge_t e[3];
    triangle_edges(rt, e);
    for (int ty = pixels.y / TILE_H; ty <= pixels.w / TILE_H; ++ty)
        for (int tx = pixels.x / TILE_W; tx <= pixels.z / TILE_W; ++tx)
            if (tile_touches_triangle(e, tx, ty))
                bin_in_tile(ty * tiles_x + tx, slot, RT_FRONT_FACE(*rt), bins);
}

#endif
