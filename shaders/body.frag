#version 330 core
// One body of the Solar System into the stars' linear-light buffer (spacesim/render/bodies.py).
// Far away it is a point source with the stars' own PSF (spacesim/sky/photometry.py, StarLook: Gaussian
// core, glow, the sprite window); resolved it is a sphere, oblate along its pole, found by casting the
// pixel's ray: lit by the Sun (lunar-Lambert), or for the Sun itself limb-darkened, with the stars' glare
// around the limb. The point hands over to the sphere as the photometry's weight w says (DISC_START to
// DISC_FULL px), so flying in never jumps. Output premultiplied: the sphere covers what lies behind it
// (blend ONE, ONE_MINUS_SRC_ALPHA), the point, glow and glare add.

uniform mat4 inv_proj;     // guarded projection, inverted: NDC -> eye
uniform vec2 viewport;     // the buffer's size in pixels
uniform vec2 centre_px;    // the body's centre on the buffer (px, GL's lower-left origin)
uniform vec3 centre;       // the body's centre in eye space, in units of its equatorial radius
uniform vec3 pole;         // its north pole in eye space (unit)
uniform float polar;       // polar radius / equatorial radius
uniform vec3 sun;          // unit vector toward the Sun in eye space (zero for the Sun itself)
uniform vec3 color;        // linear RGB, max channel 1
uniform vec4 point;        // core peak, core sigma (px), glow amplitude, glow r0 (px): weights applied
uniform vec4 disc;         // disc peak (weight applied), glare at the limb (weight applied), rho (px), w
uniform float sprite;      // sprite radius R (px): the window (1 - (r/R)^2)^2 of the core and glow
uniform float is_sun;      // 1: limb darkening instead of sunlight

const float LIMB = 0.6;    // photometry.LIMB

out vec4 frag;

void main() {
    vec2 px = gl_FragCoord.xy;
    float r = distance(px, centre_px);
    float u = (r / sprite) * (r / sprite);
    float win = u < 1.0 ? (1.0 - u) * (1.0 - u) : 0.0;
    float emit = point.x * exp(-0.5 * r * r / (point.y * point.y))
               + point.z * pow(1.0 + (r / point.w) * (r / point.w), -1.5) * win;
    vec3 lit = vec3(0.0);
    float cover = 0.0;
    if (disc.w > 0.0) {
        // the pixel's ray from the eye, and the ellipsoid scaled to the unit sphere along its pole
        vec2 ndc = px / viewport * 2.0 - 1.0;
        vec4 e = inv_proj * vec4(ndc, 1.0, 1.0);
        vec3 d = normalize(e.xyz / e.w);
        float k = 1.0 / polar - 1.0;
        vec3 c = centre + k * dot(centre, pole) * pole;
        vec3 ds = d + k * dot(d, pole) * pole;
        float dd = dot(ds, ds);
        // distance of the ray from the centre, from a cross product: no cancellation far away
        vec3 x = cross(c, ds);
        float h2 = dot(x, x) / dd;
        float edge = 1.0 - h2;                       // > 0 on the disc
        float fw = max(fwidth(edge), 1e-7);
        cover = clamp(edge / fw + 0.5, 0.0, 1.0);    // one pixel of anti-aliasing at the limb
        float tca = dot(c, ds) / dd;
        if (cover > 0.0 && tca > 0.0) {
            float t = tca - sqrt(max(edge, 0.0) / dd);
            vec3 p = t * d - centre;                  // the surface point, from the centre (radii)
            vec3 n = normalize(p + (1.0 / (polar * polar) - 1.0) * dot(p, pole) * pole);
            float nv = max(dot(n, -d), 0.0);
            float nl = max(dot(n, sun), 0.0);
            // the Sun limb-darkened; a body lunar-Lambert (half Lambert, half Lommel-Seeliger, as Celestia)
            float shade = is_sun > 0.5 ? 1.0 - LIMB * (1.0 - nv) : mix(nl, 2.0 * nl / (nv + nl + 1e-6), 0.5);
            lit = color * disc.x * shade;
        } else {
            cover = 0.0;
        }
        float s = max(r - disc.z, 0.0);
        emit += disc.y * pow(1.0 + (s / point.w) * (s / point.w), -1.5) * win * (1.0 - cover);
    }
    float a = cover * disc.w;
    frag = vec4(color * emit + lit * a, a);
}
