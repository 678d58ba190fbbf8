/*
 * grotto/scene.h - the scene description: plain data, no I/O inside.
 *
 * A gr_scene is what a scene file says (io/ parses one; docs/scene.md lists
 * every key with its unit, range and default), resolved: directions are unit
 * vectors, angles are kept in the units of the file for printing back, paths
 * are as written plus the directory of the scene file they are relative to.
 * It holds no pointers; meshes and environment maps are loaded separately
 * from the paths it names. Coordinates: metres, right-handed, y up, the mean
 * water surface at y = 0.
 */
#ifndef GROTTO_SCENE_H
#define GROTTO_SCENE_H

#include "grotto/core.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GR_PATH_MAX 512 /* bytes, including the terminating NUL */

typedef struct gr_camera_desc {
    gr_vec3 position; /* m */
    gr_vec3 look_at;  /* m, != position */
    gr_vec3 up;       /* not parallel to look_at - position */
    gr_real vfov;     /* degrees, (0, 179]; vertical field of view */
} gr_camera_desc;

typedef struct gr_image_desc {
    int width, height; /* pixels, 1..16384 each */
    gr_real exposure;  /* stops, [-64, 64]; 8-bit output is radiance *
                          2^exposure (unless exposure_auto) */
    int exposure_auto; /* 1: the exposure of each image (of an animation's
                          first frame) is gr_image_auto_exposure's, and
                          exposure is 0 */
    int tone;          /* a gr_tone (grotto/image.h): GR_TONE_CLAMP or
                          GR_TONE_FILMIC, applied after the exposure */
} gr_image_desc;

typedef struct gr_sun_desc {
    /* Unit vector from the scene toward the sun. The file gives either
     * `direction` or `elevation` and `azimuth`; both are kept for printing:
     * direction = (cos e sin a, sin e, -cos e cos a), so azimuth 0 looks
     * down -z and 90 down +x. */
    gr_vec3 direction;
    gr_real elevation, azimuth; /* degrees; derived from direction when
                                   the file gave that (io/scene_file.c) */
    int from_angles;            /* 1 if the file gave elevation/azimuth */
    /* The paper's L^sun: irradiance normal to the beam, per channel, in the
     * scene's radiometric unit (W/m^2 if the sky is in W/(m^2 sr)). A disc
     * sun spreads it evenly over its solid angle. */
    gr_vec3 radiance;
    gr_real angular_radius; /* degrees, [0, 5]; 0 = a delta direction */
} gr_sun_desc;

typedef enum gr_sky_kind {
    GR_SKY_ANALYTIC = 0, /* built-in clear sky (sky/analytic.c) */
    GR_SKY_CONSTANT,     /* one radiance in every direction */
    GR_SKY_ENVMAP        /* an equirectangular PFM or .hdr file */
} gr_sky_kind;

typedef struct gr_sky_desc {
    gr_sky_kind kind;
    gr_vec3 color;            /* constant: radiance per channel, >= 0 */
    gr_real turbidity;        /* analytic: 1.7..10, default 2.5 */
    gr_real intensity;        /* analytic and envmap: scale factor, >= 0 */
    char envmap[GR_PATH_MAX]; /* envmap: path as written in the file */
    int envmap_line;          /* where envmap was set: see gr_scene.source */
} gr_sky_desc;

typedef struct gr_water_desc {
    gr_real ior;          /* [1, 2]; sea water 1.34 */
    gr_vec3 sigma_a;      /* 1/m, >= 0: absorption */
    gr_vec3 sigma_s;      /* 1/m, >= 0: scattering */
    gr_real g;            /* (-1, 1): Henyey-Greenstein asymmetry */
    gr_real depth;        /* m, > 0: the sea floor is the plane y = -depth */
    gr_vec3 floor_albedo; /* [0, 1]: diffuse reflectance f_r * pi */
} gr_water_desc;

typedef enum gr_wave_model {
    GR_WAVES_FLAT = 0, /* a still mirror at y = 0 */
    GR_WAVES_GERSTNER, /* a sum of trochoidal waves (water/gerstner.c) */
    GR_WAVES_SPECTRUM  /* Tessendorf's FFT ocean (water/spectrum.c) */
} gr_wave_model;

