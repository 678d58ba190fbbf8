/*
 * grotto/shade.h - per-pixel radiance.
 *
 * gr_shader shades every method: what a camera ray (or a G-buffer sample
 * of the rasterizer) sees. Water shows L_v = R L_R + T L_T (eq. 1): exact
 * unpolarised Fresnel R, L_R the sky and the sun disc along the mirror
 * direction or, when an occlusion ray toward it hits the cave, the rock's
 * radiance there; T L_T the transmitted light of the transport set with
 * gr_shader_set_transport (the fast path or the reference; none with
 * render.method = first_light, the reflection only). Rock is diffuse, lit
 * by the sun (with a shadow ray), by the sky through a per-vertex sky
 * visibility precomputed with a fixed set of rays, and under the water by
 * the transport's light.
 *
 * Pixels are areas: with render.samples = S each pixel is the mean of S x S
 * samples at the centres of its S x S sub-cells (a box filter, no jitter),
 * taken as pixels of an image S times as wide and as tall: the image is
 * then that larger image averaged in S x S blocks, to float rounding of the
 * sum (the samples of pixel (x, y) are the larger image's pixels
 * (S x + a, S y + b), with the same camera rays and the same random keys).
 *
 * Memory: the caller owns every array; gr_shader holds pointers.
 * Threads: gr_shader_render_rows is read-only on the context and writes only
 * its own rows, so rows may be rendered concurrently; the result does not
 * depend on how rows are split between threads.
 */
#ifndef GROTTO_SHADE_H
#define GROTTO_SHADE_H

#include "grotto/core.h"
#include "grotto/geom.h"
#include "grotto/image.h"
#include "grotto/raster.h"
#include "grotto/scene.h"
#include "grotto/sky.h"
#include "grotto/transport.h"
#include "grotto/water.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What an image shows (--aov): the full radiance, or one part of it
 * (gr_tr_parts), or 1 where the pixel sees water. */
typedef enum gr_aov {
    GR_AOV_BEAUTY = 0,
    GR_AOV_REFLECTION,
    GR_AOV_TRANSMISSION, /* the four parts below plus rock under the water */
    GR_AOV_FLOOR_SUN,
    GR_AOV_FLOOR_SKY,
    GR_AOV_SCATTER_SUN,
    GR_AOV_SCATTER_SKY,
    GR_AOV_ROCK,         /* rock seen directly (not through the water) */
    GR_AOV_WATER_MASK,
    GR_AOV_TRANS_SUN,    /* floor-sun + scatter-sun (the paper's fig. 9, left) */
    GR_AOV_TRANS_SKY,    /* floor-sky + scatter-sky (fig. 9, right) */
    GR_AOV_MULTIPLE,     /* the light of two or more interactions (the glow) */
    GR_AOV_COUNT
} gr_aov;

/* The --aov name of a (e.g. "scatter-sun"); NULL out of range. */
GR_API const char *gr_aov_name(gr_aov a);
/* The AOV of a name, or -1. */
GR_API int gr_aov_from_name(const char *name);

/* Rays per vertex of the sky-visibility precompute; the water's light on
 * the rock above it takes g x g rays, g = sqrt(render.rays / 12) clamped to
 * [4, GR_SHADER_WATER_GRID] (256 at the paper's M = 3072: the bright water
 * near an entrance is a small source; 16 for the tests' small M). */
#define GR_SHADER_SKYVIS_RAYS 64
#define GR_SHADER_WATER_GRID 16

