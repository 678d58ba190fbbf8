/*
 * scene.c - the built-in scene (every default of docs/scene.md), the sun
 * direction convention, and the cross-field checks of a gr_scene.
 *
 * Pure computation (compiled freestanding): no libc, only grotto headers.
 * gr_scene_default is the ONE place the defaults live; demos/blue-grotto.ini
 * writes the same numbers out and tests/io/test_scene.c checks that parsing
 * it gives this struct bit for bit, so a retuned number here must be
 * retuned there (and in the tables of docs/scene.md) too.
 *
 * Invariant: after gr_scene_default every byte of the struct is defined
 * (zeroed first, strings NUL-padded), so two default scenes compare equal
 * with memcmp and the parser's round trip can be checked bit for bit.
 */
#include "grotto/scene.h"
#include "grotto/image.h"
#include "grotto/optics.h"

/* Degrees to radians in float: GR_PIF / 180 without a double constant. */
#define DEG2RAD (GR_PIF / 180.0f)

void gr_scene_copy_path(char *dst, const char *src)
{
    /* Copies src and NUL-pads the rest of the buffer (see the invariant). */
    size_t i = 0;
    for (; i + 1 < GR_PATH_MAX && src[i] != '\0'; i++) {
        dst[i] = src[i];
    }
    for (; i < GR_PATH_MAX; i++) {
        dst[i] = '\0';
    }
}

gr_vec3 gr_sun_direction_from_angles(gr_real elevation_deg, gr_real azimuth_deg)
{
    /* direction = (cos e sin a, sin e, -cos e cos a): azimuth 0 looks down
     * -z (into the cave), 90 down +x, 180 down +z (out to the open sea). */
    gr_real e = elevation_deg * DEG2RAD;
    gr_real a = azimuth_deg * DEG2RAD;
    gr_real ce = gr_cosf(e);
    return gr_v3(ce * gr_sinf(a), gr_sinf(e), -(ce * gr_cosf(a)));
}

