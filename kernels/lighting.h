/* The illumination equations of the scene contract, once, for every shading method: flat, Gouraud and Phong
 * shading differ in where they call illuminate(), never in how it lights. It lights LANES points at once
 * (lanes.h): vertices (Gouraud) or triangles (flat) in light.cl, pixels in the raster stage's shading
 * (phong_shading.h, and gouraud_shading.h for a vertex without a normal).
 *
 * Build options:
 *   MODEL_BLINN             Blinn-Phong specular (default: Phong)
 *   N_LIGHTS, LIGHT_TYPES   specialized kernels: the number of direct lights and their types (a comma list of
 *                           LIGHT_POINT / LIGHT_DIRECTIONAL values) are compile-time constants, so the light
 *                           loop unrolls and each light's type branch folds away; without them (the generic
 *                           kernel) count and types are read at run time
 *   SPEC_EXPONENT_1 .. _4   the materials' exponents are these integers (up to 4): each raised by repeated
 *                           squaring, unrolled, and a lane takes its own
 *   SPEC_INTEGER            every material's exponent is an integer, of more than 4: repeated squaring over
 *                           each one's bits
 *   NO_SPECULAR             every ks (or every light's I_s) is 0: no specular code
 *   NO_AMBIENT              the scene has no ambient light: no ambient term
 *   ORTHOGRAPHIC            the camera's eye is at infinity: v is the same at every point, -view_axis */
#ifndef CLSHADE_LIGHTING_H
#define CLSHADE_LIGHTING_H

#include "types.h"
#include "hints.h"
#include "lanes.h"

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

/* A material as the lanes see it: the model's exponent only. */
typedef struct {
    vec3_lanes ambient, kd, ks;
    real_lanes exponent;
} surface_lanes;

/* one material in every lane */
surface_lanes uniform_surface(__global const material_t *m)
{
    surface_lanes s = {uniform3(m->ambient), uniform3(m->kd), uniform3(m->ks),
#ifdef MODEL_BLINN
                       (real_lanes)(real)m->beta};
#else
                       (real_lanes)(real)m->alpha};
#endif
    return s;
}

#if defined(SPEC_EXPONENT_1)
/* x^exponent for a compile-time integer exponent >= 0 by repeated squaring: log2(exponent) multiplies, unrolled
 * (each call's exponent is a literal and the loop's bound a constant), far cheaper than pow's exp and log */
ALWAYS_INLINE real_lanes power_of(real_lanes x, const int exponent)
{
    real_lanes result = 1;
    for (int bit = 0; bit < 25 && exponent >> bit != 0; ++bit) {   /* exponents are below 2^25 */
        if (exponent >> bit & 1)
            result *= x;
        x *= x;
    }
    return result;
}

/* x^e where each lane's e is one of the scene's exponents: every one raised unrolled, each lane taking its own,
 * which for a few exponents is cheaper than the loop over e's bits below and gives the same bits (the same
 * products in the same order). */
real_lanes power_by_squaring(real_lanes x, real_lanes e)
{
    real_lanes result = power_of(x, SPEC_EXPONENT_1);
#ifdef SPEC_EXPONENT_2
    result = SELECT(result, power_of(x, SPEC_EXPONENT_2), e == (real)SPEC_EXPONENT_2);
#endif
#ifdef SPEC_EXPONENT_3
    result = SELECT(result, power_of(x, SPEC_EXPONENT_3), e == (real)SPEC_EXPONENT_3);
#endif
#ifdef SPEC_EXPONENT_4
    result = SELECT(result, power_of(x, SPEC_EXPONENT_4), e == (real)SPEC_EXPONENT_4);
#endif
    return result;
}
#elif defined(SPEC_INTEGER)
/* x^e for integers 0 <= e <= 2^24 that differ between lanes: the bits of e, in int lanes (a real floor() is
 * emulated in many instructions on the loop's critical path) */
real_lanes power_by_squaring(real_lanes x, real_lanes e)
{
    int_lanes bits = WITH_LANES(convert_int)(e);
    real_lanes result = 1;
    while (ANY(bits > 0)) {
        result = SELECT(result, result * x, MASK_OF_INT((bits & 1) != 0));
        x *= x;
        bits >>= 1;
    }
    return result;
}
#endif