typedef enum gr_wave_spectrum {
    GR_SPECTRUM_PHILLIPS = 0, /* Phillips 1958 as in Tessendorf 2001 */
    GR_SPECTRUM_JONSWAP       /* Hasselmann et al. 1973, fetch limited */
} gr_wave_spectrum;

#define GR_GERSTNER_MAX 8 /* components of waves.gerstner */

/* One trochoidal component (docs/scene.md, [waves] gerstner). */
typedef struct gr_gerstner_wave {
    gr_real direction;  /* degrees, [-360, 360]: where it travels, azimuth
                           as the sun's (0 = toward -z, 90 = toward +x) */
    gr_real wavelength; /* m, (0, 10000] */
    gr_real amplitude;  /* m, [0, 100] */
    gr_real steepness;  /* Q, [0, 1]: 0 = a sine, 1 = a cusped trochoid */
    gr_real phase;      /* degrees, [-360, 360] */
} gr_gerstner_wave;

typedef struct gr_waves_desc {
    gr_wave_model model;
    int grid;          /* vertices per side of the surface grid, 2..4096 */
    /* gerstner: n_gerstner components in gerstner[0 ..); the slots past
     * n_gerstner are zero. */
    int n_gerstner;    /* 0..GR_GERSTNER_MAX */
    gr_gerstner_wave gerstner[GR_GERSTNER_MAX];
    /* spectrum */
    gr_wave_spectrum spectrum;
    gr_real wind_speed;     /* m/s, (0, 50]: at 10 m above the sea */
    gr_real wind_direction; /* degrees, [-360, 360]: where the wind blows
                               toward, azimuth as the sun's */
    gr_real fetch;          /* m, [1, 1e7]: JONSWAP only */
    gr_real patch;          /* m, (0, 100000]: side of the periodic patch */
    int resolution;         /* FFT points per side: a power of two, 4..1024 */
    gr_real choppy;         /* lambda, [0, 4]: horizontal displacement scale */
    /* the calm cave (every model): amplitudes are multiplied by calm
     * inside calm_box, by 1 beyond calm_blend metres outside it */
    gr_real calm;        /* [0, 1] */
    gr_real calm_box[4]; /* m: xmin zmin xmax zmax (min <= max) */
    gr_real calm_blend;  /* m, [0, 1000]: width of the smooth transition */
} gr_waves_desc;

typedef struct gr_cave_desc {
    int builtin;           /* 1: the generated Blue-Grotto-like cave */
    int none;              /* 1: no occluder at all (open sea) */
    char obj[GR_PATH_MAX]; /* otherwise: OBJ path as written in the file */
    gr_vec3 albedo;        /* [0, 1]: diffuse reflectance of the rock */
    /* >= 0: a stand-in for the light the water sends up into the cave,
     * which first light does not compute (the transmission of issue 6
     * will): irradiance on rock facing straight down from a uniform
     * glowing plane below, ambient * (1 - n.y) / 2 for normal n; 0 shows
     * direct light only. */
    gr_vec3 ambient;
    int obj_line; /* where cave.mesh was set: see gr_scene.source */
} gr_cave_desc;

typedef enum gr_method {
    GR_METHOD_FIRST_LIGHT = 0, /* occluded reflection, plain rock (issue 2) */
    GR_METHOD_FAST,            /* the paper: SH-precomputed transmission */
    GR_METHOD_REFERENCE        /* the same equations by brute force */
} gr_method;

/* Largest render.samples: S x S = 256 sub-pixel samples a pixel. */
#define GR_SAMPLES_MAX 16

