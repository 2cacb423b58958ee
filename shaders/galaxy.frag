#version 330 core
// Diffuse light of the galaxy's unresolved stars: one full-screen pass over the HDR buffer, added
// (GL_ONE, GL_ONE) before tone mapping. The sky map (spacesim.galaxy_light) holds surface brightness
// in magnitude-0 stars per steradian around an axis toward the galactic centre (rows: polar angle,
// warped from far away, see spacesim.galaxy_light); a pixel receives exposure * S * (its solid angle).
uniform sampler2D sky_a;     // current map
uniform sampler2D sky_b;     // previous map (cross-fade)
uniform float mix_b;         // weight of the previous map (0 when none)
uniform mat3 cam_to_world;   // transpose of the camera rotation A
uniform vec2 buffer_size;    // HDR buffer (with guard band) in pixels
uniform vec2 tan_half;       // tan of half the buffer's fov, x and y
uniform float gain;          // exposure * solid angle of a pixel at the centre of the view
uniform vec3 axis_a; uniform vec3 e1_a; uniform vec3 e2_a; uniform vec2 warp_a;  // (alpha, s0)
uniform vec3 axis_b; uniform vec3 e1_b; uniform vec3 e2_b; uniform vec2 warp_b;
// the relativistic view (spacesim.sky.relativity): beta_len == 0 is at rest. Light seen at n' comes from the
// galaxy-frame direction n (aberration by -beta) with Doppler factor D = 1/(gamma (1 - beta.n')); black-body
// light at T is seen as at D T: V radiance x g(D T)/g(T), chromaticity of D T (Weiskopf, Kraus & Ruder 1999)
uniform vec3 beta_v;
uniform float beta_len;
uniform float beta_gamma;
uniform float beta_k;        // (gamma - 1) / beta^2
uniform sampler2D doppler_lut;
uniform vec3 lut_range;
uniform float diffuse_lnt;   // ln of the black-body temperature the diffuse light is treated as
out vec4 frag;

const float PI = 3.14159265358979;

vec3 sample_map(sampler2D map, vec3 d, vec3 axis, vec3 e1, vec3 e2, vec2 warp) {
    float theta = acos(clamp(dot(d, axis), -1.0, 1.0));
    float phi = atan(dot(d, e2), dot(d, e1));
    float s = theta / warp.x * warp.y;                 // rows uniform in theta up to alpha ...
    if (warp.y < 1.0 && theta > warp.x) {              // ... then theta = alpha + b u + c u^2, u = s - s0
        float b = warp.x / warp.y;
        float w = 1.0 - warp.y;
        float c = (PI - warp.x - b * w) / (w * w);
        float d = theta - warp.x;
        s = warp.y + 2.0 * d / (b + sqrt(b * b + 4.0 * c * d));
    }
    vec2 uv = vec2(fract(phi / (2.0 * PI)), s);
    return texture(map, uv).rgb;
}

vec4 doppler_lookup(float lnt) {
    float x = clamp((lnt - lut_range.x) / (lut_range.y - lut_range.x), 0.0, 1.0);
    return texture(doppler_lut, vec2((x * (lut_range.z - 1.0) + 0.5) / lut_range.z, 0.5));
}

void main() {
    vec2 ndc = gl_FragCoord.xy / buffer_size * 2.0 - 1.0;
    vec3 eye = vec3(ndc * tan_half, -1.0);
    float inv_len = inversesqrt(dot(eye, eye));
    vec3 d = cam_to_world * (eye * inv_len);
    vec3 tint = vec3(1.0);
    if (beta_len > 0.0) {
        float c = dot(d, beta_v);                 // beta . n'
        float dop = 1.0 / (beta_gamma * (1.0 - c));
        d = normalize((d + (-beta_k * c + beta_gamma) * (-beta_v)) * dop);
        float lns = diffuse_lnt + log(dop);
        vec4 rest = doppler_lookup(diffuse_lnt);
        vec4 seen = doppler_lookup(lns);
        float lg = seen.a + max(lns - lut_range.y, 0.0) * 0.4342944819;
        const vec3 LUMA = vec3(0.2126, 0.7152, 0.0722);
        // chromaticity of D T over that of T, at equal luminance, times the V radiance ratio
        tint = lns < lut_range.x ? vec3(0.0)
             : seen.rgb / dot(seen.rgb, LUMA) * (dot(rest.rgb, LUMA) / max(rest.rgb, vec3(1e-6)))
               * exp2(3.3219280949 * (lg - rest.a));
    }
    vec3 c = sample_map(sky_a, d, axis_a, e1_a, e2_a, warp_a);
    if (mix_b > 0.0) {
        c = mix(c, sample_map(sky_b, d, axis_b, e1_b, e2_b, warp_b), mix_b);
    }
    c *= tint;
    float cos3 = inv_len * inv_len * inv_len;    // a pixel's solid angle falls as cos^3 off-axis
    frag = vec4(max(c, vec3(0.0)) * (gain * cos3), 1.0);
}
