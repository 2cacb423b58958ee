#version 330 core
// A deep-sky object's glow as one quad (two triangles from gl_VertexID, instanced): the ellipse
// centre + s*major + t*minor (s, t in [-1, 1]), camera-relative and divided by the distance to the
// centre on the CPU (so that galaxies at Mpc and the camera inside a disc both stay in float range).
in vec3 centre;    // camera-relative, scaled
in vec3 major;     // semi-major axis vector, same scale
in vec3 minor;     // semi-minor axis vector (a disc's: tilted in 3D), same scale
in vec3 radiance;  // linear display light of the mean radiance (gain, exposure, obliquity applied)
in vec4 shape;     // kind, bulge share, arm amplitude, bar
in vec4 shape2;    // arm phase, King concentration, 1/mean of the profile, part (0 all; 1 + r0/2 the disc
                   // beyond r0; 2 + r0/2 the bulge and the disc within 2 r0: deepsky.frag)
uniform mat3 rot;  // A: world -> camera
uniform vec2 tan_half;  // tan of the half fov (x, y) over the guard-banded buffer
#ifdef POLY
// With POLY defined (spacesim.render.deepsky.polygon_source): not the quad but a regular POLY-gon round the
// circle of this radius in (s, t), as a fan of POLY - 2 triangles (3 (POLY - 2) vertices an instance)
uniform float reach;
#else
// the quad's growth (a share of its semi-axes): 0 but in a tone map drawn into a window's own framebuffer
// (spacesim.render.deepsky.WINDOW_QUAD_PAD); the ellipse within it (st < 1) is the glow's still
uniform float quad_pad;
#endif
out vec2 st;
out vec2 uv;       // for tonemap.frag (unused there)
flat out vec3 v_radiance;
flat out vec4 v_shape;
flat out vec4 v_shape2;
void main() {
#ifdef POLY
    // corner i at the angle (i + 1/2) 2 pi / POLY; the triangles as a strip across the major axis (0, POLY-1, 1,
    // POLY-2, 2, ...): their shared edges run along the minor axis, short (llvmpipe shades a 4x4 block that an
    // edge crosses once for each triangle)
    int m = gl_VertexID / 3 + gl_VertexID % 3;
    int i = (m % 2 == 0) ? m / 2 : POLY - 1 - m / 2;
    float a = 6.283185307179586 * (float(i) + 0.5) / float(POLY);
    vec2 c = (1.0001 * reach / cos(3.141592653589793 / float(POLY))) * vec2(cos(a), sin(a));
#else
    int k = gl_VertexID % 6;
    vec2 c = vec2((k == 1 || k == 2 || k == 4) ? 1.0 : -1.0, (k == 2 || k == 4 || k == 5) ? 1.0 : -1.0);
    // the quad grown about its centre, st with it (the same glow; not a bulge's part): 0 but in a window's tone map
    c *= shape2.w > 1.5 ? 1.0 : 1.0 + quad_pad;
#endif
    if (shape2.w > 1.5) {  // a disc's bulge and inner disc: the middle of the quad (BULGE_REACH, x stretched by a
        // bar; at least the inner disc's 2 r0)
        float inner = 4.0 * fract(shape2.w);
        c *= min(vec2(1.0), max(vec2(0.35 * (1.0 + 2.5 * shape.w), 0.35), vec2(inner)));
    }
    st = c;
    uv = vec2(0.0);
    vec3 eye = rot * (centre + c.x * major + c.y * minor);
    // perspective with an infinite far plane and a tiny near one (clip z = 0 keeps every w > 0 point)
    gl_Position = vec4(eye.x / tan_half.x, eye.y / tan_half.y, 0.0, -eye.z);
    v_radiance = radiance;
    v_shape = shape;
    v_shape2 = shape2;
}
