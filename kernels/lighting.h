/* The illumination equations of the scene contract, once, for every shading method: flat, Gouraud and Phong
 * shading differ in where they call illuminate(), never in how it lights.
 * Build options: MODEL_BLINN selects Blinn-Phong specular (default: Phong). */
#ifndef CLSHADE_LIGHTING_H
#define CLSHADE_LIGHTING_H

#include "types.h"
#include "precision.h"

/* max(x, 0)^e with the contract's 0^0 = 1: pow() defines pow(0, 0) = 1 and pow(0, e > 0) = 0, which powr()
 * does not (powr(0, 0) is NaN). */
inline real specular_power(real x, real e)
{
    return pow(max(x, (real)0), e);
}

/* 1 / (a + b d + c d^2), kept finite: with a = 0 and d -> 0 the denominator underflows, and an infinite
 * attenuation would turn a zero term into NaN. */
inline real attenuation(float4 abc, real d)
{
    real denom = (real)abc.x + d * ((real)abc.y + d * (real)abc.z);
    return denom > (real)1 / REAL_MAX ? (real)1 / denom : REAL_MAX;
}

/* Colour at the eye-relative point p (the eye is the origin) with unit normal n, before clamping. */
inline real3 illuminate(real3 p, real3 n, __global const material_t *m,
                        __global const light_t *lights, int n_lights)
{
    real3 color = to_real3(m->ambient.xyz);
    real dist_eye = length(p);
    /* a point at the eye has no view direction: take the normal's, the direction of a mirror highlight */
    real3 v = dist_eye > 0 ? -p / dist_eye : n;
    for (int i = 0; i < n_lights; ++i) {
        __global const light_t *light = &lights[i];
        real3 l;
        real att = 1;
        if (light->type == LIGHT_POINT) {
            real3 to_light = to_real3(light->position.xyz) - p;
            real d = length(to_light);
            if (!(d > 0))
                continue;   /* the light on the surface point contributes nothing */
            l = to_light / d;
            att = attenuation(light->attenuation, d);
        } else {
            l = to_real3(light->position.xyz);
        }
        real ln = dot(l, n);
        if (!(ln > 0))
            continue;       /* no diffuse, and a light behind the surface makes no highlight */
        real3 term = to_real3(m->kd.xyz) * ln * to_real3(light->diffuse.xyz);
#ifdef MODEL_BLINN
        real3 h = l + v;
        real h_len = length(h);
        /* l = -v: the halfway vector has no direction and the highlight is 0 */
        real spec = h_len > 0 ? specular_power(dot(n, h / h_len), (real)m->beta) : 0;
#else
        real3 r = 2 * ln * n - l;
        real spec = specular_power(dot(r, v), (real)m->alpha);
#endif
        term += to_real3(m->ks.xyz) * spec * to_real3(light->specular.xyz);
        color += att * term;
    }
    return color;
}

#endif
