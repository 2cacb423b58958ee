#version 330 core
// The light around a resolved body's disc (spacesim/render/bodies.py): where body.frag's ray cannot meet the
// disc, all it adds is the stars' PSF of the point (Gaussian core and windowed glow, weight 1 - w applied)
// and the glare from the limb (weight w applied) — written here with body.frag's own arithmetic, so the
// same light, without its per-pixel ray cast. Alpha 0: it adds (blend ONE, ONE_MINUS_SRC_ALPHA).
// Compiled twice: with POINT_TERMS defined for a disc still handing over from the point (0 < w < 1), without
// it for a disc alone (w = 1: the point's core and glow are zero, and so their terms).

uniform vec2 centre_px;    // the body's centre on the buffer (px, GL's lower-left origin)
uniform vec3 color;        // linear RGB, max channel 1
uniform vec4 point;        // core peak, core sigma (px), glow amplitude, glow r0 (px): weights applied
uniform vec4 disc;         // disc peak, glare at the limb (weight applied), rho (px), w
uniform float sprite;      // sprite radius R (px): the window (1 - (r/R)^2)^2 of the core, glow and glare
uniform float reach;       // a disc alone (no POINT_TERMS): its glare drawn this far (px), no farther

out vec4 frag;

void main() {
    float r = distance(gl_FragCoord.xy, centre_px);
    float u = (r / sprite) * (r / sprite);
    float win = u < 1.0 ? (1.0 - u) * (1.0 - u) : 0.0;
    float s = max(r - disc.z, 0.0);
#ifdef POINT_TERMS
    float emit = point.x * exp(-0.5 * r * r / (point.y * point.y))
               + point.z * pow(1.0 + (r / point.w) * (r / point.w), -1.5) * win;
    emit += disc.y * pow(1.0 + (s / point.w) * (s / point.w), -1.5) * win;
#else
    float emit = r < reach ? disc.y * pow(1.0 + (s / point.w) * (s / point.w), -1.5) * win : 0.0;
#endif
    frag = vec4(color * emit, 0.0);
}
