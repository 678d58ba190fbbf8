/*
 * grotto/raster.h - the pinhole camera (shared by ray casting and
 * rasterization) and the scanline triangle rasterizer that fills a G-buffer
 * a band of rows at a time (docs/raster.md).
 *
 * Pixel (i, j), i the column from the left and j the row from the top, has
 * its centre at (i + 0.5, j + 0.5); a camera ray passes through that centre,
 * and the rasterizer samples coverage, depth and attributes exactly there.
 *
 * Memory: nothing here allocates. Transformed vertices and the G-buffer live
 * in arrays the caller sized (gr_gbuffer_size).
 * Threads: gr_raster_band is a pure function of (frame, meshes, band); bands
 * may be rendered concurrently into separate G-buffers, and any split of the
 * image into bands gives the same bytes. gr_raster_bin (optional, once per
 * frame) lets gr_raster_band_binned draw a band from its own triangles only,
 * with the same bytes.
 */
#ifndef GROTTO_RASTER_H
#define GROTTO_RASTER_H

#include "grotto/core.h"
#include "grotto/geom.h"
#include "grotto/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gr_camera {
    gr_vec3 pos;          /* m */
    gr_vec3 fwd, right, up; /* orthonormal, right-handed: right = fwd x up */
    gr_real tan_half_h;   /* tan(vfov / 2) */
    gr_real aspect;       /* width / height */
    int width, height;    /* pixels */
} gr_camera;

/* Sets up *cam. GR_OK, or GR_EINVAL when look_at == position, up is
 * parallel to the view direction, vfov is outside (0, 179] or a size < 1. */
GR_API gr_status gr_camera_init(gr_camera *cam, const gr_camera_desc *desc, int width, int height,
                                gr_error *err);

/* The ray through image point (px, py) in pixels (the centre of pixel
 * (i, j) is (i + 0.5, j + 0.5)): origin at the camera, unit direction,
 * [0, +inf). */
GR_API gr_ray gr_camera_ray(const gr_camera *cam, gr_real px, gr_real py);

/* ---- the scanline rasterizer (raster/raster.c, docs/raster.md) ---------- */

/* What a G-buffer pixel shows (gr_gbuffer.what; gr_raster_mesh.what). */
#define GR_GB_NONE 0  /* nothing: sky or beyond every mesh */
#define GR_GB_WATER 1 /* the water surface grid */
#define GR_GB_ROCK 2  /* the cave */

/* gr_gbuffer.flags bits. */
#define GR_GB_BACK 1u /* the camera sees the triangle's back: its winding is
                       * clockwise from the camera, so the winding (and any
                       * normal built from it, as gr_mesh_vertex_normals does)
                       * points away from the camera. Flip it to face the
                       * camera. */

/* gr_gbuffer.id of a pixel that shows nothing. */
#define GR_GB_NO_ID 0xffffffffu

/* Limits (docs/raster.md, "Fixed point"): images up to 16384 pixels a side
 * (as gr_image_desc); 8 bits of subpixel precision; a guard band reaching
 * 2^17 pixels from the image centre (triangles beyond it are clipped in view
 * space); world vertices with a coordinate farther than 1e9 m from the
 * camera, or not finite, drop their triangles; up to 65535 meshes a band. */
#define GR_RASTER_MAX_SIZE 16384
#define GR_RASTER_SUBPIXEL_BITS 8
#define GR_RASTER_GUARD 131072
#define GR_RASTER_MAX_COORD GR_R(1.0e9)
#define GR_RASTER_MAX_MESHES 65535

/* Rasterizer options (NULL = gr_raster_config_default()). */
typedef struct gr_raster_config {
    gr_real near; /* m, the near plane's distance along fwd; > 0 and finite;
                   * default 0.01. Geometry nearer than this is clipped. */
} gr_raster_config;

/* The documented defaults: near = 0.01 m. */
GR_API gr_raster_config gr_raster_config_default(void);

/* One frame's projection: the camera and the constants derived from it.
 * Built by gr_raster_frame_init, then read-only (share it between threads).
 * The mapping of a view-space point (x, y, z) (x along cam.right, y along
 * cam.up, z along cam.fwd, origin at cam.pos, metres) to pixels is
 *   px = cx + kx x / z,  py = cy - ky y / z,
 * cx = width / 2, cy = height / 2, kx = width / (2 aspect tan_half_h),
 * ky = height / (2 tan_half_h): the inverse of gr_camera_ray, so the world
 * point a camera ray through (px, py) meets projects back to (px, py). */
