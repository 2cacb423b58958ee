#version 330 core
// One body of the Solar System into the stars' linear-light buffer (spacesim/render/bodies.py).
// Far away it is a point source with the stars' own PSF (spacesim/sky/photometry.py, StarLook: Gaussian
// core, glow, the sprite window); resolved it is a sphere, oblate along its pole, found by casting the
// pixel's ray in units of the body's equatorial radius (no depth buffer: what is nearer is drawn later).
// The point hands over to the sphere as the photometry's weight w says (DISC_START to DISC_FULL px), so
// flying in never jumps. Output premultiplied: the sphere covers what lies behind it (blend ONE,
// ONE_MINUS_SRC_ALPHA), the point, glow, glare and the atmosphere's limb glow add.
//
// The resolved sphere:
// - its surface map (the IAU body frame: x the prime meridian, z the north pole; u = east longitude / 360°,
//   v = 0 at the north pole), mipmapped, with gradients that do not jump at the map's seam;
// - shaded Lambert (atmospheres), Minnaert-darkened toward the limb (the giants), or lunar-Lambert with
//   McEwen's phase function L(alpha) (airless bodies: the full Moon is flat); the Sun limb-darkened;
// - the terminator as soft as the Sun's disc seen from the body; the night side dark but for the map's
//   emitted light (the Earth's cities);
// - the shadows of up to MAX_OCC spheres (the analytic overlap of the Sun's disc with the occluder's,
//   spacesim/solar/eclipse.py's formula), the light refracted into an atmosphere's umbra tinted;
// - rings in the equatorial plane, a ray-plane intersection in the same ray cast (ring and globe occlude
//   each other exactly), translucent by the radial transmission profile, lit from the Sun on their lit
//   face, the globe's shadow on them and theirs on the globe;
// - an atmosphere's limb glow (its column along the ray, lit where the Sun is above its horizon, with a
//   forward-scattering phase term that brightens it toward the terminator seen against the Sun).
//
// Variants: spacesim/render/bodies.py compiles this file with #defines (llvmpipe runs both sides of a
// branch for every pixel, so what a body does not need is compiled out, not skipped): RESOLVED (0: the
// point source alone), IS_SUN, MODEL (0, 1, 2 as below), HAS_MAP, HAS_NIGHT, NIGHT_IN_SURF (the night map
// is the surface map's alpha: one texture read, not two), HAS_RING, HAS_ATMO, HAS_OCC,
// EMIT (0: a disc filling the view, without the point source's light and the glare), POINT_TERMS (0: a disc
// alone, w = 1, whose point core and glow are zero, and so their terms: the glare alone).
#ifndef RESOLVED
#define RESOLVED 1
#endif
#ifndef IS_SUN
#define IS_SUN 0
#endif
#ifndef MODEL
#define MODEL 2
#endif
#ifndef HAS_MAP
#define HAS_MAP 0
#endif
#ifndef HAS_NIGHT
#define HAS_NIGHT 0
#endif
#ifndef NIGHT_IN_SURF
#define NIGHT_IN_SURF 0
#endif
#ifndef HAS_RING
#define HAS_RING 0
#endif
#ifndef HAS_ATMO
#define HAS_ATMO 0
#endif
#ifndef HAS_OCC
#define HAS_OCC 0
#endif
#ifndef EMIT
#define EMIT 1
#endif
#ifndef POINT_TERMS
#define POINT_TERMS 1
#endif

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

uniform vec3 meridian;     // the prime meridian's direction on the equator, eye space (unit, normal to pole)
// MODEL: 0 Lambert, 1 Lambert with Minnaert limb darkening, 2 lunar-Lambert (McEwen)
uniform float sun_ang;     // the Sun's angular radius seen from the body (rad)
uniform sampler2D surf;    // HAS_MAP: the linear reflectance tint, scaled by map_gain
uniform float map_gain;
uniform float lon_offset;  // turns east the map's features have drifted since its epoch (Jupiter's GRS)
uniform sampler2D night_map; // HAS_NIGHT: emitted light on the night side, night_gain times (NIGHT_IN_SURF:
                             // surf's alpha instead)
