#version 330 core
// One star -> one point sprite. Everything per star happens here, on the GPU (docs/design.md, "Performance rules"):
// camera-relative position from a double-precision camera carried as a float32 high/low split,
// apparent magnitude from distance, and the star's PSF from spacesim/photometry.py (the one model:
// effective magnitude, perceptual core with its gate, glow growing with the log of the flux, disc).

in vec3 pos_hi;      // finite star: float32(p); at infinity: the unit direction
in vec3 pos_lo;      // finite star: float32(p - pos_hi); at infinity: 0
in float mag;        // finite star: absolute magnitude M_V; at infinity: apparent magnitude m
in vec3 color;       // linear RGB, max channel 1
in float radius_pc;  // < 0: a star at infinity; else the star's physical radius in pc (0: unknown)
in vec3 vel;         // finite star: space velocity, pc per Julian year (no buffer bound: 0)
in float temp_k;     // the star's black-body temperature (K): its colour and V flux when seen Doppler-shifted

uniform mat3 rot;          // A: world -> camera (docs/design.md, "Frames and units"), rotation part of the view only
uniform vec3 cam_hi;       // float32(camera position)
uniform vec3 cam_lo;       // float32(camera position - cam_hi)
uniform mat4 proj;         // perspective for unit directions (spacesim.projection)
uniform vec2 viewport;     // size of the guard-banded HDR buffer in pixels
uniform float guard;       // width of the guard band (px): the image proper is [guard, guard + inner]
uniform vec2 inner;        // the image's own size in pixels
uniform float px_per_rad;  // pixels per radian at the image centre (for disc sizes)
uniform float mag_shift;   // photometry: mu = m - mag_shift (fov gain, exposure, stops, adaptation)
uniform float mag_limit;   // photometry.limiting_magnitude: m >= mag_limit draws nothing
uniform float gate;        // core_peak(limiting_mag): the core is sqrt(A^2 - gate^2)
uniform float sigma;       // core Gaussian sigma in px: the minimum footprint
uniform float core_k;      // -0.5 / sigma^2 * log2(e): the Gaussian core is exp2(core_k * r^2)
uniform float glow_gain;   // glow amplitude per unit flux
uniform float glow_max;    // soft-clip ceiling of the glow amplitude
uniform float glow_flux;   // flux below which the glow fades out quadratically (glow for bright stars only)
uniform float glow_radius; // r0 of the glow profile (1 + (r/r0)^2)^-1.5 below saturation, px
uniform float threshold;   // half an 8-bit step in linear light: below this nothing shows
uniform float max_radius;  // largest sprite radius in px
uniform float min_distance;// pc: a finite star never gets closer than this
uniform float saturation;  // colour saturation (colour.saturate)
uniform float epoch_years; // Julian years from the catalogue's epoch to the frame's date (linear space motion)
uniform float point_pad;  // added to the sprite's side (px): starfield.STAR_PAD_PX in the star pass and the direct
                          // program (stars.frag keeps the pixels within r < R), + WINDOW_PAD_PX in a window's tone map
uniform vec4 hide;         // xyz: the centre of a sphere relative to the camera (pc), w: its radius; finite stars
                           // inside it are not drawn (the star an observer sits at, seen from a stereo eye)
uniform vec4 cover;        // xyz: the axis of a cone from the camera (world frame, unit), w: its half-angle (rad;
                           // 0: none): wholly behind an opaque globe drawn over the stars, so a star whose whole
                           // sprite lies within it is not drawn (spacesim/render/bodies.py, BodyLayer.star_cover)
uniform float face_scale;  // > 0: a cube face of a wide projection (render.projected), this many face pixels per
                           // output pixel at its centre: the PSF is drawn in output pixels, stretched by the
                           // face's own scale at the star (radially 1 + t^2, tangentially sqrt(1 + t^2)), so
                           // resampled it is round and keeps its light; 0: an ordinary frame
// the relativistic view (spacesim.sky.relativity; Weiskopf, Kraus & Ruder 1999): beta_len == 0 is at rest
uniform vec3 beta_v;       // the observer's velocity / c, world frame
uniform float beta_len;    // |beta_v|
uniform float beta_gamma;  // gamma
uniform float beta_k;      // (gamma - 1) / beta^2
uniform sampler2D doppler_lut;  // N x 1: rgb (max channel 1) and log10 g_V(T) at ln T (relativity.doppler_table)
uniform vec3 lut_range;    // ln T of the first and last texel, texel count

flat out vec3 v_color;     // linear RGB of the star (saturation applied)
flat out vec4 v_psf;       // core peak, glow amplitude, 1/r0^2, sprite radius
flat out vec4 v_disc;      // disc radius rho (0: no disc), disc peak, glare amplitude at the limb, core_k of sigma'
flat out vec4 v_shape;     // the sprite's radial direction (point-sprite coordinates), 1/radial and
                           // 1/tangential scale (face pixels per PSF pixel): (1, 0, 1, 1) but on a cube face