typedef struct gr_render_desc {
    gr_method method;
    int threads;          /* 0 = all cores; 1..256 */
    uint32_t seed;        /* any 32-bit value */
    int floor_grid[2];    /* N: floor points along x and z, 2..1024 */
    int volume_grid[3];   /* K: volume points along x, z and depth, 2..1024 */
    int rays;             /* M: rays per precomputed point, 1..1048576 */
    int ms_grid[3];       /* multiple scattering (fast path): nodes along x,
                             z and depth over the volume grid's extent,
                             2..256 */
    int ms_orders;        /* orders of scattering gathered on it, 1..64 */
    int ms_steps;         /* samples of that grid along the refracted view
                             ray (the frame), 1..4096 */
    gr_real transmission_tol; /* 0..1: a pixel between two neighbours whose
                             transmitted parts agree within this fraction
                             takes their mean (0: every pixel marches) */
    int sh_bands;         /* SH bands L (L^2 coefficients), 1..8 */
    int steps;            /* samples along the refracted view ray, 1..4096 */
    int spp;              /* reference: samples per integral, 1..1048576 */
    int samples;          /* S: S x S sub-pixel samples per pixel, box
                             filtered, 1..GR_SAMPLES_MAX */
    int extent_auto;      /* 1: the grids' extent from the mesh */
    gr_real extent[4];    /* m: xmin zmin xmax zmax of the floor and
                             volume grids (min < max), unless extent_auto */
    int paper_interface;  /* 1: the paper's eq. 6 and 10 (no n^2, no beam
                             narrowing); 0: the physical form */
    int above_water_only; /* 1: the paper's occlusion test (above the
                             water only); 0: the underwater path too */
    int black_reflection; /* 1: an occluded reflection is black (the
                             paper); 0: it shows the rock's radiance */
    int multiple;         /* render.scattering: 1 multiple (light that
                             scatters any number of times, bounces off the
                             floor and reflects at the underside of the
                             surface: the glow), 0 single (the paper's) */
    int scatter_triple;   /* 1: the sky's scattering by the paper's SH
                             triple product (eq. 11, 14); 0: by a table of
                             the sky times the exact phase function per
                             view direction (docs/transport.md) */
    int sun_map;          /* 1 (render.sun_visibility = map, the default):
                             the sun's visibility along the view ray from
                             a map on the water plane built once per sun
                             (docs/transport.md) */
    int sun_grid;         /* 1: the sun's visibility in the water from a
                             grid (the volume grid's points); 0: traced
                             at every sample */
    int linear_reads;     /* render.interpolation: 1 linear (the fields'
                             plain weights across walls too), 0 walls
                             (the default: a point reads the corners of
                             its cell that it sees, docs/transport.md) */
} gr_render_desc;

typedef struct gr_scene {
    gr_camera_desc camera;
    gr_image_desc image;
    gr_sun_desc sun;
    gr_sky_desc sky;
    gr_water_desc water;
    gr_waves_desc waves;
    gr_cave_desc cave;
    gr_render_desc render;
    /* Directory that relative paths in this scene are resolved against
     * (the scene file's directory, with a trailing '/'; "" for the
     * built-in scene and the current directory). */
    char base_dir[GR_PATH_MAX];
    /* The scene file named in messages: gr_scene_parse sets it to its
     * name ("" for the built-in scene). cave.obj_line and sky.envmap_line
     * say where those paths were set, so a missing file can be blamed on
     * its line: > 0 is a line of source, 0 the default (never set), -1 a
     * gr_scene_set override. Bookkeeping only: gr_scene_format does not
     * print these. */
    char source[GR_PATH_MAX];
} gr_scene;

/* Fills *s with the built-in Blue-Grotto scene: every default of
 * docs/scene.md. Cannot fail. */
GR_API void gr_scene_default(gr_scene *s);

/* Copies the string src into dst[0 .. GR_PATH_MAX), truncated to
 * GR_PATH_MAX - 1 bytes, and NUL-pads the rest, so that two scenes with
 * the same paths compare equal with memcmp. */
GR_API void gr_scene_copy_path(char *dst, const char *src);

/* The sun direction (unit, toward the sun) for an elevation and azimuth in
 * degrees, with the convention of gr_sun_desc. */
GR_API gr_vec3 gr_sun_direction_from_angles(gr_real elevation_deg, gr_real azimuth_deg);

/* Checks the cross-field rules a single key cannot: look_at != position,
 * up not parallel to the view direction, sun direction not zero. Returns
 * GR_OK or GR_EINVAL with a message naming the keys. */
GR_API gr_status gr_scene_validate(const gr_scene *s, gr_error *err);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_SCENE_H */
