// Not a program of its own: inserted after shaders/tonemap.frag's `uniform sampler2D hdr;` line
// (spacesim/render/bodies.py, tone_source_over_hdr), so that the tone map of the bands round a resolved disc's
// ray-cast square reads, for each pixel's HDR texel, the stars' buffer with the disc's glare
// added as shaders/body_glare.frag would have added it there (its arithmetic, and its blend's sum rounded
// toward zero to the buffer's half floats, as llvmpipe stores them: the same bits): the glare is tone-mapped
// where it falls without being drawn into the buffer first, one pass over those pixels instead of two.
uniform vec2 centre_px;    // the body's centre on the buffer (px, GL's lower-left origin)
uniform vec3 color;        // linear RGB, max channel 1
uniform vec4 point;        // core peak, core sigma (px), glow amplitude, glow r0 (px): weights applied
uniform vec4 disc;         // disc peak, glare at the limb (weight applied), rho (px), w
uniform float sprite;      // sprite radius R (px): the window (1 - (r/R)^2)^2 of the glare
uniform float reach;       // the glare drawn this far (px), no farther (as body_glare.frag's)
struct GlareOverHdr { int unused; };
// x rounded toward zero to a half float (normal: 10 bits of mantissa; below 2^-14 steps of 2^-24)
float glare_half(float x) {
    return abs(x) < 6.103515625e-05 ? trunc(x * 16777216.0) * 5.9604644775390625e-08
                                    : uintBitsToFloat(floatBitsToUint(x) & 0xFFFFE000u);
}
vec4 glare_fetch(GlareOverHdr marker, ivec2 texel, int lod) {
    vec4 c = texelFetch(hdr, texel, lod);
    float r = distance(vec2(texel) + 0.5, centre_px);  // body_glare.frag's gl_FragCoord at that texel
    float u = (r / sprite) * (r / sprite);
    float win = u < 1.0 ? (1.0 - u) * (1.0 - u) : 0.0;
    float s = max(r - disc.z, 0.0);
    float emit = r < reach ? disc.y * pow(1.0 + (s / point.w) * (s / point.w), -1.5) * win : 0.0;
    vec3 sum = c.rgb + color * emit;
    c.rgb = vec3(glare_half(sum.r), glare_half(sum.g), glare_half(sum.b));
    return c;
}
vec4 glare_fetch(sampler2D s, ivec2 texel, int lod) {
    return texelFetch(s, texel, lod);
}
// from here on the tone map's fetch of the HDR buffer is glare_fetch's first form, any other its second
#define hdr GlareOverHdr(0)
#define texelFetch(s, texel, lod) glare_fetch(s, texel, lod)