typedef struct gr_raster_frame {
    gr_camera cam;      /* a copy */
    gr_real near;       /* m */
    gr_real cx, cy;     /* px, the image centre */
    gr_real kx, ky;     /* px, focal lengths (see above) */
    gr_real xlo, xhi;   /* px, the guard band in x (projections clamp here) */
    gr_real ylo, yhi;   /* px, the guard band in y */
} gr_raster_frame;

/* Sets up *fr for camera *cam (as gr_camera_init left it; up to
 * GR_RASTER_MAX_SIZE pixels a side) and cfg (NULL: defaults). GR_OK, or
 * GR_EINVAL for a NULL argument or a near plane that is not positive and
 * finite, or GR_ERANGE for an image larger than GR_RASTER_MAX_SIZE. */
GR_API gr_status gr_raster_frame_init(gr_raster_frame *fr, const gr_camera *cam,
                                      const gr_raster_config *cfg, gr_error *err);

/* A vertex transformed for one frame: the view-space position, and when it
 * is inside the near plane and the guard band (clip == 0) its screen
 * position in fixed point. Written by gr_raster_transform. */
typedef struct gr_raster_vertex {
    gr_real x, y, z; /* m, view space (see gr_raster_frame) */
    int32_t fx, fy;  /* 1/256 px: round(256 px), round(256 py); 0 unless
                      * clip == 0 */
    uint32_t clip;   /* 0 inside; else outcode bits (near, guard band left,
                      * right, top, bottom) or 0x80 for a vertex that is not
                      * finite or beyond GR_RASTER_MAX_COORD */
} gr_raster_vertex;

/* Transforms verts[0 .. n) into out[0 .. n) for frame fr: each vertex once
 * per frame, shared by every band. Ranges may be transformed separately (and
 * concurrently): out[k] depends on verts[k] and fr only. Cannot fail; NULL
 * arguments do nothing. */
GR_API void gr_raster_transform(const gr_raster_frame *fr, const gr_vec3 *verts, uint32_t n,
                                gr_raster_vertex *out);

/* One mesh submitted to a band. Triangle k of mesh gets the id
 * id_offset + k, which must fit below GR_GB_NO_ID. Triangles with an index
 * >= n_verts, with a vertex transformed with clip & 0x80, or of zero area in
 * fixed point are skipped (never a crash); double-sided: winding only sets
 * GR_GB_BACK. */
typedef struct gr_raster_mesh {
    const gr_mesh *mesh;         /* indices (and world vertices, for the
                                  * G-buffer position) */
    const gr_vec3 *normals;      /* n_verts unit vertex normals, or NULL: the
                                  * flat normal of the winding */
    const gr_raster_vertex *xf;  /* n_verts: gr_raster_transform of
                                  * mesh->verts with the same frame */
    uint32_t id_offset;          /* id of triangle 0 */
    uint8_t what;                /* GR_GB_WATER, GR_GB_ROCK, ...; 1..255 */
} gr_raster_mesh;

/* A G-buffer band: per pixel of rows [y0, y1) x columns [0, width) what the
 * camera sees there. Pixel (i, j) is element (j - y0) * width + i of each
 * array. Where nothing is seen: what = GR_GB_NONE, id = GR_GB_NO_ID,
 * depth = +inf, pos, nrm, u, v, flags all 0. The arrays point into memory
 * the caller gave gr_gbuffer_init; a G-buffer is written by one
 * gr_raster_band call at a time. */
typedef struct gr_gbuffer {
    int width;       /* pixels, as the frame */
    int rows;        /* capacity: the most rows a band may have */
    int y0, y1;      /* the band last rendered (0, 0 after init) */
    gr_vec3 *pos;    /* m, world position, perspective-correct */
    gr_vec3 *nrm;    /* unit world normal: the vertex normals interpolated
                      * perspective-correctly (or the flat normal), as given:
                      * not flipped toward the camera (see GR_GB_BACK) */
    gr_real *depth;  /* m, view-space z (distance along cam.fwd), >= near */
    gr_real *u, *v;  /* perspective-correct barycentrics of the triangle's
                      * vertices 1 and 2 (as gr_hit), may lie a hair outside
                      * [0, 1] on edges */
    uint32_t *id;    /* the triangle's id (gr_raster_mesh.id_offset + index) */
    uint8_t *what;   /* the mesh's what; GR_GB_NONE for nothing */
    uint8_t *flags;  /* GR_GB_BACK */
    uint16_t *mesh;  /* index of the mesh in the band's array (0 for none) */
    uint64_t *key__private;   /* depth-test scratch */
    gr_real *sx__private;     /* per column: the camera's x slope */
    gr_real *sy__private;     /* per row of the band: its y slope */
} gr_gbuffer;

