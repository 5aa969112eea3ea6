/* Lighting before rasterization, LANES points per work-item in vector lanes (lighting.h): Gouraud shading's
 * vertex colours (after the transform stage) and flat shading's triangle colours (after setup, which culls and
 * clips). The raster stage's shading (shade.h) only interpolates or looks them up.
 * Build options: LANES (4 or 8), plus lighting.h's. */
#include "lighting.h"

typedef real lane_vec3[3][LANES];

vec3_lanes load3(const lane_vec3 a)
{
    vec3_lanes v = {LOAD_LANES(a[0]), LOAD_LANES(a[1]), LOAD_LANES(a[2])};
    return v;
}

void put3(float4 v, int k, lane_vec3 a)
{
    a[0][k] = v.x;
    a[1][k] = v.y;
    a[2][k] = v.z;
}

/* Each lane's material: a single load when the lanes share one (one mesh, or most points of several). */
surface_lanes lane_surfaces(const int material[LANES], __global const material_t *materials)
{
    int shared = 1;
    for (int k = 1; k < LANES; ++k)
        shared &= material[k] == material[0];
    if (shared)
        return uniform_surface(&materials[material[0]]);
    lane_vec3 ambient, kd, ks;
    real exponent[LANES];
    for (int k = 0; k < LANES; ++k) {
        __global const material_t *m = &materials[material[k]];
        put3(m->ambient, k, ambient);
        put3(m->kd, k, kd);
        put3(m->ks, k, ks);
#ifdef MODEL_BLINN
        exponent[k] = m->beta;
#else
        exponent[k] = m->alpha;
#endif
    }
    surface_lanes s = {load3(ambient), load3(kd), load3(ks), LOAD_LANES(exponent)};
    return s;
}

/* LANES points to light: the work-item's from `first` on, `count` of them; the lanes past the last point
 * repeat it. lit[k] = 0: a colour that the later stages must not use (w = 0 in the buffer). */
typedef struct {
    lane_vec3 position, normal;
    int material[LANES], lit[LANES];
    int first, count;
} points_t;

/* This work-item's points of the n_points, into p; 0 where it has none. */
int take_points(points_t *p, int n_points)
{
    p->first = get_global_id(0) * LANES;
    p->count = min(LANES, n_points - p->first);
    return p->first < n_points;
}

int point_index(const points_t *p, int k)
{
    return p->first + min(k, p->count - 1);
}

/* Lights the points, clamps, and stores their colours, w = 1 where lit. */
void light_points(const points_t *p, __global const material_t *materials, __global const light_t *lights,
                  const frame_params_t *frame, __global float4 *colors)
{
    surface_lanes s = lane_surfaces(p->material, materials);
    vec3_lanes lit = illuminate(load3(p->position), load3(p->normal), &s, lights, frame->n_lights, frame->view_axis);
    vec3_lanes color = clamp3(lit, 0, 1);
    real r[LANES], g[LANES], b[LANES];
    STORE_LANES(color.x, r);
    STORE_LANES(color.y, g);
    STORE_LANES(color.z, b);
    for (int k = 0; k < p->count; ++k)
        colors[p->first + k] = p->lit[k] ? (float4)((float)r[k], (float)g[k], (float)b[k], 1.0f) : (float4)0.0f;
}

/* Gouraud shading: each vertex lit with its normal; w = 0 for a vertex without a normal, which the shading
 * lights with the face normal of the triangle being drawn. */
__kernel void light_vertices(frame_params_t frame,
                             __global const shading_vertex_t *vertices,
                             __global const int *vertex_mesh,
                             __global const material_t *materials,
                             __global const light_t *lights,
                             __global float4 *lit_colors)
{
    points_t p;
    if (!take_points(&p, frame.n_vertices))
        return;
    for (int k = 0; k < LANES; ++k) {
        int v = point_index(&p, k);
        shading_vertex_t vertex = vertices[v];
        put3(vertex.position, k, p.position);
        put3(vertex.normal, k, p.normal);
        p.material[k] = vertex_mesh[v];
        p.lit[k] = vertex.normal.w > 0.0f;
    }
    light_points(&p, materials, lights, &frame, lit_colors);
}

/* Flat shading: each drawn triangle lit once, at its centroid with its face normal. */
__kernel void light_triangles(frame_params_t frame,
                              __global const int4 *faces,            /* vertex indices, .w = mesh index */
                              __global const shading_vertex_t *vertices,
                              __global const float4 *tri_normals,    /* setup's: .w = 1 where drawn */
                              __global const material_t *materials,
                              __global const light_t *lights,
                              __global float4 *lit_colors)
{
    points_t p;
    if (!take_points(&p, frame.n_tris))
        return;
    int drawn = 0;
    for (int k = 0; k < LANES; ++k) {
        p.lit[k] = tri_normals[point_index(&p, k)].w > 0.0f;
        drawn |= p.lit[k];
    }
    if (!drawn)
        return;
    for (int k = 0; k < LANES; ++k) {
        int t = point_index(&p, k);
        int4 f = faces[t];
        /* lit at the original triangle's centroid, also when the near plane clips it */
        put3((vertices[f.x].position + vertices[f.y].position + vertices[f.z].position) / 3.0f, k, p.position);
        put3(tri_normals[t], k, p.normal);
        p.material[k] = f.w;
    }
    light_points(&p, materials, lights, &frame, lit_colors);
}
