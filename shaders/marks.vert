#version 330 core
// Sky marks (spacesim.skymarks): lines, brackets and label glyphs, positioned in continuous pixels
// (x right, y down from the top edge, as spacesim.skylayout computes them in float64) and coloured
// per vertex. uv < 0 means a flat colour, otherwise a texel of the label atlas.
uniform vec2 viewport;
in vec2 in_px;
in vec2 in_uv;
in vec4 in_color;
out vec2 uv;
out vec4 color;
void main() {
    uv = in_uv;
    color = in_color;
    gl_Position = vec4(in_px.x / viewport.x * 2.0 - 1.0, 1.0 - in_px.y / viewport.y * 2.0, 0.0, 1.0);
}