typedef struct gr_shader {
    const gr_scene *scene;
    const gr_mesh *mesh;   /* may have 0 triangles (open sea) */
    const gr_bvh *bvh;     /* over mesh; NULL: the exhaustive loops (the
                            * test oracle; same results, much slower) */
    const gr_sky *sky;
    gr_sun sun;
    gr_camera cam;         /* the image's camera: width x height */
    int samples;           /* S, from render.samples: S x S samples a pixel */
    gr_camera sub;         /* the camera of the sample grid, S width x
                            * S height: sample (a, b) of pixel (x, y) is its
                            * pixel (S x + a, S y + b); equal to cam at S = 1 */
    const gr_waves *waves; /* NULL, or a flat model: a still mirror; else
                            * reflection uses the wavy normal of
                            * gr_waves_sample (set by gr_shader_set_waves) */
    gr_vec3 *normals;      /* n_verts, caller-owned, filled by prepare */
    /* n_verts * 6: sky irradiance (RGB) at each vertex on the side its
     * normal points to, then on the other side; double-sided, because an
     * OBJ's winding may face either way. */
    gr_real *skyvis;
    /* NULL, or n_verts * 6 like skyvis: the light the water sends up onto
     * each vertex above it, both sides (gr_shader_prepare_water_range);
     * caller-owned, set by gr_shader_set_water_light. */
    gr_real *waterlight;
    /* The paper's transmission (set by gr_shader_set_transport; NULL: none,
     * reflection only) and how to evaluate it. */
    const gr_transport *tr;
    int reference; /* 1: brute force (gr_transport_reference) */
    int spp;       /* samples per integral of the reference */
    gr_aov aov;    /* what the image shows */
} gr_shader;

/* Sets up the context for an image of width x height, with
 * scene->render.samples samples a side per pixel. bvh, if not NULL,
 * must have been built over mesh. normals and skyvis
 * point at n_verts and 6 * n_verts elements the caller owns. Does not yet
 * run the precompute. GR_OK, GR_EINVAL (bad camera, render.samples outside
 * [1, GR_SAMPLES_MAX]) or GR_ERANGE (S width or S height beyond an int). */
GR_API gr_status gr_shader_init(gr_shader *fl, const gr_scene *scene, const gr_mesh *mesh,
                            const gr_bvh *bvh, const gr_sky *sky, int width, int height,
                            gr_vec3 *normals, gr_real *skyvis, gr_error *err);

/* Precomputes the sky irradiance of vertices [v0, v1). Independent per
 * vertex: may be called concurrently on disjoint ranges. */
GR_API void gr_shader_prepare_range(gr_shader *fl, uint32_t v0, uint32_t v1);

/* The light the water sends up onto the rock above it (docs/transport.md,
 * The water's light on the walls): with a transport set, each vertex above
 * the water gets, on both sides, the irradiance of the water surface it
 * sees, R L_R + T L_T along each of its cosine-distributed rays that reaches
 * the water unoccluded, with the rock it shows (in the reflection, and
 * below the water) lit as gr_shader_prepare_range left it: one bounce.
 * waterlight: n_verts * 6 values the caller owns (NULL: none, the rock
 * above the water sees no light from it). Then gr_shader_prepare_water_range
 * over every vertex, after gr_shader_prepare_range is done for all of them;
 * independent per vertex (it reads skyvis only). */
GR_API void gr_shader_set_water_light(gr_shader *fl, gr_real *waterlight);
GR_API void gr_shader_prepare_water_range(gr_shader *fl, uint32_t v0, uint32_t v1);

/* Adds the transmitted light of tr (which must outlive the context and
 * have its fields precomputed or loaded, and its sky set) to the water,
 * and light under the water to the rock: fast (reference 0) or by brute
 * force with spp samples per integral. Call before gr_shader_prepare_range.
 * tr NULL: reflection only again. */
GR_API void gr_shader_set_transport(gr_shader *fl, const gr_transport *tr, int reference,
                                int spp);

/* Renders rows [y0, y1) into img (width and height as given to init):
 * each pixel the mean of its S x S camera rays through the sample grid's
 * pixel centres (one ray through the pixel's centre at S = 1), summed in
 * row-major order (sub-row b outer, sub-column a inner) and divided by
 * S * S, in linear radiance of the AOV chosen. */
GR_API void gr_shader_render_rows(const gr_shader *fl, int y0, int y1, gr_image *img);

/* Lets reflection use the wavy normal of waves (at the time of its last
 * gr_waves_update) where a view ray meets the mean surface y = 0; NULL
 * restores the still mirror. Transmission (a later issue) keeps the flat
 * surface, as in the paper. waves must outlive the context. */
GR_API void gr_shader_set_waves(gr_shader *fl, const gr_waves *waves);