flat out vec2 v_centre;    // the star's centre in pixels of the guard-banded buffer (window coordinates)

// photometry.py constants (a test keeps them equal)
const float CORE_PEAK = 0.4;
const float CORE_KNEE = 4.8;
const float CORE_SLOPE_BRIGHT = 0.75;
const float CORE_SLOPE_FAINT = 1.5;
const float CORE_SAT = 2.0;
const float CORE_GROWTH = 0.5;
const float CORE_MAX = 60000.0;
const float GLOW_GROWTH = 0.4;
const float DISC_START = 0.5;
const float DISC_FULL = 1.5;
const float DISC_PEAK = 1.2;
const float LIMB = 0.6;
const float GLARE_AT_LIMB = 0.5;
const float SPRITE_CUT = 4.0;    // photometry.SPRITE_CUT / THRESHOLD

const float LOG10 = 0.4342944819;
const float LOG2_10 = 3.3219280949;
const float MIN_FORWARD = 1e-6;
const float MIN_RADIUS_SIGMAS = 2.5;  // the smallest sprite: the core Gaussian is invisible beyond it
const float CORE_WIDE = 22.7598950; // exp(MIN_RADIUS_SIGMAS^2 / 2)

void nothing() {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);   // outside the clip volume: nothing drawn
    gl_PointSize = 1.0;
    v_color = vec3(0.0); v_psf = vec4(0.0); v_disc = vec4(0.0); v_shape = vec4(1.0, 0.0, 1.0, 1.0);
    v_centre = vec2(0.0);
}

vec4 doppler_lookup(float lnt) {    // linear in ln T between texel centres, clamped at the ends
    float x = clamp((lnt - lut_range.x) / (lut_range.y - lut_range.x), 0.0, 1.0);
    return texture(doppler_lut, vec2((x * (lut_range.z - 1.0) + 0.5) / lut_range.z, 0.5));
}

