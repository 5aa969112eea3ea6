/* The illumination equations of the scene contract, once, for every shading method: flat, Gouraud and Phong
 * shading differ in where they call illuminate(), never in how it lights.
 *
 * Build options:
 *   MODEL_BLINN             Blinn-Phong specular (default: Phong)
 *   N_LIGHTS, LIGHT_TYPES   specialized kernels: the number of direct lights and their types (a comma list of
 *                           LIGHT_POINT / LIGHT_DIRECTIONAL values) are compile-time constants, so the light
 *                           loop unrolls and each light's type branch folds away; without them (the generic
 *                           kernel) count and types are read at run time
 *   SPEC_EXPONENT           every material's exponent is this integer: repeated squaring, unrolled
 *   SPEC_INTEGER            every material's exponent is an integer: repeated squaring over its bits
 *   NO_SPECULAR             every ks (or every light's I_s) is 0: no specular code
 *   NO_AMBIENT              the scene has no ambient light: no ambient term */
#ifndef CLSHADE_LIGHTING_H
#define CLSHADE_LIGHTING_H

#include "types.h"
#include "precision.h"

#ifdef N_LIGHTS
#if N_LIGHTS > 0
__constant int light_types[N_LIGHTS] = {LIGHT_TYPES};
#define LIGHT_TYPE(lights, i) light_types[i]
#else
#define LIGHT_TYPE(lights, i) 0   /* no direct light: the loop body never runs */
#endif
#define LIGHT_COUNT(n_lights) N_LIGHTS
#else
#define LIGHT_COUNT(n_lights) (n_lights)
#define LIGHT_TYPE(lights, i) ((lights)[i].type)
#endif

/* x^k for an integer k >= 0 by repeated squaring: log2(k) multiplies, far cheaper than pow's exp and log; with
 * a compile-time k the loop unrolls */
real power_by_squaring(real x, int k)
{
    real result = 1;
    for (; k > 0; k >>= 1) {
        if (k & 1)
            result *= x;
        x *= x;
    }
    return result;
}

/* max(x, 0)^e with the contract's 0^0 = 1 */
real specular_power(real x, real e)
{
    x = max(x, (real)0);
#if defined(SPEC_EXPONENT)
    return power_by_squaring(x, SPEC_EXPONENT);
#elif defined(SPEC_INTEGER)
    return power_by_squaring(x, (int)e);
#else
    /* x = 0: 0^0 = 1 and 0^e = 0 for e > 0, written out because powr and native_powr leave x = 0 undefined */
    return x > 0 ? POSITIVE_POW(x, e) : (e == 0 ? (real)1 : (real)0);
#endif
}

/* 1 / (a + b d + c d^2), kept finite: with a = 0 and d -> 0 the denominator underflows, and an infinite
 * attenuation would turn a zero term into NaN. */
real attenuation(float4 abc, real d)
{
    real denom = (real)abc.x + d * ((real)abc.y + d * (real)abc.z);
    return denom > (real)1 / REAL_MAX ? (real)1 / denom : REAL_MAX;
}

/* Colour at the eye-relative point p (the eye is the origin) with unit normal n, before clamping. */
real3 illuminate(real3 p, real3 n, __global const material_t *m,
                        __global const light_t *lights, int n_lights)
{
#ifdef NO_AMBIENT
    real3 color = (real3)(0);
#else
    real3 color = to_real3(m->ambient.xyz);
#endif
#ifndef NO_SPECULAR
    real dist_eye = LENGTH(p);
    /* a point at the eye has no view direction: take the normal's, the direction of a mirror highlight */
    real3 v = dist_eye > 0 ? -p / dist_eye : n;
#endif
    for (int i = 0; i < LIGHT_COUNT(n_lights); ++i) {
        __global const light_t *light = &lights[i];
        real3 l;
        real att = 1;
        if (LIGHT_TYPE(lights, i) == LIGHT_POINT) {
            real3 to_light = to_real3(light->position.xyz) - p;
            real d = LENGTH(to_light);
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
#ifndef NO_SPECULAR
#ifdef MODEL_BLINN
        real3 h = l + v;
        real h_len = LENGTH(h);
        /* l = -v: the halfway vector has no direction and the highlight is 0 */
        real spec = h_len > 0 ? specular_power(dot(n, h / h_len), (real)m->beta) : 0;
#else
        real3 r = 2 * ln * n - l;
        real spec = specular_power(dot(r, v), (real)m->alpha);
#endif
        term += to_real3(m->ks.xyz) * spec * to_real3(light->specular.xyz);
#endif
        color += att * term;
    }
    return color;
}

#endif
