#version 330 core
// One star -> one point sprite. Everything per star happens here, on the GPU (design §6):
// camera-relative position from a double-precision camera carried as a float32 high/low split,
// apparent magnitude from distance, linear flux, and the sprite radius the PSF needs.

in vec3 pos_hi;      // finite star: float32(p); at infinity: the unit direction
in vec3 pos_lo;      // finite star: float32(p - pos_hi); at infinity: 0
in float mag;        // finite star: absolute magnitude M_V; at infinity: apparent magnitude m
in vec3 color;       // linear RGB, max channel 1
in float infinite;   // 1.0 at infinity, 0.0 finite

uniform mat3 rot;          // A: world -> camera (design §1), rotation part of the view only
uniform vec3 cam_hi;       // float32(camera position)
uniform vec3 cam_lo;       // float32(camera position - cam_hi)
uniform mat4 proj;         // perspective for unit directions (spacesim.projection)
uniform vec2 viewport;     // size of the guard-banded HDR buffer in pixels
uniform float guard;       // width of the guard band (px): the image proper is [guard, guard + inner]
uniform vec2 inner;        // the image's own size in pixels
uniform float exposure;    // flux scale: E = exposure * 10^(-0.4 m)
uniform float sigma;       // core Gaussian sigma in px: the fixed minimum footprint
uniform float glow_gain;   // glow amplitude per unit flux
uniform float glow_max;    // soft-clip ceiling of the glow amplitude
uniform float glow_flux;   // flux below which the glow fades out quadratically (glow for bright stars only)
uniform float glow_radius; // core radius r0 of the glow profile (1 + (r/r0)^2)^-1.5, px
uniform float threshold;   // half an 8-bit step in linear light: below this nothing shows
uniform float max_radius;  // largest sprite radius in px
uniform float min_distance;// pc: a finite star never gets closer than this
uniform float gate;        // visibility gate (core peak of a star at the limiting magnitude)

flat out vec3 v_color;     // linear RGB of the star
flat out float v_core;     // peak of the core Gaussian
flat out float v_glow;     // soft-clipped glow amplitude (0: none)
flat out float v_radius;   // sprite radius in px (where the PSF falls below threshold)

const float LOG10 = 0.4342944819;
const float MIN_FORWARD = 1e-6;
const float MIN_RADIUS_SIGMAS = 2.5;  // the smallest sprite: the core Gaussian is invisible beyond it
const float CORE_WIDE = 22.7598950; // exp(MIN_RADIUS_SIGMAS^2 / 2)

void main() {
    vec3 rel;
    float m = mag;
    if (infinite > 0.5) {
        rel = pos_hi;
    } else {
        // (hi - hi) is exact for nearby values (Sterbenz), (lo - lo) keeps the rest: no float32 jitter
        rel = (pos_hi - cam_hi) + (pos_lo - cam_lo);
        float d = max(length(rel), min_distance);
        m = mag + 5.0 * LOG10 * log(d) - 5.0;
    }
    vec3 eye = rot * rel;
    vec3 dir = eye * inversesqrt(max(dot(eye, eye), 1e-60));
    float flux = exposure * exp2(-0.4 * 3.3219280949 * max(m, -40.0));   // 10^(-0.4 m)
    float core = flux / (6.2831853 * sigma * sigma);                      // peak of a unit-flux Gaussian
    // visibility gate with a smooth fade-in (Celestia): sqrt(peak^2 - gate^2), same factor on the glow
    float gated = sqrt(max(core * core - gate * gate, 0.0));
    if (!(-dir.z > MIN_FORWARD) || !(gated > 0.0)) {   // behind the camera, NaN, or below the gate
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);         // outside the clip volume: nothing drawn
        gl_PointSize = 1.0;
        v_color = vec3(0.0); v_core = 0.0; v_glow = 0.0; v_radius = 0.0;
        return;
    }
    flux *= gated / core;
    core = gated;
    vec4 clip = proj * vec4(dir, 1.0);
    gl_Position = clip;
    vec2 centre = (clip.xy / clip.w * 0.5 + 0.5) * viewport;  // window coordinates of the star

    float g = glow_gain * flux * (flux / (flux + glow_flux));           // ~flux for bright, ~flux^2 for faint
    float glow = g / (1.0 + g / glow_max);                                // soft clip
    // the core falls below the threshold at sigma*sqrt(2 ln(core/threshold)); that exceeds the minimum
    // sprite only when core/threshold > exp(MIN_RADIUS_SIGMAS^2 / 2): skip the log for all fainter stars
    float r_core = 0.0;
    if (core > CORE_WIDE * threshold) {
        r_core = sigma * sqrt(2.0 * log(core / threshold));
    }
    float r_glow = 0.0;
    if (glow > threshold) {
        r_glow = glow_radius * sqrt(pow(glow / threshold, 2.0 / 3.0) - 1.0);
    } else {
        glow = 0.0;  // below half an 8-bit step everywhere: no glow term at all
    }
    float r = clamp(max(max(r_core, r_glow), MIN_RADIUS_SIGMAS * sigma), 1.0, max_radius);
    // in the guard band only sprites that reach into the image are drawn (so its cost stays small)
    if (any(lessThan(centre + r, vec2(guard))) || any(greaterThan(centre - r, vec2(guard) + inner))) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        gl_PointSize = 1.0;
        v_color = vec3(0.0); v_core = 0.0; v_glow = 0.0; v_radius = 0.0;
        return;
    }
    v_radius = r;
    v_color = color;
    v_core = min(core, 60000.0);
    v_glow = glow;
    // a pixel centre within r of the star is within r along each axis: a square of side 2r holds every
    // fragment the PSF keeps (the fragment shader discards the corners beyond r)
    gl_PointSize = 2.0 * r;
}
