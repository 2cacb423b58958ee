#version 330 core
// HDR linear light -> display: exposure-free tone map on luminance (hue kept), highlights that
// leave the gamut spill toward white, then the sRGB transfer curve (done here, not by the driver).
//
// One file, four programs (a #define after the #version line picks one):
//   (none)        the tone map of HDR + the diffuse light: the exact per-pixel function;
//   NO_DIFFUSE    the tone map of HDR alone (a program that never adds diffuse light);
//   DIFFUSE_SKY   at the diffuse map's own low resolution: the display value v of the diffuse light alone,
//                 as (v + SKY_LIFT)^2 (rgb), and the size of its dither (a): display(d (1 + n rel_step)) ~ v + n a;
//   DIFFUSE_FAST  full screen: the DIFFUSE_SKY map, bilinearly upsampled, + the dither: the tone map of a
//                 pixel the HDR buffer holds nothing at (within one 8-bit level of the exact function;
//                 the pixels that hold light are then tone-mapped by the exact program over it).
uniform sampler2D hdr;
uniform int guard;   // the HDR buffer has a guard band this wide: output pixel p is HDR texel p + guard
// diffuse light (the galaxy) rendered at low resolution over the guard-banded buffer, added here,
// bilinearly upsampled and dithered by +-half an output step (a faint gradient shows 8-bit bands otherwise).
// A program that never adds it defines NO_DIFFUSE (after the #version line): llvmpipe runs both sides of
// a branch, so diffuse_on = 0 alone would still pay for the sample and the dither on every pixel.
#ifndef NO_DIFFUSE
uniform sampler2D diffuse;
uniform float diffuse_on;      // 1: add it
uniform vec2 diffuse_extent;   // the guard-banded buffer's size in pixels
#endif
#ifdef DIFFUSE_FAST
uniform sampler2D diffuse_sky;  // the DIFFUSE_SKY map of `diffuse` (same size, same texel grid)
#endif
in vec2 uv;
out vec4 frag;

const vec3 LUMA = vec3(0.2126, 0.7152, 0.0722);
// The DIFFUSE_SKY map is interpolated as (v + SKY_LIFT)^2, not as v: the sRGB curve makes (v + 0.055)^2.4
// proportional to linear light (and v + 0.055 nearly constant below its knee), so this square is nearly linear
// light too, and bilinear in it stays close to the exact pass's bilinear in linear light across a steep edge
// of the map (bilinear in v itself, concave, falls short there by several levels); one sqrt undoes it.
const float SKY_LIFT = 0.055;

// 1.055 c^(1/2.4) - 0.055 on [0.0031308, 1] as a sum of c^(1/2), c^(1/4), c^(1/8) and c: three square
// roots and three multiply-adds instead of pow's log2 and exp2 (on llvmpipe both are long polynomials);
// a minimax fit, within 0.012 of an 8-bit step of the exact curve (tests/render/test_tonemap_curve.py)
vec3 srgb_power(vec3 c) {
    vec3 s1 = sqrt(c);
    vec3 s2 = sqrt(s1);
    vec3 s3 = sqrt(s2);
    return 0.6423763563 * s1 + 0.7120976840 * s2 - 0.3368645793 * s3 - 0.0175661085 * c;
}

vec3 srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, srgb_power(c), step(vec3(0.0031308), c));
}

// linear light -> display value (before the target's 8-bit rounding)
vec3 display(vec3 c) {
    float lum = dot(c, LUMA);
    vec3 t = vec3(0.0);
    if (lum > 0.0) {
        t = c * (lum < 1e-3 ? 1.0 - 0.5 * lum : (1.0 - exp(-lum)) / lum);
        float mx = max(t.r, max(t.g, t.b));
        if (mx > 1.0) t = mix(t / mx, vec3(1.0), 1.0 - 1.0 / mx);
    }
    return srgb(t);
}

#ifndef NO_DIFFUSE
float dither_hash(vec2 p) {
    p = fract(p * vec2(0.1031, 0.1030));
    p += dot(p, p.yx + 33.33);
    return fract((p.x + p.y) * p.x);
}

// linear light of one 8-bit sRGB step near luminance l, relative to it (the tone map is ~linear for
// faint light): 1 / (255 * 12.92 l) below the curve's knee, 2.4 l^(-1/2.4) / (255 * 1.055) above, with
// l^(1/2.4) from the curve's fit (light brighter than 1 dithered as if 1: half a step is invisible there)
float rel_step(float l) {
    bool knee = l < 0.0031308;
    float den = knee ? l : srgb_power(vec3(min(l, 1.0))).x + 0.055;
    return (knee ? 1.0 / (255.0 * 12.92) : 2.4 / 255.0) / den;
}

// HDR light c at this pixel (its buffer's alpha: cover) with the diffuse light added, sampled and dithered at
// the pixel (the exact program's, and a lone star's drawn straight into the display: stars.frag's DIRECT)
vec3 with_diffuse(vec3 c, float cover) {
    if (diffuse_on > 0.5) {
        vec3 d = max(textureLod(diffuse, (gl_FragCoord.xy + vec2(guard)) / diffuse_extent, 0.0).rgb, vec3(0.0));
        float l = dot(d, LUMA);
        float n = dither_hash(gl_FragCoord.xy) - 0.5;
        // the diffuse light lies behind everything: what an opaque body covers (the HDR buffer's alpha: the
        // bodies' coverage, blended over; the stars and glows add light only) hides it
        c += l > 0.0 ? d * (max(0.0, 1.0 + n * rel_step(l)) * (1.0 - clamp(cover, 0.0, 1.0))) : vec3(0.0);
    }
    return c;
}
#endif

#if defined(DIFFUSE_SKY)
void main() {
    vec3 d = max(texelFetch(diffuse, ivec2(gl_FragCoord.xy), 0).rgb, vec3(0.0));
    float l = dot(d, LUMA);
    float a = 0.0;
    if (l > 0.0) {  // the display step of the dither's full swing (n from -1/2 to +1/2), averaged over rgb
        float r = rel_step(l);
        a = dot(display(d * (1.0 + 0.5 * r)) - display(d * max(0.0, 1.0 - 0.5 * r)), vec3(1.0 / 3.0));
    }
    vec3 v = display(d) + SKY_LIFT;
    frag = vec4(v * v, a);
}
#elif defined(DIFFUSE_FAST)
void main() {
    vec4 s = textureLod(diffuse_sky, (gl_FragCoord.xy + vec2(guard)) / diffuse_extent, 0.0);
    frag = vec4(sqrt(s.rgb) - SKY_LIFT + (dither_hash(gl_FragCoord.xy) - 0.5) * s.a, 1.0);
}
#else
void main() {
    vec4 h = texelFetch(hdr, ivec2(gl_FragCoord.xy) + ivec2(guard), 0);
    vec3 c = max(h.rgb, vec3(0.0));
#ifndef NO_DIFFUSE
    c = with_diffuse(c, h.a);
#endif
    frag = vec4(display(c), 1.0);
}
#endif