void main() {
    vec3 rel;
    float m = mag;
    float d = 0.0;
    if (radius_pc < 0.0) {
        rel = pos_hi;
    } else {
        // (hi - hi) is exact for nearby values (Sterbenz), (lo - lo) keeps the rest: no float32 jitter
        rel = (pos_hi - cam_hi) + (pos_lo - cam_lo) + vel * epoch_years;
        if (hide.w > 0.0 && length(rel - hide.xyz) < hide.w) {
            nothing();
            return;
        }
        d = max(length(rel), min_distance);
        m = mag + 5.0 * LOG10 * log(d) - 5.0;
    }
    vec3 col = color;
    float dop = 1.0;
    if (beta_len > 0.0) {
        // aberration: n' = [n + ((gamma - 1)(n.v) + gamma beta) v] / [gamma (1 + beta n.v)]; D = gamma (1 + beta n.v)
        vec3 n = rel * inversesqrt(max(dot(rel, rel), 1e-60));
        float c = dot(n, beta_v);
        dop = beta_gamma * (1.0 + c);
        rel = (n + (beta_k * c + beta_gamma) * beta_v) / dop;
        // a black body at T is seen at D T: its colour there, and its V flux g(D T) / (D^2 g(T))
        float lnt = log(max(temp_k, 1.0));
        float lns = lnt + log(dop);
        if (!(lns >= lut_range.x)) {   // colder than the table (300 K): nothing in V (or NaN)
            nothing();
            return;
        }
        vec4 shifted = doppler_lookup(lns);
        float lg = shifted.a + max(lns - lut_range.y, 0.0) * LOG10;   // Rayleigh-Jeans above the table
        m += -2.5 * (lg - doppler_lookup(lnt).a) + 5.0 * LOG10 * log(dop);
        col = shifted.rgb;
    }
    vec3 eye = rot * rel;
    vec3 dir = eye * inversesqrt(max(dot(eye, eye), 1e-60));
    if (!(-dir.z > MIN_FORWARD) || !(m < mag_limit)) {   // behind the camera, NaN, or below the limit
        nothing();
        return;
    }
    float mu = max(m - mag_shift, -60.0);
    float p = mu <= CORE_KNEE ? CORE_SLOPE_BRIGHT : CORE_SLOPE_FAINT;
    float a = CORE_PEAK * exp2(-0.4 * LOG2_10 * p * (mu - CORE_KNEE));        // core_peak(mu)
    // visibility gate with a smooth fade-in (Celestia): sqrt(A^2 - gate^2)
    float core = min(sqrt(max(a * a - gate * gate, 0.0)), CORE_MAX);
    vec4 clip = proj * vec4(dir, 1.0);
    gl_Position = clip;
    vec2 centre = (clip.xy / clip.w * 0.5 + 0.5) * viewport;  // window coordinates of the star

    float flux = exp2(-0.4 * LOG2_10 * mu);
    float g = glow_gain * flux * (flux / (flux + glow_flux));           // ~flux for bright, ~flux^2 for faint
    float glow = g / (1.0 + g / glow_max);                                // soft clip

    // a resolved disc: rho = angular radius in px; the point PSF hands over to it between
    // DISC_START and DISC_FULL px (weight w), so flying in never jumps
    // on a cube face the PSF's pixels are output pixels: face_scale face pixels at the centre, stretched
    // radially by s_r and tangentially by s_t at the star (the gnomonic projection's scales)
    float s_r = 1.0, s_t = 1.0;
    vec2 e_r = vec2(1.0, 0.0);
    float psf_px_per_rad = px_per_rad;
    if (face_scale > 0.0) {
        vec2 t = dir.xy / -dir.z;
        float t2 = dot(t, t);
        s_t = face_scale * sqrt(1.0 + t2);
        s_r = face_scale * (1.0 + t2);
        if (t2 > 1e-12) e_r = vec2(t.x, -t.y) * inversesqrt(t2);   // gl_PointCoord's y runs down
        psf_px_per_rad = px_per_rad / face_scale;
    }
    float rho = radius_pc > 0.0 ? radius_pc / d * psf_px_per_rad / dop : 0.0;   // solid angle x D^-2
    float disc = 0.0, glare = 0.0;
    if (rho > DISC_START) {
        float w = smoothstep(DISC_START, DISC_FULL, rho);
        float dpk = min(a, DISC_PEAK);
        float glare_amp = min(glow, GLARE_AT_LIMB * (1.0 - LIMB) * dpk);
        disc = dpk * w;
        glare = glare_amp * w;
        // the point PSF morphs geometrically toward the disc's levels, then fades: no cliff
        float k = pow(dpk / a, w);
        a *= k;
        core *= k * (1.0 - w);
        glow = glow > 0.0 ? glow * pow(glare_amp / glow, w) * (1.0 - w) : 0.0;
    } else {
        rho = 0.0;
    }
    // the core falls below the threshold at sigma*sqrt(2 ln(core/threshold)); that exceeds the minimum
    // sprite only when core/threshold > exp(MIN_RADIUS_SIGMAS^2 / 2): skip the log for all fainter stars
    float s = sigma, k = core_k;
    if (a > CORE_SAT) {   // a bright star: the core widens with the log of its peak
        float grow = 1.0 + CORE_GROWTH * log(a / CORE_SAT);
        s *= grow;
        k /= grow * grow;
    }
    float cut = SPRITE_CUT * threshold;   // the sprite ends where the PSF falls below this (photometry)
    float r_core = 0.0;
    if (core > CORE_WIDE * cut) {
        r_core = s * sqrt(2.0 * log(core / cut));
    }
    float big = max(glow, glare);
    float r_glow = 0.0;
    float r0 = glow_radius;
    if (big > cut) {
        r0 *= 1.0 + GLOW_GROWTH * log(1.0 + g / glow_max);   // the glow widens with the log of the flux
        r_glow = r0 * sqrt(pow(big / cut, 2.0 / 3.0) - 1.0);
    }
    if (glow <= threshold) glow = 0.0;    // below half an 8-bit step everywhere: no glow term at all
    if (glare <= threshold) glare = 0.0;
    float r = max(max(r_core, r_glow + rho), MIN_RADIUS_SIGMAS * s);
    if (rho > 0.0) r = max(r, rho + 1.0);
    r = clamp(r, 1.0, max_radius);
    float half_side = r;     // the sprite's half side in pixels of this image
    if (face_scale > 0.0) {
        half_side = min(r * s_r, max_radius);
        r = half_side / s_r;
    }
    // behind the globe (cover): the sprite's corners within the cone (its half side at least this angle wide)
    if (cover.w > 0.0 && acos(clamp(dot(normalize(rel), cover.xyz), -1.0, 1.0)) + 1.5 * half_side / psf_px_per_rad
                         < cover.w) {
        nothing();
        return;
    }
    // in the guard band only sprites that reach into the image are drawn (so its cost stays small)
    if (any(lessThan(centre + half_side, vec2(guard))) || any(greaterThan(centre - half_side, vec2(guard) + inner))) {
        nothing();
        return;
    }
    // saturation: toward the star's own luminance, then max channel 1 again (colour.saturate)
    vec3 c = mix(vec3(dot(col, vec3(0.2126, 0.7152, 0.0722))), col, saturation);
    c = max(c, vec3(0.0));
    v_color = c / max(max(c.r, c.g), max(c.b, 1e-6));
    v_psf = vec4(core, glow, 1.0 / (r0 * r0), r);
    v_disc = vec4(rho, disc, glare, k);
    v_shape = vec4(e_r, 1.0 / s_r, 1.0 / s_t);
    v_centre = centre;
    // a pixel centre within r of the star is within r along each axis: a square of side 2r holds every
    // fragment the PSF keeps (the fragment shader discards the corners beyond r)
    gl_PointSize = 2.0 * half_side + point_pad;
}
