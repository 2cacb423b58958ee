#version 330 core
// The wide projections of spacesim.seed.projections, resampled from the six cube faces in one pass.
// Every output pixel is taps x taps points; the lookup table (render.projected.lookup_table, float64 from
// the projection's inverse, stored as 16-bit fractions) gives each point's place in the 3x2 atlas of the
// faces: the face of its direction (largest |component|, ties x before y before z) and that face's pixel.
// The atlas is an sRGB texture, so the bilinear filter and the mean of the points are in linear light;
// the mean is encoded to sRGB again. A star's sprite is drawn by every face it reaches into (their guard
// bands), and each point reads exactly one face: a star on a seam comes out once, with its whole light.
uniform sampler2D atlas;   // the faces (sRGB), face f at column f mod 3, row f div 3
uniform sampler2D lut;     // (taps * width) x (taps * height): atlas coordinates of every point
uniform sampler2D mask;    // same size: 1 where the point is inside the image (a fisheye's disc)
uniform float masked;      // 1: read the mask
uniform int taps;          // points per axis and output pixel
out vec4 frag;

vec3 srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    ivec2 base = ivec2(gl_FragCoord.xy) * taps;
    vec3 sum = vec3(0.0);
    for (int j = 0; j < taps; ++j) {
        for (int i = 0; i < taps; ++i) {
            ivec2 at = base + ivec2(i, j);
            vec3 c = texture(atlas, texelFetch(lut, at, 0).xy).rgb;
            if (masked > 0.5) c *= texelFetch(mask, at, 0).r;
            sum += c;
        }
    }
    frag = vec4(srgb(sum / float(taps * taps)), 1.0);
}
