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

/* One triangle as the raster stage sees it, after clipping (a clipped triangle becomes a fan of these). */
typedef struct {
    int4 x;              /* vertex x in 1/256 pixel (fixed point), .w unused */
    int4 y;              /* vertex y in 1/256 pixel, growing down the image */
    float4 z;            /* window depth per vertex, 0 at near, 1 at far */
    float4 inv_w;        /* 1 / clip w per vertex, for perspective-correct interpolation */
    float4 bary[3];      /* barycentrics of each vertex in the original triangle (.xyz) */
    int tri;             /* the original triangle's index (its depth-tie rank); -1: nothing to draw */
    int piece;           /* its place in the triangle's clipped fan: the tie rank among its own pieces */
    int pad[2];
} raster_tri_t;

#endif
