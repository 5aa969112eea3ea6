/* Stage 4, rasterization: scanline traversal of each binned triangle's rows inside a tile, with a depth test at
 * each sample (samples.h), into the tile's visibility buffer (tile.h), which stage 5 (shade.h) then colours,
 * each pixel once, and outputs.h writes the per-pixel outputs of (or debug_output.h its coverage counts).
 * One work-item per tile, its visibility buffer in private memory: tiles run in parallel and none writes
 * another's pixels, and nothing of the buffer goes through global memory. A triangle is walked only over the
 * tile rows and columns its bounding box spans, eight pixels of a row at a time in vector lanes, so that a CPU
 * compiler maps them to SIMD instructions.
 * Build options: TILE_W (a multiple of 8), TILE_H; SAMPLES; OUTPUT_COLOR and shade.h's, outputs.h's; or
 * COVERAGE_COUNT (debug_output.h). */
#include "hints.h"
#include "masks.h"
#include "raster_tri.h"
#include "tile.h"
#if defined(COVERAGE_COUNT)
#include "debug_output.h"
#else
#ifdef OUTPUT_COLOR
#include "shade.h"
#else
typedef uchar channel;   /* no colour image: its argument is a placeholder */
#endif
#include "outputs.h"
#endif

/* A tile row is walked in chunks of 8 lanes: 16-wide vectors in function arguments break PyPI's PoCL 3.0. */
#define CHUNK 8
#if TILE_W % CHUNK != 0
#error "TILE_W must be a multiple of 8"
#endif
typedef int8 chunk_int;
typedef float8 chunk_float;
#define LANE_INDEX ((chunk_int)(0, 1, 2, 3, 4, 5, 6, 7))

/* A triangle whose bounding box is below B = 7 * 2^12 grid units (112 px) each way is small: draw_small() evaluates
 * its edge functions at samples at most 8 px left or right of the box and a pixel below it, where a vertex's
 * offset is at most B + 2048 across and B + 256 down, so they stay below 2 B^2 + 2304 B < 1.8 * 2^30 in magnitude,
 * exact in int lanes. */
#define SMALL_EXTENT (7 << 12)

/* The depth test's order: nearest wins, the lower triangle index on exact ties, then the earlier piece of one
 * clipped triangle (pieces never overlap but where snapping folded one away); never the list order, which is
 * the scheduling's. Component-wise on rows. */
#define NEARER(z, tri, piece, best_z, best_tri, best_piece) \
    ((z) < (best_z) || ((z) == (best_z) && ((tri) < (best_tri) || ((tri) == (best_tri) && (piece) < (best_piece)))))

/* The farthest depth the tile's pixels hold so far: 2 while any pixel is empty, a padding pixel past the image's
 * edge included (it stays empty). */
float farthest_depth(const tile_t *tile)
{
    chunk_float farthest = (chunk_float)0.0f;
    for (int r = 0; r < LAYER_ROWS; ++r)
        for (int c = 0; c < TILE_W; c += CHUNK)
            farthest = max(farthest, ROW_CHUNK(tile->z[r], c));
    float4 of_halves = max(farthest.lo, farthest.hi);
    float2 of_quarters = max(of_halves.lo, of_halves.hi);
    return max(of_quarters.x, of_quarters.y);
}

/* Would the triangle fail the depth test at every pixel of a tile whose depths are all at most `farthest`? Its
 * depth at a covered pixel centre, as draw_chunk() computes it, is a sum of non-negative terms, each within a few
 * roundings (2^-21 relative in all) of its exact share of a blend that is never nearer than the nearest vertex;
 * the margin of 2^-20 makes the answer certain, so that skipping such a triangle changes no bit of any pixel.
 * Depths at or below 2^-60 (at the near plane) are never skipped: their terms could underflow. */
int hidden_behind(const raster_tri_t *rt, float farthest)
{
    float nearest = RT_NEAREST_Z(*rt);
    return nearest > 0x1.0p-60f && nearest * (1.0f - 0x1.0p-20f) > farthest;
}