uniform float night_gain;
uniform vec4 atmo;         // HAS_ATMO's limb glow: linear RGB, the optical depth straight up
uniform vec2 atmo_shape;   // scale height (radii), forward-scattering asymmetry g (0 Rayleigh .. 0.8 haze)
uniform vec2 ring_span;    // HAS_RING:    // inner, outer radius of the rings (radii)
uniform sampler2D ring_tex; // across ring_span: r the face-on transmission exp(-tau), g the reflectance
uniform vec3 ring_rgb;     // the rings' sunlit reflectance tint
const int MAX_OCC = 4;
uniform int n_occ;         // HAS_OCC: how many of occ are set
uniform vec4 occ[MAX_OCC];     // occluder centre from the body's centre (eye space, radii), its radius (radii)
uniform vec4 occ_tint[MAX_OCC]; // light refracted into its umbra's axis: RGB relative to full sunlight, a: 1 if any
uniform vec3 umbra_edge;   // ... and at its edge

const float LIMB = 0.6;    // photometry.LIMB
const float PI = 3.14159265358979;
const float MINNAERT_K = 1.15;

out vec4 frag;

// the visible fraction of the Sun's disc (angular radius a) behind a disc of angular radius b whose centre
// is c away: one minus the area of the two discs' lens over the Sun's area
float sun_visible(float a, float b, float c) {
    if (c >= a + b) return 1.0;
    if (c <= abs(a - b)) return b >= a ? 0.0 : 1.0 - (b * b) / (a * a);
    float a2 = a * a, b2 = b * b, c2 = c * c;
    float k1 = acos(clamp((c2 + a2 - b2) / (2.0 * c * a), -1.0, 1.0));
    float k2 = acos(clamp((c2 + b2 - a2) / (2.0 * c * b), -1.0, 1.0));
    float k3 = 0.5 * sqrt(max((-c + a + b) * (c + a - b) * (c - a + b) * (c + a + b), 0.0));
    return clamp(1.0 - (a2 * k1 + b2 * k2 - k3) / (PI * a2), 0.0, 1.0);
}

// sunlight reaching point q (radii from the body's centre, eye space) past the occluders: RGB
vec3 eclipse_light(vec3 q) {
    vec3 light = vec3(1.0);
    for (int k = 0; k < min(n_occ, MAX_OCC); ++k) {  // a trip count unknown to the compiler: not unrolled
        vec3 o = occ[k].xyz - q;
        float along = dot(o, sun);
        if (along <= 0.0) continue;
        float dist = length(o);
        float b = asin(min(occ[k].w / dist, 1.0));
        float c = atan(length(cross(o, sun)), along);
        float f = sun_visible(sun_ang, b, c);
        if (occ_tint[k].a > 0.5) {  // the refracted light, brighter and less red toward the umbra's edge
            float depth = b > sun_ang ? clamp(1.0 - c / (b - sun_ang), 0.0, 1.0) : 0.0;
            light *= vec3(f) + (1.0 - f) * mix(umbra_edge, occ_tint[k].rgb, depth);
        } else {
            light *= f;
        }
    }
    return light;
}

// the face-on transmission of the rings at radius r (radii); 1 outside them
float ring_transmission(float r) {
    if (r < ring_span.x || r > ring_span.y) return 1.0;
    return texture(ring_tex, vec2((r - ring_span.x) / (ring_span.y - ring_span.x), 0.5)).r;
}

// the fraction of sunlight the globe lets reach q (radii from the centre): the globe's shadow, softened over
// the Sun's disc, and over ``soft`` radii at least (half a pixel's width where q is seen)
float globe_shadow(vec3 q, float soft) {
    float k = 1.0 / polar - 1.0;
    vec3 qs = q + k * dot(q, pole) * pole;
    vec3 ss = sun + k * dot(sun, pole) * pole;
    float ls = length(ss);
    float along = -dot(qs, ss) / ls;          // toward the Sun: the nearest approach ahead of q
    if (along <= 0.0) return 1.0;
    float miss = length(cross(qs, ss)) / ls;  // the Sun ray's distance from the centre (scaled)
    float pen = max(sun_ang * along, max(soft, 1e-4));
    return smoothstep(1.0 - pen, 1.0 + pen, miss);
}

