#version 330 core
// The wide projections of spacesim.seed.projections, resampled from six 90° cube faces in one pass.
// Every output pixel is taps x taps points; each point's eye direction (the projection's inverse) picks
// its cube face (largest |component|, ties x before y before z) and that face's texel, bilinearly, in
// linear light (the faces are sRGB textures: decoded before filtering). The points' mean is encoded to
// sRGB again. A star's sprite is drawn by every face it reaches into (their guard bands), and each point
// reads exactly one face: a star on a seam comes out once, with its whole light.
uniform sampler2D face0;
uniform sampler2D face1;
uniform sampler2D face2;
uniform sampler2D face3;
uniform sampler2D face4;
uniform sampler2D face5;
uniform int kind;           // 1 fisheye, 2 equirectangular, 3 cube map (3x2)
uniform vec2 out_size;      // the output image in pixels
uniform float half_fov;     // fisheye: half its fov in radians
uniform float face_n;       // a face's own image in pixels (90°)
uniform float margin;       // pixels of each face texture beyond its 90° on every side
uniform int taps;           // points per axis and output pixel
out vec4 frag;

const float PI = 3.14159265358979;

// rows of each face's rotation (eye -> face eye), as columns: v * M is R v (seed.projections.FACE_ROTATIONS)
const mat3 R0 = mat3(vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1));     // front
const mat3 R1 = mat3(vec3(0, 0, 1), vec3(0, 1, 0), vec3(-1, 0, 0));    // right
const mat3 R2 = mat3(vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, 0, -1));   // back
const mat3 R3 = mat3(vec3(0, 0, -1), vec3(0, 1, 0), vec3(1, 0, 0));    // left
const mat3 R4 = mat3(vec3(1, 0, 0), vec3(0, 0, 1), vec3(0, -1, 0));    // up
const mat3 R5 = mat3(vec3(1, 0, 0), vec3(0, 0, -1), vec3(0, 1, 0));    // down

vec3 srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

int face_of(vec3 d) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) return d.x > 0.0 ? 1 : 3;
    if (a.y >= a.z) return d.y > 0.0 ? 4 : 5;
    return d.z > 0.0 ? 2 : 0;
}

vec3 sample_face(int f, vec3 d) {
    mat3 r = f == 0 ? R0 : f == 1 ? R1 : f == 2 ? R2 : f == 3 ? R3 : f == 4 ? R4 : R5;
    vec3 e = d * r;
    vec2 t = e.xy / -e.z;                                   // tangent-plane coordinates, [-1, 1] on the face
    float size = face_n + 2.0 * margin;
    vec2 uv = (0.5 * face_n * (1.0 + t) + margin) / size;   // texture v runs bottom-up, as t.y does
    if (f == 0) return texture(face0, uv).rgb;
    if (f == 1) return texture(face1, uv).rgb;
    if (f == 2) return texture(face2, uv).rgb;
    if (f == 3) return texture(face3, uv).rgb;
    if (f == 4) return texture(face4, uv).rgb;
    return texture(face5, uv).rgb;
}

// the face and tile of a cube-map pixel (seed.projections.CUBE_LAYOUT: left front right / back up down)
vec3 cubemap_dir(vec2 p) {
    float n = out_size.x / 3.0;
    int col = int(clamp(floor(p.x / n), 0.0, 2.0));
    int row = int(clamp(floor(p.y / n), 0.0, 1.0));
    int f = row == 0 ? (col == 0 ? 3 : col == 1 ? 0 : 1) : (col == 0 ? 2 : col == 1 ? 4 : 5);
    vec2 q = p - vec2(float(col), float(row)) * n;
    vec3 e = vec3(2.0 * q.x / n - 1.0, 1.0 - 2.0 * q.y / n, -1.0);
    mat3 r = f == 0 ? R0 : f == 1 ? R1 : f == 2 ? R2 : f == 3 ? R3 : f == 4 ? R4 : R5;
    return normalize(r * e);                                // R^T e: face eye -> eye
}

void main() {
    vec3 sum = vec3(0.0);
    for (int j = 0; j < taps; ++j) {
        for (int i = 0; i < taps; ++i) {
            // the point in continuous pixels, x right and y down from the top edge
            vec2 o = (vec2(float(i), float(j)) + 0.5) / float(taps);
            vec2 p = vec2(floor(gl_FragCoord.x) + o.x, out_size.y - floor(gl_FragCoord.y) - 1.0 + o.y);
            vec3 d;
            if (kind == 1) {
                vec2 c = 0.5 * out_size;
                float radius = 0.5 * min(out_size.x, out_size.y);
                vec2 v = vec2(p.x - c.x, c.y - p.y);
                float r = length(v);
                if (r > radius) continue;                   // outside the disc: black
                float theta = r / radius * half_fov;
                vec2 u = r > 0.0 ? v / r : vec2(0.0);
                d = vec3(sin(theta) * u, -cos(theta));
            } else if (kind == 2) {
                float lam = (p.x / out_size.x - 0.5) * 2.0 * PI;
                float beta = (0.5 - p.y / out_size.y) * PI;
                d = vec3(cos(beta) * sin(lam), sin(beta), -cos(beta) * cos(lam));
            } else {
                d = cubemap_dir(p);
            }
            sum += sample_face(face_of(d), d);
        }
    }
    frag = vec4(srgb(sum / float(taps * taps)), 1.0);
}