/* A listed triangle as the traversal draws it. */
typedef struct {
    raster_tri_t rt;
    edge_t e[3];
#ifdef INTERPOLATES
    float4 bary[3];          /* a clipped piece's vertices' barycentrics in the original triangle */
#endif
} drawn_tri_t;

/* Depth-tests the chunk at row r, column c of the visibility buffer against the triangle and keeps the winners
 * with their perspective-correct barycentrics. e0, e1, e2: the unbiased edge values at the lanes' samples;
 * covered: the lanes inside the triangle, by the exact integer test. */
ALWAYS_INLINE void draw_chunk(tile_t *tile, int r, int c, const drawn_tri_t *t, chunk_float e0, chunk_float e1,
                              chunk_float e2, chunk_int covered)
{
    /* window depth is affine on screen: the screen-space barycentric blend of the vertices'; nothing beyond far */
    chunk_float z = e0 * t->rt.z_over_area.x + e1 * t->rt.z_over_area.y + e2 * t->rt.z_over_area.z;
    covered &= z <= 1.0f;
#ifdef COVERAGE_COUNT
    ROW_CHUNK(tile->tri[r], c) = ROW_CHUNK(tile->tri[r], c) + (covered & 1);
#else
    chunk_float best_z = ROW_CHUNK(tile->z[r], c);
    chunk_int best_tri = ROW_CHUNK(tile->tri[r], c), best_piece = ROW_CHUNK(tile->piece[r], c);
    chunk_int win = covered & NEARER(z, RT_TRI(t->rt), RT_PIECE(t->rt), best_z, best_tri, best_piece);
    ROW_CHUNK(tile->z[r], c) = win ? z : best_z;
    ROW_CHUNK(tile->tri[r], c) = win ? (chunk_int)RT_TRI(t->rt) : best_tri;
    ROW_CHUNK(tile->piece[r], c) = win ? (chunk_int)RT_PIECE(t->rt) : best_piece;
#ifdef INTERPOLATES
    /* perspective-correct: the vertices' original-triangle barycentrics weighted by 1/w, over the weights' sum.
     * Computed for every lane and kept where it wins: skipping chunks where no lane wins mispredicts often
     * enough to cost more. */
    chunk_float q0 = e0 * t->rt.inv_w.x, q1 = e1 * t->rt.inv_w.y, q2 = e2 * t->rt.inv_w.z;
    chunk_float b1_sum, b2_sum;
    /* a whole triangle's vertex barycentrics are unit vectors: its b1 and b2 sums are q1 and q2, or swapped */
    if (RT_PIECE(t->rt) == 0) {
        b1_sum = q1;
        b2_sum = q2;
    } else if (RT_PIECE(t->rt) < 0) {
        b1_sum = q2;
        b2_sum = q1;
    } else {
        b1_sum = q0 * t->bary[0].y + q1 * t->bary[1].y + q2 * t->bary[2].y;
        b2_sum = q0 * t->bary[0].z + q1 * t->bary[1].z + q2 * t->bary[2].z;
    }
    ROW_CHUNK(tile->b1_sum[r], c) = win ? b1_sum : ROW_CHUNK(tile->b1_sum[r], c);
    ROW_CHUNK(tile->b2_sum[r], c) = win ? b2_sum : ROW_CHUNK(tile->b2_sum[r], c);
    ROW_CHUNK(tile->weight[r], c) = win ? q0 + q1 + q2 : ROW_CHUNK(tile->weight[r], c);
#endif
#endif
}

/* A small triangle: edge values in int lanes, stepped exactly from row to row, over the chunks of its
 * bounding box's columns, at each pixel's sample at `offset`; image row `row` is buffer row row + row_base.
 * Every chunk is depth-tested, covered or not: skipping those no lane of which is covered mispredicts often
 * enough to cost more. */