void gr_scene_default(gr_scene *s)
{
    /* Zero every byte first (padding and string tails included). */
    unsigned char *p = (unsigned char *)s;
    size_t i = 0;
    for (i = 0; i < sizeof *s; i++) {
        p[i] = 0;
    }

    /* ==== THE DEFAULTS: the built-in Blue-Grotto-like scene ============
     * Metres, right-handed, y up, the still water surface at y = 0. The
     * cave runs along -z from its entrance wall at z = 0; outside (the open
     * sea) is z > 0. Keep docs/scene.md and demos/blue-grotto.ini in step. */

    /* [camera]: inside the cave, 22 m back from the entrance, looking at
     * the bright opening just above the water line. */
    s->camera.position = gr_v3(5.0f, 1.2f, -24.0f);
    s->camera.look_at = gr_v3(0.0f, 2.5f, 0.0f);
    s->camera.up = gr_v3(0.0f, 1.0f, 0.0f);
    s->camera.vfov = 65.0f; /* degrees */

    /* [image] */
    s->image.width = 640;
    s->image.height = 480;
    s->image.exposure = 0.0f;  /* unused while exposure_auto */
    s->image.exposure_auto = 1; /* each picture exposed from its own radiance */
    s->image.tone = GR_TONE_CLAMP;

    /* [sun]: azimuth 180 gives the direction a +z component, so the sun
     * stands over the open sea in front of the cliff and lights the water
     * outside the entrance, which is what lights the grotto. */
    s->sun.elevation = 55.0f;
    s->sun.azimuth = 180.0f;
    s->sun.from_angles = 1;
    s->sun.direction = gr_sun_direction_from_angles(s->sun.elevation, s->sun.azimuth);
    s->sun.radiance = gr_v3(20.0f, 19.0f, 17.5f); /* L^sun, irradiance normal to the beam */
    s->sun.angular_radius = 0.265f;               /* degrees: the real sun's disc */

    /* [sky] */
    s->sky.kind = GR_SKY_ANALYTIC;
    s->sky.color = gr_v3(0.5f, 0.6f, 0.8f); /* used by model = constant only */
    s->sky.turbidity = 2.5f;
    s->sky.intensity = 1.0f;
    gr_scene_copy_path(s->sky.envmap, "");
    s->sky.envmap_line = 0;

    /* [water]: sigma_a is pure water (Pope & Fry 1997), read at 650, 550
     * and 450 nm for R, G, B: 0.340, 0.0565, 0.00922 1/m. Red dies within
     * a few metres, blue travels far: the grotto's blue. (A later issue
     * re-enters spectral presets properly.) sigma_s is a clear-sea guess
     * with a slight blue bias; g = 0.9 is the usual strongly forward
     * peaked sea-water phase function. */
    s->water.ior = 1.34f;
    {
        /* Jerlov oceanic type IB (docs/optics.md): clear open-sea water,
         * as at Capri. */
        gr_water_optics w;
        (void)gr_water_preset("jerlov-IB", &w, NULL);
        s->water.sigma_a = w.sigma_a;
        s->water.sigma_s = w.sigma_s;
        s->water.g = w.g;
    }
    s->water.depth = 16.0f; /* m: floor at y = -16 */
    s->water.floor_albedo = gr_v3(0.6f, 0.55f, 0.45f); /* pale sand */

    /* [waves]: flat by default (the golden images); the other models'
     * parameters are ready for `model = gerstner` or `spectrum`: a gentle
     * swell running into the cave (azimuth 0 = toward -z), a 6 m/s breeze
     * over 20 km of fetch, and the cave's water at 20% of the open sea's
     * amplitude inside the built-in cave's footprint (x in [-14, 14],
     * z in [-57, 0]), rising to full over 2.5 m past the entrance. */
    s->waves.model = GR_WAVES_FLAT;
    s->waves.grid = 256; /* the paper's 256 x 256 vertices */
    s->waves.n_gerstner = 3;
    s->waves.gerstner[0].direction = 0.0f;
    s->waves.gerstner[0].wavelength = 7.0f;
    s->waves.gerstner[0].amplitude = 0.06f;
    s->waves.gerstner[0].steepness = 0.6f;
    s->waves.gerstner[0].phase = 0.0f;
    s->waves.gerstner[1].direction = 25.0f;
    s->waves.gerstner[1].wavelength = 4.0f;
    s->waves.gerstner[1].amplitude = 0.03f;
    s->waves.gerstner[1].steepness = 0.6f;
    s->waves.gerstner[1].phase = 50.0f;
    s->waves.gerstner[2].direction = -30.0f;
    s->waves.gerstner[2].wavelength = 2.5f;
    s->waves.gerstner[2].amplitude = 0.015f;
    s->waves.gerstner[2].steepness = 0.5f;
    s->waves.gerstner[2].phase = 130.0f;
    s->waves.spectrum = GR_SPECTRUM_JONSWAP;
    s->waves.wind_speed = 6.0f;     /* m/s */
    s->waves.wind_direction = 0.0f; /* degrees: blowing toward -z */
    s->waves.fetch = 20000.0f;      /* m */
    s->waves.patch = 64.0f;         /* m */
    s->waves.resolution = 128;
    s->waves.choppy = 1.0f;
    s->waves.calm = 0.2f;
    s->waves.calm_box[0] = -14.0f;
    s->waves.calm_box[1] = -57.0f;
    s->waves.calm_box[2] = 14.0f;
    s->waves.calm_box[3] = 0.0f;
    s->waves.calm_blend = 2.5f; /* m */

    /* [cave] */
    s->cave.builtin = 1;
    s->cave.none = 0;
    gr_scene_copy_path(s->cave.obj, "");
    s->cave.obj_line = 0;
    s->cave.albedo = gr_v3(0.3f, 0.27f, 0.24f);   /* limestone in shadow */
    s->cave.ambient = gr_v3(0.0f, 0.0f, 0.0f); /* an artistic extra: the glow is modelled */

    /* [render]: the precompute sizes are the paper's: N = 32 x 32 floor
     * points, K = 32 x 32 x 8 volume points, M = 3072 rays per point,
     * 4 SH bands (16 coefficients), 32 steps along each view ray. */
    s->render.method = GR_METHOD_FAST;
    s->render.threads = 0; /* all cores */
    s->render.seed = 1u;
    s->render.floor_grid[0] = 32;
    s->render.floor_grid[1] = 32;
    s->render.volume_grid[0] = 32;
    s->render.volume_grid[1] = 32;
    s->render.volume_grid[2] = 8;
    s->render.rays = 3072;
    s->render.ms_grid[0] = 16;
    s->render.ms_grid[1] = 40;
    s->render.ms_grid[2] = 10;
    s->render.ms_orders = 6;
    s->render.ms_steps = 16;
    s->render.transmission_tol = 0.1f;
    s->render.sh_bands = 4;
    s->render.steps = 32;
    s->render.spp = 64;
    s->render.samples = 1; /* one sample per pixel, at its centre */
    s->render.extent_auto = 1;
    s->render.extent[0] = -16.0f;
    s->render.extent[1] = -16.0f;
    s->render.extent[2] = 16.0f;
    s->render.extent[3] = 16.0f;
    s->render.paper_interface = 0;
    s->render.above_water_only = 0;
    s->render.black_reflection = 0;
    s->render.sun_grid = 0;
    s->render.sun_map = 1;
    s->render.scatter_triple = 0;
    s->render.linear_reads = 0;
    s->render.multiple = 1; /* the glow: every order of scattering */

    /* ==== end of the defaults =========================================== */

    gr_scene_copy_path(s->base_dir, "");
    gr_scene_copy_path(s->source, "");
}

