/* Stage 2, triangle setup: per triangle, its world face normal, culling, clipping, and the fixed-point screen
 * triangles the raster stage scans, each counted in the tiles it may cover (the first half of binning, done
 * here while the triangle is at hand), with a word per slot that saves the bin stage most records (bin.h).
 * SETUP_LANES (8) triangles a work-item: their projection to the screen grid is made for all of them at once, in
 * vector lanes, and the rest a triangle at a time.
 * Build options: SETUP_LANES, CULL_BACK, TILE_W, TILE_H, MATH_FAST. */
#include "hints.h"
#include "precision.h"
#include "rounding.h"
#include "clip.h"
#include "bin.h"

/* Where clip space lands, and where setup puts the frame's screen triangles. The frame_params_t fields setup
 * reads are copied here by value: read through a pointer to the kernel's argument, they made setup slower
 * (docs/performance.md). */
typedef struct {
    int image_width, image_height;        /* px: the whole image */
    int2 origin;                          /* px: the drawn region's first pixel in the image */
    float guard_x, guard_y;               /* the guard band's half-widths in NDC */
    int width, height, tiles_x;           /* px: the drawn region; its tiles per row */
    int n_tris, overflow_capacity;
    __global raster_tri_t *raster_tris;   /* slots [0, n_tris): the triangles' own, then the overflow's */
    __global int *slot_words;             /* per slot, for the bin stage: see SLOT_EMPTY in bin.h */
    __global piece_bary_t *piece_barys;   /* a clipped piece's, at its slot */
    __global frame_counts_t *counts;
    __global int *tile_counts;            /* screen triangles per tile */
} screen_tris_t;

/* A vertex on the screen grid of the drawn region; inside the guard band |x|, |y| < 2^29. */
typedef struct {
    int x, y;
    float z, inv_w;
} screen_vertex_t;

#if SETUP_LANES != 8
#error "SETUP_LANES must be 8"
#endif
#if CLIP_MAX_VERTICES > SETUP_LANES
#error "a clipped polygon's vertices are projected in one set of lanes"
#endif

/* A value per lane, read one by one (.s[k]) or as a vector (.v): no vload8(), which PyPI's PoCL 3.0 calls */
typedef union {
    float s[8];
    float8 v;
} setup_floats;

typedef union {
    int s[8];
    int8 v;
} setup_ints;

/* A vertex a lane, in clip space: one vertex of each lane's triangle, or a clipped polygon's vertices */
typedef struct {
    setup_floats x, y, z, w;
} clip_lanes_t;

void put_clip_lane(clip_lanes_t *c, int k, float4 p)
{
    c->x.s[k] = p.x;
    c->y.s[k] = p.y;
    c->z.s[k] = p.z;
    c->w.s[k] = p.w;
}

/* The lanes not `inside` every clipping plane, whose w may be 0 or negative, made a vertex at the origin: its
 * projection is finite, and unused */
void keep_inside(clip_lanes_t *c, int8 inside)
{
    c->x.v = inside ? c->x.v : (float8)0.0f;
    c->y.v = inside ? c->y.v : (float8)0.0f;
    c->z.v = inside ? c->z.v : (float8)0.0f;
    c->w.v = inside ? c->w.v : (float8)1.0f;
}

/* A vertex a lane, on the screen grid */
typedef struct {
    setup_ints x, y;
    setup_floats z, inv_w;
} screen_lanes_t;

/* Clip space to the screen grid, for the 8 lanes at once. A crop's grid is the image's shifted by whole pixels, so
 * that its pixels are the full image's bits. */
void to_screen_lanes(const clip_lanes_t *c, const screen_tris_t *view, screen_lanes_t *s)
{
    float8 inv_w = 1.0f / c->w.v;
    float8 xs = (c->x.v * inv_w + 1.0f) * (0.5f * view->image_width);
    float8 ys = (1.0f - c->y.v * inv_w) * (0.5f * view->image_height);   /* NDC y = +1 is the top row */
    s->x.v = round_to_int8(xs * (float)SUBPIXEL) - SUBPIXEL * view->origin.x;
    s->y.v = round_to_int8(ys * (float)SUBPIXEL) - SUBPIXEL * view->origin.y;
    s->z.v = 0.5f * (c->z.v * inv_w + 1.0f);
    s->inv_w.v = inv_w;
}

screen_vertex_t lane_vertex(const screen_lanes_t *s, int k)
{
    screen_vertex_t v = {s->x.s[k], s->y.s[k], s->z.s[k], s->inv_w.s[k]};
    return v;
}

/* Twice the signed area of (a, b, c), y down: below 2^61 inside the guard band */
long area2(screen_vertex_t a, screen_vertex_t b, screen_vertex_t c)
{
    return (long)(b.x - a.x) * (c.y - a.y) - (long)(c.x - a.x) * (b.y - a.y);
}

/* Screen triangle (a, b, c) of positive area area2(a, b, c), as the raster stage wants it; piece is its
 * RT_PIECE */
