#version 330 core
// A star's sprite as the star pass drew it (stars.vert), from what that pass recorded (transform feedback):
// the same clip position and point size, bit for bit, without shading the star again (the sprite tone map).
in vec4 clip;         // stars.vert's gl_Position
in float side;        // stars.vert's gl_PointSize (its point_pad starfield.STAR_PAD_PX in the star pass)
uniform float point_pad;  // added to the side (px): 0 but in a window's sprite tone map (starfield.WINDOW_PAD_PX)

void main() {
    gl_Position = clip;
    gl_PointSize = side + point_pad;
}
