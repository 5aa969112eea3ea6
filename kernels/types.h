/* Parameter structs shared by the host and every kernel. Mirrored field for field by the numpy dtypes in
 * clshade/layout.py (tests/test_layout.py checks that the sizes and offsets agree on the device). float4 is used
 * where float3 would do, so that the layout is the same on every OpenCL compiler. */
#ifndef CLSHADE_TYPES_H
#define CLSHADE_TYPES_H

#define LIGHT_POINT 1
#define LIGHT_DIRECTIONAL 2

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

/* One triangle as the raster stage sees it, after clipping (a clipped triangle becomes a fan of these), in one
 * 64-byte cache line: the raster stage reads one for every tile it is listed in. */
typedef struct {
    int4 x;              /* vertex x in 1/256 pixel (fixed point); .w: RT_TRI */
    int4 y;              /* vertex y in 1/256 pixel, growing down the image; .w: RT_PIECE */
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