raster_tri_t make_raster_tri(screen_vertex_t a, screen_vertex_t b, screen_vertex_t c, long twice_area, int tri,
                             int piece)
{
    raster_tri_t rt;
    rt.x = (int4)(a.x, b.x, c.x, tri);
    rt.y = (int4)(a.y, b.y, c.y, piece);
    rt.z_over_area = (float4)(a.z, b.z, c.z, 0.0f) / (float)twice_area;
    RT_NEAREST_Z(rt) = min(min(a.z, b.z), c.z);
    rt.inv_w = (float4)(a.inv_w, b.inv_w, c.inv_w, 0.0f);
    return rt;
}


/* Stores rt and its slot word at `slot`, or in the overflow area when slot < 0, and counts it in the tiles it
 * may cover. Returns the slot used, or -1 where there is nothing to draw: no pixel centre of the region in its
 * bounding box, or an overflow past its capacity (the host sees the count pass it, grows the area and redoes the
 * frame). */
ALWAYS_INLINE int put_screen_tri(const raster_tri_t *rt, int slot, const screen_tris_t *out)
{
    int4 pixels = covered_pixel_range(bounding_box(rt), out->width, out->height);
    if (pixels.x > pixels.z || pixels.y > pixels.w)
        return -1;
    if (slot < 0) {
        int extra = atomic_inc(&out->counts->overflow_pieces);
        if (extra >= out->overflow_capacity)
            return -1;
        slot = out->n_tris + extra;
    }
    int word = slot_word(rt, pixels, out->tiles_x);
    bins_t counting = {out->tile_counts, 0, 0, 0};
    if (word == SLOT_MANY_TILES)
        bin_in_tiles(rt, pixels, slot, out->tiles_x, &counting);
    else
        bin_in_block(word, slot, out->tiles_x, &counting);
    out->raster_tris[slot] = *rt;
    out->slot_words[slot] = word;
    return slot;
}

#ifdef CULL_BACK
#define CULLED(area2) ((area2) > 0)     /* clockwise on screen: a back face */
#else
#define CULLED(area2) 0
#endif

/* Triangle t, inside every clipping plane: one screen triangle, from its vertices on the grid. Returns whether it
 * is drawn. */
ALWAYS_INLINE int set_up_whole(screen_vertex_t v0, screen_vertex_t v1, screen_vertex_t v2, int t,
                               const screen_tris_t *out)
{
    /* in y-down coordinates a counter-clockwise (front) face has negative area */
    long area = area2(v0, v1, v2);
    if (area == 0 || CULLED(area))
        return 0;
    /* a front face swaps its last two vertices, which RT_PIECE -1 records for the raster stage's barycentrics */
    raster_tri_t rt = area < 0 ? make_raster_tri(v0, v2, v1, -area, t, -1) : make_raster_tri(v0, v1, v2, area, t, 0);
    return put_screen_tri(&rt, t, out) >= 0;
}

/* Triangle t, crossing a clipping plane: its clipped polygon's fan. The first piece takes the triangle's slot, the
 * rest go to the overflow area, each with its vertices' barycentrics. Returns whether any piece is drawn. */
int set_up_clipped(const float4 c[3], int t, const screen_tris_t *out)
{
    clip_polygon_t poly;
    clip_triangle(c, out->guard_x, out->guard_y, &poly);
    if (poly.count < 3)
        return 0;
    /* the lanes past the polygon's last vertex repeat it */
    clip_lanes_t pos;
    for (int k = 0; k < SETUP_LANES; ++k)
        put_clip_lane(&pos, k, poly.pos[min(k, poly.count - 1)]);
    screen_lanes_t projected;
    to_screen_lanes(&pos, out, &projected);
    screen_vertex_t screen[CLIP_MAX_VERTICES];
    for (int k = 0; k < poly.count; ++k)
        screen[k] = lane_vertex(&projected, k);
    /* facing is the whole polygon's */
    long area = 0;
    for (int k = 1; k + 1 < poly.count; ++k)
        area += area2(screen[0], screen[k], screen[k + 1]);
    if (area == 0 || CULLED(area))
        return 0;
    int slot = t;
    for (int k = 1; k + 1 < poly.count; ++k) {
        long piece = area2(screen[0], screen[k], screen[k + 1]);
        /* a piece of zero area covers nothing; one folded over by snapping (its orientation against the
         * polygon's) would cover pixels twice */
        if (piece == 0 || (piece > 0) != (area > 0))
            continue;
        int a = piece > 0 ? k : k + 1, b = piece > 0 ? k + 1 : k;
        /* a + b: distinct for each piece of the fan, and above 0 */
        raster_tri_t rt = make_raster_tri(screen[0], screen[a], screen[b], piece > 0 ? piece : -piece, t, a + b);
        int used = put_screen_tri(&rt, slot, out);
        if (used < 0)
            continue;
        out->piece_barys[used].vertex[0] = poly.bary[0];
        out->piece_barys[used].vertex[1] = poly.bary[a];
        out->piece_barys[used].vertex[2] = poly.bary[b];
        slot = -1;
    }
    return slot < 0;
}