/* |a x b|^2 / (|a|^2 |b|^2) = sin^2 of the angle between a and b. */
static gr_real sin2_between(gr_vec3 a, gr_vec3 b)
{
    gr_vec3 c = gr_v3_cross(a, b);
    gr_real d = gr_v3_dot(a, a) * gr_v3_dot(b, b);
    if (!(d > 0.0f)) {
        return 0.0f;
    }
    return gr_v3_dot(c, c) / d;
}

gr_status gr_scene_validate(const gr_scene *s, gr_error *err)
{
    gr_vec3 view;
    if (s == NULL) {
        return gr_error_set(err, GR_EINVAL, "no scene");
    }
    /* Every method sees the water from above: under the surface the
     * camera would look at the sea's underside as if it were its top (a
     * wrong picture, not an approximation), so it is refused. */
    if (!(s->camera.position.y > 0.0f)) {
        return gr_error_set(err, GR_EINVAL,
                            "camera.position is not above the water (its y must be > 0): "
                            "grotto renders the sea from above its surface");
    }
    view = gr_v3_sub(s->camera.look_at, s->camera.position);
    /* 1e-12 m^2: a view direction shorter than a micrometre cannot be
     * normalised reliably in float. */
    if (!(gr_v3_dot(view, view) > 1e-12f)) {
        return gr_error_set(err, GR_EINVAL,
                            "camera.look_at equals camera.position: the camera looks nowhere");
    }
    /* sin^2 < 1e-8: closer than 1e-4 rad to parallel leaves no usable
     * right vector (a zero up fails here too). */
    if (!(sin2_between(view, s->camera.up) >= 1e-8f)) {
        return gr_error_set(err, GR_EINVAL,
                            "camera.up is zero or parallel to the view direction "
                            "(camera.look_at - camera.position)");
    }
    if (!(gr_v3_dot(s->sun.direction, s->sun.direction) > 1e-12f)) {
        return gr_error_set(err, GR_EINVAL, "sun.direction is the zero vector");
    }
    if (s->sky.kind == GR_SKY_ENVMAP && s->sky.envmap[0] == '\0') {
        return gr_error_set(err, GR_EINVAL,
                            "sky.model = envmap needs sky.envmap (a PFM or .hdr file)");
    }
    if (s->cave.builtin && s->cave.none) {
        return gr_error_set(err, GR_EINVAL, "cave.mesh: builtin and none both set");
    }
    if (!s->cave.builtin && !s->cave.none && s->cave.obj[0] == '\0') {
        return gr_error_set(err, GR_EINVAL, "cave.mesh: empty path (use builtin or none)");
    }
    gr_error_clear(err);
    return GR_OK;
}