/* max(x, 0)^e with the contract's 0^0 = 1 */
real_lanes specular_power(real_lanes x, real_lanes e)
{
    x = max_lanes(x, (real_lanes)0);
#if defined(SPEC_EXPONENT_1) || defined(SPEC_INTEGER)
    return power_by_squaring(x, e);
#else
    /* x = 0: 0^0 = 1 and 0^e = 0 for e > 0, chosen apart because powr and native_powr leave x = 0 undefined */
    return SELECT(SELECT((real_lanes)0, (real_lanes)1, e == 0), POSITIVE_POW(x, e), x > 0);
#endif
}

/* 1 / (a + b d + c d^2), kept finite: with a = 0 and d -> 0 the denominator underflows, and an infinite
 * attenuation would turn a zero term into NaN. */
real_lanes attenuation(float4 abc, real_lanes d)
{
    real_lanes denom = (real)abc.x + d * ((real)abc.y + d * (real)abc.z);
    return SELECT((real_lanes)REAL_MAX, 1 / denom, denom > (real)1 / REAL_MAX);
}

/* Phong shading inlines illuminate() (phong_shading.h defines this). The light stages call it: inlined there, the
 * result is more than Oclgrind 21.10 can run (an LLVM intrinsic its interpreter lacks). */
#ifndef ILLUMINATE_INLINING
#define ILLUMINATE_INLINING
#endif

/* The mirror direction of l about n, r = 2 (l . n) n - l, given ln = l . n */
vec3_lanes reflect(vec3_lanes l, vec3_lanes n, real_lanes ln)
{
    return sub3(scale3(n, 2 * ln), l);
}

/* Blinn's halfway vector h = l + v, left undivided: the caller divides n . h by |h|, which may be 0 */
vec3_lanes halfway(vec3_lanes l, vec3_lanes v)
{
    return add3(l, v);
}

/* Colour at the eye-relative points p (the eye is the origin) with unit normals n, before clamping. view_axis:
 * the unit direction the camera looks along (frame_params_t's), which only an orthographic camera's v reads. */
ILLUMINATE_INLINING vec3_lanes illuminate(vec3_lanes p, vec3_lanes n, const surface_lanes *s,
                                          __global const light_t *lights, int n_lights, float4 view_axis)
{
#ifdef NO_AMBIENT
    vec3_lanes color = splat3(0);
#else
    vec3_lanes color = s->ambient;
#endif
#if !defined(NO_SPECULAR) && defined(ORTHOGRAPHIC)
    vec3_lanes v = uniform3(-view_axis);
#elif !defined(NO_SPECULAR)
    real_lanes dist_eye = length3(p);
    /* a point at the eye has no view direction: take the normal's, the direction of a mirror highlight */
    vec3_lanes v = select3(n, div3(p, -dist_eye), dist_eye > 0);
#endif
    for (int i = 0; i < LIGHT_COUNT(n_lights); ++i) {
        __global const light_t *light = &lights[i];
        vec3_lanes l;
        real_lanes att = 1;
        real_lanes ln;
        mask_lanes lit;
        if (LIGHT_TYPE(lights, i) == LIGHT_POINT) {
            vec3_lanes to_light = sub3(uniform3(light->position), p);
            real_lanes d = length3(to_light);
            l = div3(to_light, d);
            att = attenuation(light->attenuation, d);
            ln = dot3(l, n);
            lit = (d > 0) & (ln > 0);   /* a light on the surface point contributes nothing */
        } else {
            l = uniform3(light->position);
            ln = dot3(l, n);
            lit = ln > 0;
        }
        /* unlit: no diffuse, and a light behind the surface makes no highlight */
        if (!ANY(lit))
            continue;
        vec3_lanes term = mul3(scale3(s->kd, ln), uniform3(light->diffuse));
#ifndef NO_SPECULAR
#ifdef MODEL_BLINN
        vec3_lanes h = halfway(l, v);
        real_lanes h_len = length3(h);
        /* l = -v: the halfway vector has no direction and the highlight is 0 */
        real_lanes spec = SELECT((real_lanes)0, specular_power(dot3(n, h) / h_len, s->exponent), h_len > 0);
#else
        vec3_lanes r = reflect(l, n, ln);
        real_lanes spec = specular_power(dot3(r, v), s->exponent);
#endif
        term = add3(term, mul3(scale3(s->ks, spec), uniform3(light->specular)));
#endif
        color = select3(color, add3(color, scale3(term, att)), lit);
    }
    return color;
}

#endif
