#version 330
// A screen-aligned quad for HUD text: rect = (x, y, w, h) in normalised device coordinates,
// corners generated from gl_VertexID (no vertex buffer).
uniform vec4 rect;
out vec2 uv;
void main() {
    vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
    uv = corner;
    gl_Position = vec4(rect.xy + corner * rect.zw, 0.0, 1.0);
}
