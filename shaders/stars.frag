#version 330 core
// Point-spread function of one star, added (GL_ONE, GL_ONE) into an RGBA16F buffer.
// core: Gaussian of fixed sigma, so a faint star keeps its footprint and fades in intensity only;
// glow: (1 + (r/r0)^2)^-1.5 scaled by a soft-clipped amplitude, windowed to zero at the sprite
// radius (chosen where it falls below half an 8-bit step), so there is no square or ring halo.

uniform float sigma;
uniform float glow_radius;

flat in vec2 v_centre;
flat in vec3 v_core;
flat in vec3 v_glow;
flat in float v_radius;

out vec4 frag;

void main() {
    vec2 d = gl_FragCoord.xy - v_centre;
    float r2 = dot(d, d);
    float big_r2 = v_radius * v_radius;
    if (r2 >= big_r2) discard;
    vec3 c = v_core * exp(-0.5 * r2 / (sigma * sigma));
    if (v_glow.r + v_glow.g + v_glow.b > 0.0) {           // flat per star: faint stars skip the glow
        float t = inversesqrt(1.0 + r2 / (glow_radius * glow_radius));
        float w = 1.0 - r2 / big_r2;
        c += v_glow * (t * t * t * w * w);                  // (1 + (r/r0)^2)^-1.5, windowed
    }
    frag = vec4(min(c, vec3(60000.0)), 1.0);
}
