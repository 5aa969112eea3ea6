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

/* Stores LANES colours from `first` on, `count` of them, w = 1 where `lit`: the later stages' mark of a colour. */
void store_colors(vec3_lanes color, const int lit[LANES], int first, int count, __global float4 *colors)
{
    real r[LANES], g[LANES], b[LANES];
    STORE_LANES(color.x, r);
    STORE_LANES(color.y, g);
    STORE_LANES(color.z, b);
    for (int k = 0; k < count; ++k)
        colors[first + k] = lit[k] ? (float4)((float)r[k], (float)g[k], (float)b[k], 1.0f) : (float4)0.0f;
}

/* Gouraud shading: each vertex lit with its normal, clamped; w = 0 for a vertex without a normal, which the
 * shading lights with the face normal of the triangle being drawn. */
__kernel void light_vertices(int n_vertices,
                             __global const float4 *world,
                             __global const float4 *normals,         /* the transform stage's; w = 0: none */
                             __global const int *vertex_mesh,
                             __global const material_t *materials,
                             __global const light_t *lights, int n_lights,
                             __global float4 *colors)
{
    int first = get_global_id(0) * LANES;
    if (first >= n_vertices)
        return;
    int count = min(LANES, n_vertices - first);
    lane_vec3 position, normal;
    int material[LANES], lit[LANES];
    /* the lanes past the last vertex repeat it */
    for (int k = 0; k < LANES; ++k) {
        int v = first + min(k, count - 1);
        float4 n = normals[v];
        put3(world[v], k, position);
        put3(n, k, normal);
        material[k] = vertex_mesh[v];
        lit[k] = n.w > 0.0f;
    }
    surface_lanes s = lane_surfaces(material, materials);
    store_colors(clamp3(illuminate(load3(position), load3(normal), &s, lights, n_lights), 0, 1), lit, first, count,
                 colors);
}

/* Flat shading: each drawn triangle lit once, at its centroid with its face normal. */
__kernel void light_triangles(int n_tris,
                              __global const int4 *faces,            /* vertex indices, .w = mesh index */
                              __global const float4 *world,
                              __global const float4 *tri_normals,    /* setup's: .w = 1 where drawn */
                              __global const material_t *materials,
                              __global const light_t *lights, int n_lights,
                              __global float4 *tri_colors)
{
    int first = get_global_id(0) * LANES;
    if (first >= n_tris)
        return;
    int count = min(LANES, n_tris - first);
    /* the lanes past the last triangle repeat it */
    int drawn[LANES], any_drawn = 0;
    for (int k = 0; k < LANES; ++k) {
        drawn[k] = tri_normals[first + min(k, count - 1)].w > 0.0f;
        any_drawn |= drawn[k];
    }
    if (!any_drawn)
        return;
    lane_vec3 centroid, normal;
    int material[LANES];
    for (int k = 0; k < LANES; ++k) {
        int t = first + min(k, count - 1);
        int4 f = faces[t];
        /* lit at the original triangle's centroid, also when the near plane clips it */
        put3((world[f.x] + world[f.y] + world[f.z]) / 3.0f, k, centroid);
        put3(tri_normals[t], k, normal);
        material[k] = f.w;
    }
    surface_lanes s = lane_surfaces(material, materials);
    store_colors(clamp3(illuminate(load3(centroid), load3(normal), &s, lights, n_lights), 0, 1), drawn, first, count,
                 tri_colors);
}
