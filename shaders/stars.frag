#version 330 core
// Point-spread function of one star, added (GL_ONE, GL_ONE) into an RGBA16F buffer.
// core: Gaussian of fixed sigma, so a faint star keeps its footprint and fades in intensity only;
// glow: (1 + (r/r0)^2)^-1.5 scaled by a soft-clipped amplitude, windowed to zero at the sprite
// radius (chosen where it falls below half an 8-bit step), so there is no square or ring halo.

uniform float core_k;       // -0.5 / sigma^2 * log2(e): the Gaussian core is exp2(core_k * r^2)
uniform float inv_glow_r2;  // 1 / glow_radius^2

flat in vec3 v_color;       // linear RGB, max channel 1
flat in float v_core;       // peak of the core Gaussian
flat in float v_glow;       // soft-clipped glow amplitude (0: no glow)
flat in float v_radius;     // sprite radius R in px; the sprite's side is 2R

out vec4 frag;

void main() {
    // (gl_PointCoord - 0.5) * side is exactly pixel centre - star centre (the PSF is radial, so the
    // sprite's y-down convention does not matter)
    vec2 d = (gl_PointCoord - 0.5) * (2.0 * v_radius);
    float r2 = dot(d, d);
    float u = r2 / (v_radius * v_radius);                  // (r / R)^2
    if (u >= 1.0) discard;
    float a = v_core * exp2(core_k * r2);
    if (v_glow > 0.0) {                                    // flat per star: faint stars skip the glow
        float t = inversesqrt(1.0 + r2 * inv_glow_r2);
        float w = 1.0 - u;
        a += v_glow * (t * t * t * w * w);                  // (1 + (r/r0)^2)^-1.5, windowed
    }
    frag = vec4(min(v_color * a, vec3(60000.0)), 1.0);
}
