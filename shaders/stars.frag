#version 330 core
// Point-spread function of one star (spacesim/photometry.py, StarLook.profile), added (GL_ONE, GL_ONE)
// into an RGBA16F buffer. core: Gaussian of fixed sigma for all but the brightest stars, so a faint star
// keeps its footprint and fades in intensity only; glow: (1 + (r/r0)^2)^-1.5 scaled by a soft-clipped amplitude, windowed to zero at
// the sprite radius (chosen where it falls below half an 8-bit step), so there is no square or ring
// halo; disc (a resolved star): limb-darkened, edge anti-aliased over one pixel, glare from its limb.
//
// DIRECT defined (after tonemap.frag's functions, see starfield.direct_source): a star whose sprite no other
// light meets, tone-mapped straight into the display target: its light as the HDR buffer would hold it
// (rounded to half precision), then tonemap.frag's display() of it.

flat in vec3 v_color;       // linear RGB, max channel 1
flat in vec4 v_psf;         // core peak, glow amplitude (0: none), 1/r0^2, sprite radius R
flat in vec4 v_disc;        // disc radius rho (0: none), disc peak, glare amplitude at the limb, and
                            // k = -0.5 / sigma'^2 * log2(e) of the core: it is exp2(k * r^2)
flat in vec4 v_shape;       // radial direction, 1/radial and 1/tangential scale: (1, 0, 1, 1) but on a cube
                            // face, where the sprite is the PSF stretched by the face's scales at the star

flat in vec2 v_centre;      // the star's centre in pixels of the guard-banded HDR buffer (stars.vert)

#ifdef DIRECT
uniform float guard;        // stars.vert's: drawn into the display target, pixel p is HDR pixel p + guard
#else
out vec4 frag;
#endif

const float LIMB = 0.6;     // photometry.LIMB

// the star's linear light at this fragment (discards beyond the sprite radius; DIRECT over the diffuse map: 0)
vec3 star_light() {
    // pixels of the image from the star's centre, y down (as gl_PointCoord runs: v_shape's convention): the
    // pixel centre (exact) less the centre the vertex stage computed, so that a star drawn into the display
    // target directly (DIRECT: the viewport shifted by the guard band) gets the very same offsets, and so
    // does a window's framebuffer (which Mesa rasterises y-flipped)
    float R = v_psf.w;
#ifdef DIRECT
    vec2 p = gl_FragCoord.xy + guard;
#else
    vec2 p = gl_FragCoord.xy;
#endif
    vec2 q = vec2(p.x - v_centre.x, v_centre.y - p.y);
    vec2 d = vec2(dot(q, v_shape.xy) * v_shape.z, (q.y * v_shape.x - q.x * v_shape.y) * v_shape.w);
    float r2 = dot(d, d);
    float u = r2 / (R * R);                                // (r / R)^2
#if defined(DIRECT) && !defined(NO_DIFFUSE)
    // over the diffuse map the sprite tone map tone-maps its whole square (HDR + the diffuse light), where the
    // map's fill is only within a level of that: the square's corners too, with no star light
    if (u >= 1.0) return vec3(0.0);
#else
    if (u >= 1.0) discard;
#endif
    float w = 1.0 - u;
    float a = v_psf.x * exp2(v_disc.w * r2);
    if (v_psf.y > 0.0) {                                   // flat per star: faint stars skip the glow
        float t = inversesqrt(1.0 + r2 * v_psf.z);
        a += v_psf.y * (t * t * t * w * w);                // (1 + (r/r0)^2)^-1.5, windowed
    }
    if (v_disc.x > 0.0) {                                  // flat per star: only resolved stars
        float rho = v_disc.x;
        float r = sqrt(r2);
        float cover = clamp(rho + 0.5 - r, 0.0, 1.0);
        float x = min(r / rho, 1.0);
        a += v_disc.y * (1.0 - LIMB * (1.0 - sqrt(1.0 - x * x))) * cover;
        float s = max(r - rho, 0.0);
        float t = inversesqrt(1.0 + s * s * v_psf.z);
        a += v_disc.z * (t * t * t * w * w) * (1.0 - cover);
    }
    return min(v_color * a, vec3(60000.0));
}

#ifdef DIRECT
// light (>= 0) as the RGBA16F buffer holds it: the GL's own conversion of a float to half, rounded toward
// zero (HALF_RTZ: llvmpipe's) or to the nearest (packHalf2x16), as StarRenderer found this GL's to be
vec3 as_half(vec3 c) {
#ifdef HALF_RTZ
    vec3 normal = uintBitsToFloat(floatBitsToUint(c) & uvec3(0xFFFFE000u));   // 10 mantissa bits kept
    vec3 tiny = floor(c * 16777216.0) * (1.0 / 16777216.0);                  // subnormal: steps of 2^-24
    return mix(normal, tiny, lessThan(c, vec3(6.103515625e-05)));
#else
    return vec3(unpackHalf2x16(packHalf2x16(c.rg)), unpackHalf2x16(packHalf2x16(vec2(c.b, 0.0))).x);
#endif
}

void main() {
    vec3 c = max(as_half(star_light()), vec3(0.0));
#ifndef NO_DIFFUSE
    c = with_diffuse(c, 0.0);  // over the diffuse map: its light added as the exact sprite tone map adds it
#endif
    frag = vec4(display(c), 1.0);
}
#else
void main() {
    frag = vec4(star_light(), 0.0);  // light only: the HDR buffer's alpha is what bodies cover
}
#endif