/* Shades the band gb holds, from what the rasterizer saw at each sample:
 * GR_GB_ROCK samples (triangle id = cave triangle index) as rock,
 * GR_GB_WATER samples (the surface grid: world position and interpolated
 * wavy normal) as water, and the rest along the camera ray as
 * gr_shader_radiance does (the sea beyond the grid, the sky). gb is drawn with
 * the sample grid's camera (fl->sub: S width columns, and rows gb->y0 ..
 * gb->y1 of its S height rows); the pixels of img whose S sample rows all
 * lie in the band get the mean of their S x S samples, in the order of
 * gr_shader_render_rows, so bands should start and end on multiples of S. At
 * S = 1 the band's rows are img's rows. */
GR_API void gr_shader_shade_gbuffer(const gr_shader *fl, const gr_gbuffer *gb, gr_image *img);

/* gr_shader_render_rows and gr_shader_shade_gbuffer into part of an image: rows
 * holds the image's rows y_first .. y_first + rows->height - 1 (its width
 * the image's), and only those are written (a band of a frame that is
 * never whole in memory). The same values as into the whole image. */
GR_API void gr_shader_render_rows_into(const gr_shader *fl, int y0, int y1, gr_image *rows,
                                   int y_first);
GR_API void gr_shader_shade_gbuffer_into(const gr_shader *fl, const gr_gbuffer *gb,
                                     gr_image *rows, int y_first);

/* Bytes of the scratch the two calls below need for an image width
 * pixels wide (two rows of transmitted parts; aligned as for floats). */
GR_API size_t gr_shader_blocks_size(int width);

/* gr_shader_shade_gbuffer_into where render.transmission_tol > 0 (the
 * fast transport, S = 1): in the band's rows, a pixel between two
 * neighbours whose transmitted parts agree within tol takes their mean
 * instead of marching its own ray (shader.c says the rule; its bits depend
 * only on the band, so bands must be the same for any thread count).
 * keep: gr_shader_blocks_size(rows->width) bytes of the caller's. With tol
 * 0, S > 1, the reference or keep NULL: gr_shader_shade_gbuffer_into. */
GR_API void gr_shader_shade_gbuffer_blocks(const gr_shader *fl, const gr_gbuffer *gb,
                                           gr_image *rows, int y_first, void *keep);
/* gr_shader_render_rows_into with the same rule over rows [y0, y1) (the
 * ray-cast path; the same bits as the G-buffer's where the two primaries
 * agree pixel by pixel, as on a flat sea). */
GR_API void gr_shader_render_rows_blocks(const gr_shader *fl, int y0, int y1, gr_image *rows,
                                         int y_first, void *keep);

/* Everything one pixel shows, in parts (what the AOVs pick from). */
typedef struct gr_shader_pixel {
    gr_tr_parts w; /* water: R L_R and the transmitted parts (zero if none) */
    gr_vec3 rock;  /* rock seen directly */
    gr_vec3 other; /* sky and sun seen directly */
    int water;     /* 1 if the pixel sees the water */
    uint32_t sig;  /* gr_transport_sun_signature of its view (fast path, with
                      render.transmission_tol; else 0) */
} gr_shader_pixel;

/* The parts of pixel (x, y) along the camera ray through its centre (the
 * ray-cast path, as gr_shader_render_rows at S = 1; one ray whatever
 * render.samples; for measurements). */
GR_API void gr_shader_pixel_parts(const gr_shader *fl, int x, int y, gr_shader_pixel *out);

/* The parts of rows [y0, y1) along camera rays, as gr_shader_pixel_parts,
 * with the rule of gr_shader_shade_gbuffer_blocks over those rows, into
 * out[(y - y0) * width + x] (for measurements: pass the frame's bands). */
GR_API void gr_shader_parts_rows(const gr_shader *fl, int y0, int y1, gr_shader_pixel *out,
                                 void *keep);

/* Radiance along one camera ray (for tests and probes). */
GR_API gr_vec3 gr_shader_radiance(const gr_shader *fl, const gr_ray *ray);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_SHADE_H */
