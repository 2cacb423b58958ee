#version 330 core
// Premultiplied alpha out (blended with ONE, ONE_MINUS_SRC_ALPHA onto the final RGBA8 image).
// The atlas holds premultiplied white glyphs with a dark outline.
uniform sampler2D atlas;
in vec2 uv;
in vec4 color;
out vec4 frag;
void main() {
    vec4 c = color;
    if (uv.x >= 0.0) {
        vec4 t = texture(atlas, uv);
        c = vec4(t.rgb * color.rgb, t.a) * color.a;
    } else {
        c.rgb *= c.a;
    }
    frag = c;
}