void draw_small(tile_t *tile, const drawn_tri_t *t, int x_first, int row_base, int row_first, int row_last,
                int col_first, int col_last, int2 offset)
{
    for (int c = col_first / CHUNK * CHUNK; c <= col_last; c += CHUNK) {
        long px = SAMPLE_POINT(x_first + c, offset.x), py = SAMPLE_POINT(row_first, offset.y);
        chunk_int e0 = (int)edge_value(&t->e[0], px, py) - (int)(SUBPIXEL * t->e[0].dy) * LANE_INDEX;
        chunk_int e1 = (int)edge_value(&t->e[1], px, py) - (int)(SUBPIXEL * t->e[1].dy) * LANE_INDEX;
        chunk_int e2 = (int)edge_value(&t->e[2], px, py) - (int)(SUBPIXEL * t->e[2].dy) * LANE_INDEX;
        for (int row = row_first; row <= row_last; ++row) {
            chunk_int covered = (e0 + (int)t->e[0].bias >= 0) & (e1 + (int)t->e[1].bias >= 0) &
                                (e2 + (int)t->e[2].bias >= 0);
            draw_chunk(tile, row + row_base, c, t, convert_float8(e0), convert_float8(e1), convert_float8(e2),
                       covered);
            e0 += (int)(SUBPIXEL * t->e[0].dx);
            e1 += (int)(SUBPIXEL * t->e[1].dx);
            e2 += (int)(SUBPIXEL * t->e[2].dx);
        }
    }
}

/* A chunk's 64-bit edge values, as two halves of four lanes: eight-lane long vectors (512 bits) break PyPI's
 * PoCL 3.0 on CPUs without AVX-512 */
typedef struct {
    long4 lo, hi;
} long_chunk;

long_chunk add_long_chunk(long_chunk a, long b)
{
    long_chunk sum = {a.lo + b, a.hi + b};
    return sum;
}

chunk_int covered_by_edge(long_chunk e, long bias)
{
    return (chunk_int)(convert_int4(e.lo + bias >= 0), convert_int4(e.hi + bias >= 0));
}

/* lane by lane: LLVM 14's x86 backend (PyPI's PoCL 3.0) fails on the vector conversion */
chunk_float float_of_long_chunk(long_chunk e)
{
    return (chunk_float)((float)e.lo.s0, (float)e.lo.s1, (float)e.lo.s2, (float)e.lo.s3, (float)e.hi.s0,
                         (float)e.hi.s1, (float)e.hi.s2, (float)e.hi.s3);
}

/* The edge's values at the chunk's eight samples from (px, py) rightwards */
long_chunk edge_chunk(const edge_t *e, long px, long py)
{
    long first = edge_value(e, px, py), step = SUBPIXEL * e->dy;
    long4 lane = (long4)(0, 1, 2, 3);
    long_chunk values = {first - step * lane, first - step * (lane + 4)};
    return values;
}

/* A large triangle: 64-bit edge values (up to 2^61 inside the guard band), in long lanes; the rest as
 * draw_small()'s. */
void draw_large(tile_t *tile, const drawn_tri_t *t, int x_first, int row_base, int row_first, int row_last,
                int col_first, int col_last, int2 offset)
{
    for (int c = col_first / CHUNK * CHUNK; c <= col_last; c += CHUNK) {
        long px = SAMPLE_POINT(x_first + c, offset.x), py = SAMPLE_POINT(row_first, offset.y);
        long_chunk e0 = edge_chunk(&t->e[0], px, py), e1 = edge_chunk(&t->e[1], px, py);
        long_chunk e2 = edge_chunk(&t->e[2], px, py);
        for (int row = row_first; row <= row_last; ++row) {
            chunk_int covered = covered_by_edge(e0, t->e[0].bias) & covered_by_edge(e1, t->e[1].bias) &
                                covered_by_edge(e2, t->e[2].bias);
            if (ANY8(covered))
                draw_chunk(tile, row + row_base, c, t, float_of_long_chunk(e0), float_of_long_chunk(e1),
                           float_of_long_chunk(e2), covered);
            e0 = add_long_chunk(e0, SUBPIXEL * t->e[0].dx);
            e1 = add_long_chunk(e1, SUBPIXEL * t->e[1].dx);
            e2 = add_long_chunk(e2, SUBPIXEL * t->e[2].dx);
        }
    }
}

