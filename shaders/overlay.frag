#version 330
// Premultiplied RGBA text panel, blended with (ONE, ONE_MINUS_SRC_ALPHA).
uniform sampler2D panel;
in vec2 uv;
out vec4 colour;
void main() {
    colour = texture(panel, uv);
}
