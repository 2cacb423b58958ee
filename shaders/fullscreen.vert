#version 330 core
// One triangle that covers the screen; no vertex buffer (gl_VertexID 0, 1, 2).
out vec2 uv;
void main() {
    vec2 v = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    uv = v;
    gl_Position = vec4(v * 2.0 - 1.0, 0.0, 1.0);
}