/* Bytes gr_gbuffer_init needs for a band of rows rows of width pixels (52 bytes
 * a pixel and 4 a row and a column), or 0 when width or rows is outside
 * [1, GR_RASTER_MAX_SIZE] or the size overflows size_t. */
GR_API size_t gr_gbuffer_size(int width, int rows);

/* Points *gb's arrays into mem[0 .. size), which must be aligned to 8 bytes
 * and at least gr_gbuffer_size(width, rows) long, and sets y0 = y1 = 0.
 * The caller keeps mem alive as long as *gb. GR_OK, or GR_EINVAL for a NULL
 * or misaligned argument, sizes out of range or mem too short. */
GR_API gr_status gr_gbuffer_init(gr_gbuffer *gb, int width, int rows, void *mem, size_t size,
                                 gr_error *err);

/* Rasterizes meshes[0 .. n_meshes) into rows [y0, y1) of the image: clears
 * the band, scan-converts every triangle (near-plane and guard-band
 * clipping, 8-bit subpixel fixed-point edge functions, top-left fill rule,
 * z-buffer) and resolves each pixel's nearest triangle into *gb (which then
 * holds rows [y0, y1)). Depth ties: the lower what, then the lower id, then
 * the lower mesh index wins; so with distinct ids the result does not depend
 * on the order of meshes or triangles. Deterministic: the same bytes for any
 * split of the image into bands, any thread running them, any compiler.
 * GR_OK, or GR_EINVAL (err says which; *gb untouched) for a NULL argument,
 * a mesh without indices or transformed vertices, what 0, ids reaching
 * GR_GB_NO_ID, more than GR_RASTER_MAX_MESHES meshes, a G-buffer of another
 * width, or a band outside [0, height) or taller than gb->rows (an empty
 * band, y0 == y1, is fine). */
GR_API gr_status gr_raster_band(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                int n_meshes, int y0, int y1, gr_gbuffer *gb, gr_error *err);

/* ---- per-frame binning (optional) --------------------------------------
 * gr_raster_band walks every triangle of every mesh, so many thin bands pay
 * for the whole scene each. gr_raster_bin, once per frame after the
 * transforms, sorts the triangles into the bands of band_rows rows their
 * pixel-centre rows touch; gr_raster_band_binned then draws a band from its
 * bin only, with exactly the bytes gr_raster_band gives for that band.
 * A triangle that needs clipping is clipped here, once a frame, and binned
 * by its clipped polygon. A triangle touching more than two bands goes to
 * one shared "tall" list that every band walks instead: so each triangle
 * takes at most two entries, and the memory bound depends on the triangle
 * count only. */
typedef struct gr_raster_bins {
    int band_rows;   /* rows per band: band k is rows [k band_rows,
                      * min((k + 1) band_rows, height)) */
    int n_bands;     /* ceil(height / band_rows) */
    int n_meshes;    /* as binned */
    int height;      /* the frame's image height */
    uint32_t n_entries;           /* entries used */
    const uint32_t *off__private; /* (n_bands + 1) n_meshes + 1 offsets */
    const uint32_t *tri__private; /* triangle indices */
} gr_raster_bins;

/* Bytes gr_raster_bin needs for an image of height rows in bands of
 * band_rows rows and n_meshes meshes of n_tris triangles in all: 4 bytes
 * for each (band or tall list) x mesh and 4 more, plus 12 bytes a triangle
 * (at most two entries and a scratch code); or 0 when height or band_rows
 * is outside [1, GR_RASTER_MAX_SIZE], n_meshes outside
 * [0, GR_RASTER_MAX_MESHES], n_tris at or above 2^31 or the size overflows
 * size_t. */
GR_API size_t gr_raster_bin_size(int height, int band_rows, int n_meshes, uint64_t n_tris);

/* Bins meshes[0 .. n_meshes) (transformed for frame fr) into bands of
 * band_rows rows, in mem[0 .. size) (aligned to 4 bytes, at least
 * gr_raster_bin_size(fr's height, band_rows, n_meshes, the meshes' total
 * triangles) long), and describes the bins in *bins (which points into
 * mem: keep it alive). Deterministic: the bins are a function of the
 * inputs only. GR_OK, or GR_EINVAL (*bins untouched) for the argument
 * errors of gr_raster_band, a NULL or misaligned mem, band_rows out of
 * range or mem too short. */
GR_API gr_status gr_raster_bin(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                               int band_rows, void *mem, size_t size, gr_raster_bins *bins,
                               gr_error *err);