/* An empty visibility buffer: nothing drawn, every depth beyond the far plane */
ALWAYS_INLINE void clear_tile(tile_t *tile)
{
    for (int r = 0; r < LAYER_ROWS; ++r) {
        for (int c = 0; c < TILE_W; c += CHUNK) {
            ROW_CHUNK(tile->z[r], c) = (chunk_float)2.0f;
#ifdef COVERAGE_COUNT
            ROW_CHUNK(tile->tri[r], c) = (chunk_int)0;
#else
            ROW_CHUNK(tile->tri[r], c) = (chunk_int)-1;
#endif
            ROW_CHUNK(tile->piece[r], c) = (chunk_int)0;
#ifdef INTERPOLATES
            ROW_CHUNK(tile->b1_sum[r], c) = (chunk_float)0.0f;
            ROW_CHUNK(tile->b2_sum[r], c) = (chunk_float)0.0f;
            ROW_CHUNK(tile->weight[r], c) = (chunk_float)1.0f;   /* the background's barycentrics: 0 */
#endif
        }
    }
}

/* Draws t (its t->rt read from `slot`) into the visibility buffer of the band of pixels [x_first, x_last] x
 * [y_first, y_last], at each layer's sample over the rows and columns whose samples its bounding box holds, by the
 * small or the large triangles' walk. */
ALWAYS_INLINE void draw_triangle(tile_t *tile, drawn_tri_t *t, int slot, __global const piece_bary_t *piece_barys,
                                 int x_first, int y_first, int x_last, int y_last, int2 region_size)
{
    int4 box = bounding_box(&t->rt);
    /* the tile's list holds only triangles that may sample its rows: with one band (one sample), this band's */
    if (BAND_H < TILE_H) {
        int4 pixels = covered_pixel_range(box, region_size.x, region_size.y);
        if (pixels.y > y_last || pixels.w < y_first)
            return;
    }
#ifdef INTERPOLATES
    if (RT_PIECE(t->rt) > 0) {
        piece_bary_t bary = piece_barys[slot];
        for (int v = 0; v < 3; ++v)
            t->bary[v] = bary.vertex[v];
    }
#endif
    triangle_edges(&t->rt, t->e);
#ifdef MULTISAMPLE
    /* 1 / w over twice the area: the barycentric sums are then those of the original triangle's plane, the same
     * for each piece of a clipped one, which resolve.h adds up over a pixel's samples of the triangle */
    t->rt.inv_w /= (float)edge_value(&t->e[0], t->rt.x.x, t->rt.y.x);
#endif
    int small = box.z - box.x < SMALL_EXTENT && box.w - box.y < SMALL_EXTENT;
    for (int layer = 0; layer < RASTER_LAYERS; ++layer) {
        int2 offset = sample_offset(layer);
        int4 pixels = sampled_pixel_range(box, region_size.x, region_size.y, offset);
        int row_first = max_int(y_first, pixels.y), row_last = min_int(y_last, pixels.w);
        int col_first = max_int(0, pixels.x - x_first), col_last = min_int(x_last, pixels.z) - x_first;
        int row_base = LAYER_ROW(layer, -y_first);
        if (small)
            draw_small(tile, t, x_first, row_base, row_first, row_last, col_first, col_last, offset);
        else
            draw_large(tile, t, x_first, row_base, row_first, row_last, col_first, col_last, offset);
    }
}

/* Draws the tile's list into the visibility buffer of its band of pixels [x_first, x_last] x [y_first, y_last].
 * The list holds the tile's front faces first. Drawn first, they hide what lies behind them wherever a closed
 * mesh is seen from outside, so the rest (its back faces, and clipped pieces) is then tested against the farthest
 * depth they left, a triangle at a time: half the triangles of a closed mesh drawn with cull "none" are skipped,
 * whole. */
