#version 330 core
// Up to 32 screen-aligned rectangles in one draw call (spacesim/render/bodies.py: a disc's glare bands, and the
// same bands again in the tone map), in the normalised device coordinates of the stars' guard-banded buffer:
// six vertices each (no vertex buffer: gl_VertexID), the two triangles shaders/rect.vert's strip makes of one
// rectangle (its corners 0, 1, 2 and 2, 1, 3) by the same arithmetic, so the same pixels.
uniform vec4 rects[32];  // x0, y0, x1, y1 (NDC) each; the draw's vertex count says how many are set
// added to each side (NDC): 0 but in a tone map drawn into a window's own framebuffer (starfield.WINDOW_PAD_PX)
uniform vec2 pad;
const int CORNER[6] = int[6](0, 1, 2, 2, 1, 3);
void main() {
    int c = CORNER[gl_VertexID % 6];
    vec4 rect = rects[gl_VertexID / 6];
    vec2 corner = vec2(c & 1, (c >> 1) & 1);
    gl_Position = vec4(mix(rect.xy - pad, rect.zw + pad, corner), 0.0, 1.0);
}