/* gr_raster_bin in two steps, so the classification (most of its time)
 * can run on several threads: gr_raster_bin_classify of triangles
 * [first, first + count) of the meshes taken one after another (mesh 0's,
 * then mesh 1's, ...), for ranges covering every triangle once (in any
 * order, concurrently: each triangle's code depends on the triangle and
 * fr only, and ranges write disjoint memory), then one
 * gr_raster_bin_finish, which counts, sorts and describes the bins in
 * *bins: the very bytes of gr_raster_bin. The arguments must be the same
 * in every call (otherwise the bins are unspecified, but nothing is read
 * or written out of bounds). GR_OK, or GR_EINVAL for gr_raster_bin's
 * argument errors or a range beyond the triangles. */
GR_API gr_status gr_raster_bin_classify(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                        int n_meshes, int band_rows, void *mem, size_t size,
                                        uint64_t first, uint64_t count, gr_error *err);
GR_API gr_status gr_raster_bin_finish(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                      int n_meshes, int band_rows, void *mem, size_t size,
                                      gr_raster_bins *bins, gr_error *err);

/* gr_raster_band for band band_index of *bins (rows as gr_raster_bins
 * says), drawing only the triangles binned there: the same bytes as
 * gr_raster_band for those rows, provided fr and meshes (and their
 * transformed vertices) are those gr_raster_bin saw (otherwise the result
 * is unspecified, but nothing is read out of bounds). Pure like
 * gr_raster_band: bands may be drawn concurrently from one *bins. GR_OK,
 * or GR_EINVAL for gr_raster_band's argument errors, a NULL bins, bins of
 * another mesh count or image height, or band_index outside
 * [0, bins->n_bands). */
GR_API gr_status gr_raster_band_binned(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                       int n_meshes, const gr_raster_bins *bins, int band_index,
                                       gr_gbuffer *gb, gr_error *err);

/* ---- a band in steps ----------------------------------------------------
 * gr_raster_band as separate calls, for a caller that holds the meshes a
 * part at a time (the renderer's water grid, drawn in strips of rows):
 * open the band (cleared), draw meshes or bins into it, any number of
 * times, then resolve. Drawing a triangle twice, or a triangle that
 * misses the band, changes nothing; so drawing every triangle
 * gr_raster_band would draw, and resolving every pixel, gives its bytes
 * (with the same ids and mesh indices). A pixel's resolve reads its
 * triangle's mesh (meshes[its mesh index], which must then hold it, with
 * the same id), so a part may be resolved while it is held, through a
 * subset: */
typedef struct gr_raster_subset {
    int mesh;          /* -1: every pixel; else the pixels of this mesh index */
    uint32_t id0, id1; /* whose triangle ids lie in [id0, id1) */
    int others;        /* 1: and every pixel of another mesh or of none */
} gr_raster_subset;

/* Clears rows [y0, y1) of *gb (as gr_raster_band's checks) and makes them
 * the band the next calls draw and resolve. */
GR_API gr_status gr_raster_band_open(const gr_raster_frame *fr, int y0, int y1, gr_gbuffer *gb,
                                     gr_error *err);
/* Every triangle of meshes[mesh_index] into the open band, as that mesh
 * index (its key, for depth ties). */
GR_API gr_status gr_raster_band_draw(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                     int n_meshes, int mesh_index, gr_gbuffer *gb, gr_error *err);
/* The triangles *bins lists for band band_index (the open band: the bins'
 * band of the same rows) of meshes[0 .. bins->n_meshes). */
GR_API gr_status gr_raster_band_draw_binned(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                            const gr_raster_bins *bins, int band_index,
                                            gr_gbuffer *gb, gr_error *err);
/* The G-buffer's attributes of the open band's pixels in *sel (NULL:
 * all); the others are left as they are. */
GR_API gr_status gr_raster_band_resolve(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                        int n_meshes, const gr_raster_subset *sel, gr_gbuffer *gb,
                                        gr_error *err);
/* The bands of band_rows rows that triangle (v0, v1, v2), transformed for
 * fr, can draw into: 1 with [*first, *last] (exactly gr_raster_bin's
 * test: no band outside it gets a pixel of the triangle), or 0 when it
 * draws nowhere. */
GR_API int gr_raster_tri_bands(const gr_raster_frame *fr, int band_rows, const gr_raster_vertex *v0,
                               const gr_raster_vertex *v1, const gr_raster_vertex *v2, int *first,
                               int *last);

/* Depth complexity, for tests and statistics: adds to counts[(j - y0) *
 * width + i] the number of triangles (after clipping) whose coverage, under
 * the same fill rule, includes pixel (i, j), for rows [y0, y1); no depth
 * test. A mesh tiling the view covers each pixel exactly once. The same
 * checks and statuses as gr_raster_band. */
GR_API gr_status gr_raster_overdraw(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                    int n_meshes, int y0, int y1, uint32_t *counts,
                                    gr_error *err);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_RASTER_H */
