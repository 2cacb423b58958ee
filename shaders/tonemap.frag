#version 330 core
// HDR linear light -> display: exposure-free tone map on luminance (hue kept), highlights that
// leave the gamut spill toward white, then the sRGB transfer curve (done here, not by the driver).
uniform sampler2D hdr;
uniform int guard;   // the HDR buffer has a guard band this wide: output pixel p is HDR texel p + guard
in vec2 uv;
out vec4 frag;

vec3 srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec3 c = max(texelFetch(hdr, ivec2(gl_FragCoord.xy) + ivec2(guard), 0).rgb, vec3(0.0));
    float lum = dot(c, vec3(0.2126, 0.7152, 0.0722));
    vec3 t = vec3(0.0);
    if (lum > 0.0) {
        t = c * (lum < 1e-3 ? 1.0 - 0.5 * lum : (1.0 - exp(-lum)) / lum);
        float mx = max(t.r, max(t.g, t.b));
        if (mx > 1.0) t = mix(t / mx, vec3(1.0), 1.0 - 1.0 / mx);
    }
    frag = vec4(srgb(t), 1.0);
}
