#version 330 core
// The glow's radiance at (s, t): spacesim.deepsky.light.profile, kept equal to it by a test.
// One program per kind (spacesim.render.deepsky defines KIND after the #version line): llvmpipe runs
// every branch of an if for every pixel, masked, so a kind read per instance would pay for all four.
// With FUSED defined (spacesim.render.deepsky.fused_source) only glow_light() is kept, for deepsky_fused.frag.
#ifndef KIND
#define KIND int(v_shape.x + 0.5)
#endif
in vec2 st;
flat in vec3 v_radiance;
flat in vec4 v_shape;
flat in vec4 v_shape2;
#ifndef FUSED
out vec4 frag;
#endif
const float TAN_PITCH = 0.2679491924311227;  // tan(15 degrees)
float king(float r, float rc, float rt) {
    float v = 1.0 / sqrt(1.0 + (r / rc) * (r / rc)) - 1.0 / sqrt(1.0 + (rt / rc) * (rt / rc));
    return r < rt ? v * v : 0.0;
}
// the glow's linear light at st into `light`; false in the quad's corners (no light there)
bool glow_light(out vec3 light) {
    float x = st.x, y = st.y;
    float r = sqrt(x * x + y * y);
    light = vec3(0.0);
    if (r >= 1.0) return false;  // the quad's corners: no light (and no atan, log, exp)
    float e = clamp((1.0 - r) / 0.2, 0.0, 1.0);
    e = e * e * (3.0 - 2.0 * e);
    int kind = KIND;
    float p;
    if (kind == 0) {
        float phi = atan(y, x);
        float spiral = 1.0 + v_shape.z * cos(2.0 * (phi - log(max(r, 1e-3)) / TAN_PITCH - v_shape2.x));
        float disc = exp(-r / 0.22) * max(spiral, 0.0);
        float bx = x / (1.0 + 2.5 * v_shape.w);
        float core = exp(-sqrt(bx * bx + y * y) / 0.045);
        // the part drawn (shape2.w): 0 all; 1 + r0/2 the disc without its bulge (at reduced resolution) faded in
        // from r0 to 2 r0 (inside r0 its arms wind too tightly for the reduced pixels); 2 + r0/2 the bulge with the
        // rest of the disc (full resolution): the two parts sum to the whole glow
        float part = v_shape2.w;
        float r0 = 2.0 * fract(part);
        float outer = r0 > 0.0 ? smoothstep(r0, 2.0 * r0, r) : 1.0;
        float wd = part > 1.5 ? 1.0 - outer : (part > 0.5 ? outer : 1.0);
        float wb = (part > 0.5 && part < 1.5) ? 0.0 : 1.0;
        p = (wd * (1.0 - v_shape.y) * disc / 0.08846 + wb * v_shape.y * core / 0.00405) * e;
    } else if (kind == 1) {
        p = exp(-r / 0.2) * e;
    } else if (kind == 2) {
        float lump = 0.75 + 0.25 * cos(7.0 * x + 2.0 * v_shape2.x) * cos(6.0 * y - 3.0 * v_shape2.x);
        p = exp(-2.5 * r * r) * lump * e;
    } else {
        p = king(r, 1.0 / pow(10.0, v_shape2.y), 1.0) * e;
    }
    vec3 c = v_radiance;
    if (kind == 2 && v_shape.y > 0.5) {  // an emission nebula: O III teal toward its centre, luminance kept
        float l = dot(c, vec3(0.2126, 0.7152, 0.0722));
        c = mix(c, l * vec3(0.45, 1.12, 1.05), 0.6 * exp(-12.0 * r * r));
    }
    light = c * (p * v_shape2.z);
    return true;
}
#ifndef FUSED
void main() {
    vec3 light;
    if (!glow_light(light)) discard;
    frag = vec4(light, 0.0);
}
#endif
