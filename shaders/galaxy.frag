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
uniform float face_scale;    // 1: a cube face of a wide projection (render.projected): every pixel gets the
                             // centre's solid angle, so that resampled the light is surface brightness
uniform vec3 axis_a; uniform vec3 e1_a; uniform vec3 e2_a; uniform vec2 warp_a;  // (alpha, s0)
uniform vec3 axis_b; uniform vec3 e1_b; uniform vec3 e2_b; uniform vec2 warp_b;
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

void main() {
    vec2 ndc = gl_FragCoord.xy / buffer_size * 2.0 - 1.0;
    vec3 eye = vec3(ndc * tan_half, -1.0);
    float inv_len = inversesqrt(dot(eye, eye));
    vec3 d = cam_to_world * (eye * inv_len);
    vec3 c = sample_map(sky_a, d, axis_a, e1_a, e2_a, warp_a);
    if (mix_b > 0.0) {
        c = mix(c, sample_map(sky_b, d, axis_b, e1_b, e2_b, warp_b), mix_b);
    }
    float cos3 = face_scale > 0.5 ? 1.0 : inv_len * inv_len * inv_len;  // a pixel's solid angle: cos^3 off-axis
    frag = vec4(max(c, vec3(0.0)) * (gain * cos3), 1.0);
}