ALWAYS_INLINE void draw_band(tile_t *tile, tile_bin_t bin, int list_end, __global const int *tile_lists,
                             __global const raster_tri_t *raster_tris, __global const piece_bary_t *piece_barys,
                             int x_first, int y_first, int x_last, int y_last, int2 region_size)
{
    clear_tile(tile);
    float farthest = 2.0f;   /* hides nothing but triangles beyond the far plane, which cover nothing */
    /* each record is read one triangle ahead, so that its cache miss overlaps the drawing of the one before; an
     * empty list reads slot 0, which always exists, and uses nothing of it */
    int k = bin.start;
    int next_slot = k < list_end ? tile_lists[k] : 0;
    raster_tri_t next = raster_tris[next_slot];
    for (; k < list_end; ++k) {
        int slot = next_slot;
        drawn_tri_t t;
        t.rt = next;
        next_slot = tile_lists[min_int(k + 1, list_end - 1)];
        next = raster_tris[next_slot];
        if (k == bin.front)
            farthest = farthest_depth(tile);
        if (!hidden_behind(&t.rt, farthest))
            draw_triangle(tile, &t, slot, piece_barys, x_first, y_first, x_last, y_last, region_size);
    }
}

__kernel void rasterize_tiles(frame_params_t frame,
                              __global const raster_tri_t *raster_tris,
                              __global const piece_bary_t *piece_barys,
                              __global const tile_bin_t *tile_bins,
                              __global const int *tile_lists,
                              __global const int4 *faces,
                              __global const shading_vertex_t *vertices,
                              __global const float4 *tri_normals,
                              __global const float4 *lit_colors,
                              __global const material_t *materials,
                              __global const light_t *lights,
                              __global channel *image,        /* packed RGB, or the debug output */
                              __global int *planes)           /* the per-pixel outputs (outputs.h) */
{
    int tile_index = get_global_id(0);
    if (tile_index >= frame.n_tiles)
        return;
    int x_first = tile_index % frame.tiles_x * TILE_W, y_first = tile_index / frame.tiles_x * TILE_H;
    int x_last = min(x_first + TILE_W, frame.region_size.x) - 1;
    int y_last = min(y_first + TILE_H, frame.region_size.y) - 1;
    tile_bin_t bin = tile_bins[tile_index];
    /* past the capacity the lists were not written: the host draws such a frame again */
    int list_end = bin.start + min(bin.count, frame.tile_list_capacity - bin.start);
#if defined(OUTPUT_COLOR) && !defined(PER_PIXEL_OUTPUTS)
    /* a tile no triangle meets is the background: no visibility buffer to clear, walk or read */
    if (list_end == bin.start) {
        write_background(x_first, y_first, x_last, y_last, frame.row_pitch, frame.background, image);
        return;
    }
#endif
#ifndef COVERAGE_COUNT
    shading_inputs_t in = {faces, vertices, tri_normals, lit_colors, materials, lights, frame.n_lights,
                           frame.row_pitch, frame.background, frame.view_axis, frame.eye_high, frame.eye_low,
                           frame.region_size};
#endif
    tile_t tile;
    for (int band_first = y_first; band_first <= y_last; band_first += BAND_H) {
        int band_last = min_int(band_first + BAND_H - 1, y_last);
        draw_band(&tile, bin, list_end, tile_lists, raster_tris, piece_barys, x_first, band_first, x_last,
                  band_last, frame.region_size);
#ifdef COVERAGE_COUNT
        write_coverage(&tile, x_first, band_first, x_last, band_last, frame.row_pitch, image);
#else
#ifdef OUTPUT_COLOR
        write_colors(&tile, x_first, band_first, x_last, band_last, &in, image);
#endif
#ifdef PER_PIXEL_OUTPUTS
        write_outputs(&tile, x_first, band_first, x_last, band_last, &in, planes);
#endif
#endif
    }
}
