// The largest glow of a frame over the stars alone, its light and tone map in one pass: drawn over a polygon round
// its ellipse (deepsky.vert with POLY: as far as its light can show, spacesim.render.deepsky.dark_reach); with
// FUSED_DIFFUSE, over the Milky Way's diffuse map, the full-resolution middle of a disc drawn into that map (over the
// polygon round its middle_reach) or a glow apart from every other (over its quad), the diffuse light added too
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
    vec4 h = vec4(0.0);  // drawn only where the HDR buffer holds nothing (spacesim.render.deepsky: no stars drawn)
#else
    vec4 h = texelFetch(hdr, ivec2(gl_FragCoord.xy) + ivec2(guard), 0);
#endif
    vec3 c = max(to_half(h.rgb + light), vec3(0.0));
#ifdef FUSED_DIFFUSE
    // over the Milky Way's diffuse map: its light added as tonemap.frag's exact pass adds it (dithered, behind the
    // bodies the HDR buffer's alpha says cover it)
    vec3 d = max(textureLod(diffuse, (gl_FragCoord.xy + vec2(guard)) / diffuse_extent, 0.0).rgb, vec3(0.0));
    float l = dot(d, LUMA);
    float n = dither_hash(gl_FragCoord.xy) - 0.5;
    c += l > 0.0 ? d * (max(0.0, 1.0 + n * rel_step(l)) * (1.0 - clamp(h.a, 0.0, 1.0))) : vec3(0.0);
#endif
    frag = vec4(display(c), 1.0);
}
