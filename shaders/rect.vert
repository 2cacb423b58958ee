#version 330 core
// A screen-aligned rectangle (no vertex buffer: gl_VertexID 0..3 as a strip) in the normalised device
// coordinates of the stars' guard-banded buffer: a body's sprite, and the same region again in the tone map.
uniform vec4 rect;  // x0, y0, x1, y1 (NDC)
// added to each side (NDC): 0 but in a tone map drawn into a window's own framebuffer (starfield.WINDOW_PAD_PX)
uniform vec2 pad;
void main() {
    vec2 corner = vec2(gl_VertexID & 1, (gl_VertexID >> 1) & 1);
    gl_Position = vec4(mix(rect.xy - pad, rect.zw + pad, corner), 0.0, 1.0);
}
