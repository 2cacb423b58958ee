#version 330 core
// The wide projections of spacesim.seed.projections, resampled from the six cube faces in one pass.
// Every output pixel is taps x taps points; the lookup table (render.projected.lookup_table, float64 from
// the projection's inverse, stored as 16-bit fractions) gives each point's place in the 3x2 atlas of the
// faces: the face of its direction (largest |component|, ties x before y before z) and that face's pixel.
// The atlas is an sRGB texture, so the bilinear filter and the mean of the points are in linear light;
// the mean is encoded to sRGB again. A star's sprite is drawn by every face it reaches into (their guard
// bands), and each point reads exactly one face: a star on a seam comes out once, with its whole light.
// TAPS (points per axis and output pixel) and MASKED (1: read the mask) are compile-time constants the
// renderer defines before compiling (a loop with a uniform bound and a uniform branch cost llvmpipe ~3x).
#ifndef TAPS
#define TAPS 1
#endif
#ifndef MASKED
#define MASKED 0
#endif
uniform sampler2D atlas;   // the faces (sRGB), face f at column f mod 3, row f div 3
uniform sampler2D lut;     // (TAPS * width) x (TAPS * height): atlas coordinates of every point
#if MASKED
uniform sampler2D mask;    // same size: 1 where the point is inside the image (a fisheye's disc)
#endif
out vec4 frag;

vec3 srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

vec3 point(ivec2 at) {
    vec3 c = texture(atlas, texelFetch(lut, at, 0).xy).rgb;
#if MASKED
    c *= texelFetch(mask, at, 0).r;
#endif
    return c;
}

void main() {
#if TAPS == 1
    vec3 mean = point(ivec2(gl_FragCoord.xy));
#else
    ivec2 base = ivec2(gl_FragCoord.xy) * TAPS;
    vec3 sum = vec3(0.0);
    for (int j = 0; j < TAPS; ++j) {
        for (int i = 0; i < TAPS; ++i) {
            sum += point(base + ivec2(i, j));
        }
    }
    vec3 mean = sum / float(TAPS * TAPS);
#endif
    frag = vec4(srgb(mean), 1.0);
}
