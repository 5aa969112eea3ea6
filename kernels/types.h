/* Parameter structs shared by the host and every kernel. Mirrored field for field by the numpy dtypes in
 * clshade/layout.py (tests/test_layout.py checks that the sizes and offsets agree on the device). float4 is used
 * where float3 would do, so that the layout is the same on every OpenCL compiler. */
#ifndef CLSHADE_TYPES_H
#define CLSHADE_TYPES_H

#define LIGHT_POINT 1
#define LIGHT_DIRECTIONAL 2

/* The screen grid of the raster stages: vertices snap to 1/SUBPIXEL pixel (the contract allows no coarser). */
#define SUBPIXEL_BITS 8
#define SUBPIXEL (1 << SUBPIXEL_BITS)    /* grid units per pixel */
#define HALF_PIXEL (SUBPIXEL / 2)        /* grid units */

/* What every stage of a frame knows of it, passed by value to each kernel and filled by name on the host. */
typedef struct {
    int2 image_size;          /* px: the whole image, which clip space maps onto */
    int2 origin;              /* px: the drawn region's top-left pixel in the image (0, 0 but for a crop) */
    int2 region_size;         /* px: the drawn region, which the tiles cover */
    float2 guard_ndc;         /* the guard band's half-widths in NDC */
    int tiles_x;              /* tiles per row of the drawn region */
    int n_tiles;
    int n_vertices;
    int n_tris;               /* also the number of screen-triangle slots that are the triangles' own */
    int overflow_capacity;    /* screen-triangle slots after those, for clipped fans' further pieces */
    int tile_list_capacity;   /* entries of the tile lists */
    int n_lights;             /* direct lights (the ambient ones are folded into material_t) */
    int row_pitch;            /* px: the image's row length, a colour image's padded to whole LANES pixels */
    float4 background;        /* linear RGB */
    float4 view_axis;         /* the unit world direction the camera looks along: a depth is a point's offset
                               * from the eye along it, and an orthographic camera's v is its opposite */
    float4 eye_high, eye_low; /* the eye's world position as float32 and what that leaves of the float64 one:
                               * a world position output is its eye-relative point plus both */
} frame_params_t;

/* What a frame counts on the device: zeroed before setup and read back by the host with the image. A count past
 * its capacity in frame_params_t means the frame was not drawn whole: the host grows the buffer and draws it
 * again. */
typedef struct {
    int overflow_pieces;      /* setup's clipped pieces beyond the triangles' own slots */
    int tile_entries;         /* the scan's total of the tile lists (INT_MAX: 2^31 or more) */
} frame_counts_t;

/* A tile's list in the tile lists, and its cursors, placed by the scan from setup's count of the tile's screen
 * triangles (a plain int array, which the tiles' atomic counts keep dense). Binning writes front faces from the
 * start up and the rest from the end down, so that the list holds its front faces first (raster.cl says why). */
typedef struct {
    int start;                /* the list is [start, start + count) */
    int count;
    int front;                /* after binning: where the front faces end */
    int back;
} tile_bin_t;

typedef struct {
    float4 position;     /* point: eye-relative position; directional: unit vector toward the light */
    float4 diffuse;      /* I_d */
    float4 specular;     /* I_s */
    float4 attenuation;  /* a, b, c of 1 / (a + b d + c d^2) */
    int type;            /* LIGHT_POINT or LIGHT_DIRECTIONAL; ambient lights are folded into material_t */
    int pad[3];
} light_t;

typedef struct {
    float4 ambient;      /* ka * (sum of the ambient lights' I_a), precomputed on the host */
    float4 kd;
    float4 ks;
    float alpha;         /* Phong exponent */
    float beta;          /* Blinn-Phong exponent */
    int pad[2];
} material_t;

typedef struct {
    float4 model[3];     /* rows: recentred object space -> eye-relative world space (affine) */
    float4 mvp[4];       /* rows: recentred object space -> clip space */
    float4 normal[3];    /* rows: inverse transpose of the model matrix's upper 3x3 */
} mesh_xform_t;

/* A vertex as lighting sees it, the transform stage's output. */
typedef struct {
    float4 position;     /* eye-relative world position */
    float4 normal;       /* unit world normal; w = 0: none (the face normal of the triangle drawn stands in) */
} shading_vertex_t;

/* One triangle as the raster stage sees it, after clipping (a clipped triangle becomes a fan of these), in one
 * 64-byte cache line: the raster stage reads one for every tile it is listed in. */
typedef struct {
    int4 x;              /* vertex x in grid units (1/SUBPIXEL pixel); .w: RT_TRI */
    int4 y;              /* vertex y in grid units, growing down the image; .w: RT_PIECE */
    float4 z_over_area;  /* window depth per vertex (0 at near, 1 at far) over twice the triangle's area, the
                          * edge functions' sum: the depth at a point is then the sum of its edge values times
                          * these, with the division done once per triangle; .w: RT_NEAREST_Z */
    float4 inv_w;        /* 1 / clip w per vertex, for perspective-correct interpolation */
} raster_tri_t;
/* the original triangle's index (its depth-tie rank); an empty slot is marked in setup's slot words (bin.h) */
#define RT_TRI(rt) ((rt).x.w)
/* 0: the whole triangle, unclipped, its vertices' barycentrics (1, 0, 0), (0, 1, 0), (0, 0, 1); -1: the same
 * with the last two vertices swapped (setup's screen triangles turn counter-clockwise); above 0: a piece of its
 * clipped fan, and the tie rank among its pieces, with its vertices' barycentrics in piece_bary_t */
#define RT_PIECE(rt) ((rt).y.w)
/* an unclipped front face (counter-clockwise on screen, so setup swapped its last two vertices) */
#define RT_FRONT_FACE(rt) (RT_PIECE(rt) == -1)
/* the nearest of its vertices' window depths, which bounds its depth everywhere */
#define RT_NEAREST_Z(rt) ((rt).z_over_area.w)

/* A clipped piece's vertices' barycentrics in the original triangle (.xyz each), at the piece's slot. */
typedef struct {
    float4 vertex[3];
} piece_bary_t;

#endif
