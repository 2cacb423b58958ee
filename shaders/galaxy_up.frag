#version 330 core
// Adds the low-resolution diffuse galaxy light (rendered by galaxy.frag into a quarter-size buffer)
// to the full HDR buffer, bilinearly upsampled: the light is smooth on the scale of many pixels.
uniform sampler2D low;
uniform vec2 buffer_size;   // the full HDR buffer in pixels
out vec4 frag;
void main() {
    frag = vec4(texture(low, gl_FragCoord.xy / buffer_size).rgb, 1.0);
}