// one ray through the rings: premultiplied RGB and coverage (0 where it misses them), tr its distance.
// ``fw``: the pixel's width across the rings in radii (0 for a ray of a supersampled pixel): a pixel on the
// rings' inner or outer edge is covered in proportion, its light taken at the edge
vec4 ring_sample(vec3 d, float fw, out float tr) {
    float dn = dot(d, pole);
    tr = dot(centre, pole) / (abs(dn) > 1e-9 ? dn : 1e-9);
    vec3 q = tr * d - centre;
    float rr = length(q);
    float h = 0.5 * fw;
    if (tr <= 0.0 || rr < ring_span.x - h || rr > ring_span.y + h) return vec4(0.0);
    float part = fw > 0.0 ? clamp((rr - ring_span.x) / fw + 0.5, 0.0, 1.0) * clamp((ring_span.y - rr) / fw + 0.5, 0.0, 1.0)
                          : 1.0;
    q *= clamp(rr, ring_span.x, ring_span.y) / max(rr, 1e-9);
    rr = clamp(rr, ring_span.x, ring_span.y);
    vec2 prof = texture(ring_tex, vec2((rr - ring_span.x) / (ring_span.y - ring_span.x), 0.5)).rg;
    float tau = -log(max(prof.r, 1e-6));
    float mu = max(abs(dn), 1e-4);
    float mu0 = abs(dot(sun, pole));
    // the transmission along the view and along the sunlight: two exponentials for the three terms
    float t_view = exp(-tau / mu), t_sun = exp(-tau / max(mu0, 1e-4));
    float alpha_r = 1.0 - t_view;
    // single scattering: the lit face reflects, the unlit one lets the scattered light through
    bool lit_face = dot(sun, pole) * dn < 0.0;
    float refl = lit_face
        ? mu0 / (mu0 + mu) * (1.0 - t_view * t_sun)
        : 0.35 * mu0 / max(abs(mu - mu0), 1e-3) * abs(t_sun - t_view);
    vec3 light = vec3(globe_shadow(q, 0.5 * fw));
#if HAS_OCC
    light *= eclipse_light(q);
#endif
    return part * vec4(disc.x * 2.0 * ring_rgb * prof.g * refl * light, alpha_r);
}

// the map's coordinates of surface point p: (u, v), u = east longitude / 360°, v = 0 at the north pole
vec2 map_uv(vec3 p) {
    vec3 east = cross(pole, meridian);
    float lon = atan(dot(p, east), dot(p, meridian));
    float lat = asin(clamp(dot(p, pole) / length(p), -1.0, 1.0));
    return vec2(fract(lon / (2.0 * PI) - lon_offset), 0.5 - lat / PI);
}

// the map's gradients (d(u, v)/dx, d(u, v)/dy) at uv: of the longitude's two forms, the one without the
// seam's jump (explicit: llvmpipe's implicit level of detail turns to noise where the gradients are tiny,
// a metre above the ground)
vec4 map_grads(vec2 uv) {
    float u2 = fract(uv.x + 0.5) - 0.5;               // the same longitude, its seam on the far side
    vec2 g1 = vec2(dFdx(uv.x), dFdy(uv.x)), g2 = vec2(dFdx(u2), dFdy(u2));
    vec2 gu = dot(g1, g1) <= dot(g2, g2) ? g1 : g2;
    return vec4(gu.x, dFdx(uv.y), gu.y, dFdy(uv.y));
}

// the body's reflectance toward the eye (per unit of the disc's peak): mu0 = n.sun, mu = n.view
float shading(float mu0, float mu, float cos_phase) {
    float m0 = max(mu0, 0.0);
#if MODEL == 2
    float alpha = degrees(acos(clamp(cos_phase, -1.0, 1.0)));
    float L = clamp(1.0 + alpha * (-0.019 + alpha * (2.42e-4 - 1.46e-6 * alpha)), 0.0, 1.0);
    return 2.0 * L * m0 / (m0 + max(mu, 0.0) + 1e-6) + (1.0 - L) * m0;
#elif MODEL == 1
    return m0 * pow(max(m0 * mu, 1e-6), MINNAERT_K - 1.0);  // mu0^k mu^(k-1)
#else
    return m0;
#endif
}

