/* Stage 2b, flat shading's colours: each drawn triangle lit once, at its centroid with its face normal, LANES
 * triangles per work-item in vector lanes (lighting.h), after setup has culled and clipped them. The raster
 * stage's shading (shade.h) only looks the colours up.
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

/* Each lane's material: a single load when the lanes share one (one mesh, or most triangles of several). */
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
    int drawn = 0;
    for (int k = 0; k < count; ++k)
        drawn |= tri_normals[first + k].w > 0.0f;
    if (!drawn)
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
    vec3_lanes color = clamp3(illuminate(load3(centroid), load3(normal), &s, lights, n_lights), 0, 1);
    real r[LANES], g[LANES], b[LANES];
    STORE_LANES(color.x, r);
    STORE_LANES(color.y, g);
    STORE_LANES(color.z, b);
    for (int k = 0; k < count; ++k)
        tri_colors[first + k] = (float4)((float)r[k], (float)g[k], (float)b[k], 1.0f);
}
