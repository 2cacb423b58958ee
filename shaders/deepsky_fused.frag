// The largest glow of a frame over the stars alone, its light and tone map in one pass: drawn over a polygon round
// its ellipse (deepsky.vert with POLY: as far as its light can show, spacesim.render.deepsky.dark_reach)
// after the rest of the image is tone-mapped, it adds its light (deepsky.frag's glow_light) to the HDR buffer's
// texel there (the stars, the other glows), truncated to half precision as the light pass's blend into that
// buffer would, and tone-maps the sum. Appended to tonemap.frag's functions and deepsky.frag's (no #version
// line: spacesim.render.deepsky.fused_source). Within one 8-bit level of the two passes' image
// (tests/render/test_deepsky_render.py): the profile here is interpolated from this image's window
// coordinates, not the HDR buffer's, which the guard band offsets.

// x to half precision, truncated toward zero (llvmpipe's blend into RGBA16F), for the normal halves
vec3 to_half(vec3 x) {
    return uintBitsToFloat(floatBitsToUint(x) & uvec3(0xFFFFE000u));
}

void main() {
    vec3 light;
    if (!glow_light(light)) discard;
#ifdef NO_HDR
    vec3 c = vec3(0.0);  // drawn only where the HDR buffer holds nothing (spacesim.render.deepsky: no stars drawn)
#else
    vec3 c = texelFetch(hdr, ivec2(gl_FragCoord.xy) + ivec2(guard), 0).rgb;
#endif
    frag = vec4(display(max(to_half(c + light), vec3(0.0))), 1.0);
}