void main() {
    vec2 px = gl_FragCoord.xy;
#if EMIT
    float r = distance(px, centre_px);
    float u = (r / sprite) * (r / sprite);
    float win = u < 1.0 ? (1.0 - u) * (1.0 - u) : 0.0;
#if POINT_TERMS
    float emit = point.x * exp(-0.5 * r * r / (point.y * point.y))
               + point.z * pow(1.0 + (r / point.w) * (r / point.w), -1.5) * win;
#else
    float emit = 0.0;
#endif
#else
    float emit = 0.0;
#endif
#if RESOLVED == 0
    frag = vec4(color * emit, 0.0);
#else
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
    float cover = clamp(edge / fw + 0.5, 0.0, 1.0);  // one pixel of anti-aliasing at the limb
    float tca = dot(c, ds) / dd;
    // the surface point (clamped to the limb off the disc, so that its gradients stay defined)
    float t = tca - sqrt(max(edge, 0.0) / dd);
    vec3 p = t * d - centre;                     // from the centre (radii)
    vec3 n = normalize(p + (1.0 / (polar * polar) - 1.0) * dot(p, pole) * pole);
    float nv = max(dot(n, -d), 0.0);
    float nl = dot(n, sun);
#if IS_SUN
    vec3 lit = color * disc.x * (1.0 - LIMB * (1.0 - nv));
#else
#if HAS_MAP || HAS_NIGHT
    vec2 uv = map_uv(p);
    vec4 gr = map_grads(uv);
#endif
#if HAS_MAP
    vec4 texel = textureGrad(surf, uv, gr.xy, gr.zw);  // NIGHT_IN_SURF: the night map in its alpha
    vec3 tint = map_gain * texel.rgb;
#else
    vec3 tint = color;
#endif
    float soft = smoothstep(-sun_ang, sun_ang, nl);   // the Sun's disc setting at the terminator
    vec3 light = vec3(soft);
#if HAS_OCC
    light *= eclipse_light(p);
#endif
#if HAS_RING
    {  // the rings' shadow on the globe (a loop run once or never: see the rings)
        float sp = dot(sun, pole);
        float tr = -dot(p, pole) / (abs(sp) > 1e-5 ? sp : 1e-5);
        float rs = length(p + tr * sun);
        for (int j = 0; j < (tr > 0.0 && rs >= ring_span.x && rs <= ring_span.y && edge > 0.0 ? 1 : 0); ++j)
            light *= pow(ring_transmission(rs), 1.0 / max(abs(sp), 1e-5));
    }
#endif
    vec3 lit = disc.x * tint * light * shading(nl, nv, dot(sun, -d));
#if HAS_NIGHT
    // (a loop run once or never: the day side does not read the night map, or in the alpha, weigh it)
    for (int j = 0; j < (nl < 0.05 ? 1 : 0); ++j)
        lit += disc.x * night_gain * (1.0 - smoothstep(-0.1, 0.05, nl))
#if NIGHT_IN_SURF
             * texel.a
#else
             * textureGrad(night_map, uv, gr.xy, gr.zw).r
#endif
             * vec3(1.0, 0.72, 0.42);  // sodium and incandescent light: warm
#endif
#endif
    if (tca <= 0.0) cover = 0.0;
    vec3 body = lit * cover;
    float a = cover;
#if HAS_RING
    {
        // nearly edge-on the rings are thinner than a pixel: then 16 rays across the pixel, not one
        vec3 ddx = dFdx(d), ddy = dFdy(d);
        // thin: the rings' radial span, foreshortened, under three pixels across, where a ray across the
        // pixel can reach them: one meeting their plane within their outer radius is at least
        // |centre.pole| / (|centre| + outer) from parallel to it (not the rays toward the plane's horizon)
        float dn0 = dot(d, pole);
        bool reach = abs(dn0) + 0.5 * (abs(dot(ddx, pole)) + abs(dot(ddy, pole)))
                     >= abs(dot(centre, pole)) / (length(centre) + ring_span.y);
        bool thin = reach && (ring_span.y - ring_span.x) * abs(dn0) < 3.0 * length(ddy) * length(centre);
        int ns1 = thin ? 4 : 1;
        float tr0 = dot(centre, pole) / (abs(dn0) > 1e-9 ? dn0 : 1e-9);
        float rr0 = length(tr0 * d - centre);
        // a single ray's pixel spans fw radii across the rings: its edge pixels are covered in part
        // (at most a third of their span: wider is the thin case's, and across the plane's horizon the
        // derivative is no pixel's width)
        float fw = thin ? 0.0 : min(length(vec2(dFdx(rr0), dFdy(rr0))), (ring_span.y - ring_span.x) / 3.0);
        bool hits = thin || (tr0 > 0.0 && rr0 >= ring_span.x - 0.5 * fw && rr0 <= ring_span.y + 0.5 * fw);
        vec4 ring = vec4(0.0);
        float front = 0.0;
        // a loop, not a branch: llvmpipe runs both sides of a branch for every pixel, but a loop only while
        // one of its pixels still needs it (and a trip count the compiler cannot know is not unrolled)
        for (int j = 0; j < (hits ? ns1 * ns1 : 0); ++j) {
            vec3 dj = ns1 == 1 ? d : normalize(d + ((float(j % 4) + 0.5) / 4.0 - 0.5) * ddx
                                               + ((float(j / 4) + 0.5) / 4.0 - 0.5) * ddy);
            float tr;
            vec4 smp = ring_sample(dj, fw, tr);
            ring += smp;
            front += smp.a > 0.0 && (cover <= 0.0 || tr < t) ? smp.a : 0.0;
        }
        float ns = float(ns1 * ns1);
        ring /= ns;
        float fa = front / ns;               // ring coverage in front of the globe, and behind it
        float ba = ring.a - fa;
        vec3 frgb = ring.a > 0.0 ? ring.rgb * (fa / ring.a) : vec3(0.0);
        vec3 brgb = ring.a > 0.0 ? ring.rgb * (ba / ring.a) : vec3(0.0);
        body = frgb + (1.0 - fa) * (body + (1.0 - cover) * brgb);
        a = fa + (1.0 - fa) * (cover + (1.0 - cover) * ba);
    }
#endif
    vec3 glow = vec3(0.0);
#if HAS_ATMO
    // (a loop run once or never: see the rings)
    for (int j = 0; j < (tca > 0.0 && (edge > 0.0 || sqrt(h2) - 1.0 < 12.0 * atmo_shape.x) ? 1 : 0); ++j) {
        // the air mass along the ray: 1 / mu down to the ground (at most the grazing one), sqrt(2 pi / H)
        // e^(-z/H) past the limb at altitude z (the Chapman grazing column of an exponential atmosphere)
        float H = atmo_shape.x;
        float hgt = sqrt(h2) - 1.0;
        float graze = sqrt(2.0 * PI / H);
        bool ground = edge > 0.0;
        float mass = ground ? min(1.0 / max(nv, 1e-3), graze) : exp(-max(hgt, 0.0) / H) * graze;
        float tau = atmo.w * mass;                 // atmo.w: the optical depth straight up
        vec3 pt = ground ? n : normalize(tca * d - centre);  // where the ray meets the air
        float day = smoothstep(-0.12, 0.2, dot(pt, sun));
        float g = atmo_shape.y;
        float cth = dot(sun, d);                                 // scattering angle: 1 looking sunward
        float ray = 0.75 * (1.0 + cth * cth);
        float hq = 1.0 + g * g - 2.0 * g * cth;
        float hg = (1.0 - g * g) / (hq * sqrt(hq));                // (1 + g^2 - 2 g cos)^(-3/2): no pow
        float phase = mix(ray, hg, 0.7 * step(1e-3, g));
        vec3 lightg = vec3(1.0);
#if HAS_OCC
        lightg = eclipse_light(pt);
#endif
        // the light scattered toward the eye (single scattering, saturating along a long path); the ground
        // seen through the same air dimmed by it
        glow = disc.x * atmo.rgb * (1.0 - exp(-tau)) * day * phase * lightg;
        body *= ground ? exp(-tau) : 1.0;
    }
#endif
#if EMIT
    float s = max(r - disc.z, 0.0);
    emit += disc.y * pow(1.0 + (s / point.w) * (s / point.w), -1.5) * win * (1.0 - cover);
#endif
    frag = vec4(color * emit + (body + glow) * disc.w, a * disc.w);
#endif
}