/* Where the lanes' triangles lie: wholly beyond the far plane, inside every clipping plane (clip.h's
 * plane_distance() tests, for all three vertices), or neither, crossing one, for set_up_clipped() */
#define BEYOND_FAR 1
#define INSIDE_ALL 2

int8 lanes_place(const clip_lanes_t c[3], float guard_x, float guard_y)
{
    int8 beyond_far = (c[0].z.v > c[0].w.v) & (c[1].z.v > c[1].w.v) & (c[2].z.v > c[2].w.v);
    int8 inside = (int8)-1;
    for (int v = 0; v < 3; ++v) {
        float8 x = c[v].x.v, y = c[v].y.v, z = c[v].z.v, w = c[v].w.v;
        inside &= (z + w >= 0.0f) & (guard_x * w - x >= 0.0f) & (guard_x * w + x >= 0.0f) &
                  (guard_y * w - y >= 0.0f) & (guard_y * w + y >= 0.0f);
    }
    return beyond_far ? (int8)BEYOND_FAR : inside ? (int8)INSIDE_ALL : (int8)0;
}

/* Triangle t's unit world face normal, from the object-space one, into *n; 0 where it has no direction (zero area
 * in space: the triangle covers no pixel), which the result says */
int world_face_normal(int t, int mesh, __global const float4 *face_normals, __global const mesh_xform_t *xforms,
                      float3 *n)
{
    __global const mesh_xform_t *xf = &xforms[mesh];
    float4 n_obj = (float4)(face_normals[t].xyz, 0.0f);
    float3 world = (float3)(dot(xf->normal[0], n_obj), dot(xf->normal[1], n_obj), dot(xf->normal[2], n_obj));
    float n_len = LENGTH(world);
    *n = n_len > 0.0f ? world / n_len : (float3)0.0f;
    return n_len > 0.0f;
}

__kernel void setup_triangles(frame_params_t frame,
                              __global const int4 *faces,            /* vertex indices, .w = mesh index */
                              __global const float4 *clip,
                              __global const float4 *face_normals,   /* object space, unit or zero */
                              __global const mesh_xform_t *xforms,
                              __global raster_tri_t *raster_tris,    /* n_tris slots, then the overflow */
                              __global int *slot_words,              /* the same slots' (bin.h) */
                              __global piece_bary_t *piece_barys,    /* a clipped piece's, at its slot */
                              __global frame_counts_t *counts,       /* zeroed */
                              __global int *tile_counts,             /* zeroed */
                              __global float4 *tri_normals)          /* out: unit world face normal; .w: 1
                                                                      * where some of the triangle is drawn */
{
    int first = get_global_id(0) * SETUP_LANES;
    if (first >= frame.n_tris)
        return;
    int count = min(SETUP_LANES, frame.n_tris - first);
    screen_tris_t out = {frame.image_size.x, frame.image_size.y, frame.origin, frame.guard_ndc.x, frame.guard_ndc.y,
                         frame.region_size.x, frame.region_size.y, frame.tiles_x, frame.n_tris,
                         frame.overflow_capacity, raster_tris, slot_words, piece_barys, counts, tile_counts};
    /* the lanes past the last triangle repeat it, and store nothing */
    int4 f[SETUP_LANES];
    clip_lanes_t c[3];
    for (int k = 0; k < SETUP_LANES; ++k) {
        f[k] = faces[first + min(k, count - 1)];
        int vertex[3] = {f[k].x, f[k].y, f[k].z};
        for (int v = 0; v < 3; ++v)
            put_clip_lane(&c[v], k, clip[vertex[v]]);
    }
    setup_ints place;
    place.v = lanes_place(c, out.guard_x, out.guard_y);
    /* only the lanes inside every plane are projected here */
    for (int v = 0; v < 3; ++v)
        keep_inside(&c[v], place.v == INSIDE_ALL);
    screen_lanes_t screen[3];
    for (int v = 0; v < 3; ++v)
        to_screen_lanes(&c[v], &out, &screen[v]);

    for (int k = 0; k < count; ++k) {
        int t = first + k;
        float3 n;
        int drawn = 0;
        if (world_face_normal(t, f[k].w, face_normals, xforms, &n)) {
            if (place.s[k] == INSIDE_ALL) {
                drawn = set_up_whole(lane_vertex(&screen[0], k), lane_vertex(&screen[1], k),
                                     lane_vertex(&screen[2], k), t, &out);
            } else if (place.s[k] != BEYOND_FAR) {
                float4 crossing[3] = {clip[f[k].x], clip[f[k].y], clip[f[k].z]};
                drawn = set_up_clipped(crossing, t, &out);
            }
        }
        if (!drawn)
            slot_words[t] = SLOT_EMPTY;
        tri_normals[t] = (float4)(n, drawn ? 1.0f : 0.0f);
    }
}
