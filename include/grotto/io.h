/*
 * grotto/io.h - everything that touches files: scene files, Wavefront OBJ,
 * PFM and Radiance .hdr environment maps, and PPM/PFM/PNG image output.
 *
 * Errors: every reader reports the first problem as one line
 * "FILE:LINE: what is wrong" (or "FILE: ..." when no line applies) in the
 * gr_error, and returns a non-GR_OK status; outputs are then left empty.
 * Writers write to a temporary file in the target's directory and rename it
 * into place, so a failed or interrupted write never leaves a partial file.
 * Memory: readers allocate through the gr_allocator given (NULL = the C
 * library's realloc/free) and the matching _free function releases.
 */
#ifndef GROTTO_IO_H
#define GROTTO_IO_H

#include "grotto/cache.h"
#include "grotto/core.h"
#include "grotto/geom.h"
#include "grotto/image.h"
#include "grotto/scene.h"
#include "grotto/sky.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The C library's realloc/free as a gr_allocator. */
GR_API const gr_allocator *gr_stdlib_allocator(void);

/* Reads a whole file into a NUL-terminated buffer (allocated through a;
 * free with a->realloc(ud, p, size + 1, 0)). Limit: 1 GiB. */
GR_API gr_status gr_read_file(const char *path, const gr_allocator *a, char **out, size_t *size,
                              gr_error *err);

/* ---- scene files (docs/scene.md) ---------------------------------------- */

/* Parses scene text on top of *s (which the caller filled, normally with
 * gr_scene_default), key by key. name is used in messages. Unknown sections
 * or keys, bad numbers and out-of-range values are errors naming the line.
 * Does not touch base_dir and does not check that files exist. */
GR_API gr_status gr_scene_parse(const char *text, size_t len, const char *name, gr_scene *s,
                                gr_error *err);

/* gr_scene_default, then the file, then base_dir = the file's directory. */
GR_API gr_status gr_scene_load(const char *path, gr_scene *s, gr_error *err);

/* Applies one override "section.key=value" (the CLI's --set). Errors name
 * the override: "--set water.ior=abc: ...". */
GR_API gr_status gr_scene_set(gr_scene *s, const char *assignment, gr_error *err);

/* Writes the scene as a scene file (every key, with a comment line per
 * section) into buf[0 .. cap) with a NUL. Returns the length it needs
 * without the NUL (as snprintf does); output is complete when < cap. */
GR_API size_t gr_scene_format(const gr_scene *s, char *buf, size_t cap);

/* Joins s->base_dir and a path from the scene (absolute paths stay as they
 * are). GR_ERANGE if it does not fit in cap. */
GR_API gr_status gr_scene_resolve_path(const gr_scene *s, const char *path, char *out, size_t cap,
                                       gr_error *err);

/* ---- Wavefront OBJ ------------------------------------------------------ */

/* A mesh whose arrays were allocated by a reader. */
typedef struct gr_mesh_data {
    gr_vec3 *verts;
    uint32_t *idx;
    uint32_t n_verts, n_tris;
    const gr_allocator *alloc; /* what allocated them */
} gr_mesh_data;

/* Parses OBJ text: v (x y z [w], or x y z r g b with the colour ignored),
 * f with 3+ corners (fan-triangulated), 1-based or negative indices, the
 * forms v, v/vt, v//vn, v/vt/vn; vt, vn, o, g, s, usemtl, mtllib, l and p
 * are accepted and ignored. Anything else is an error with its line; so is
 * a file with no faces (GR_EFORMAT "NAME: no faces"). Positive indices may
 * refer forward to later vertices. text need not be NUL-terminated.
 * Limits: 2^28 vertices and triangles. */
GR_API gr_status gr_obj_parse(const char *text, size_t len, const char *name, const gr_allocator *a,
                              gr_mesh_data *out, gr_error *err);
GR_API gr_status gr_obj_load(const char *path, const gr_allocator *a, gr_mesh_data *out,
                             gr_error *err);
GR_API void gr_mesh_data_free(gr_mesh_data *m);
/* A read-only view for the geom functions. */
GR_API gr_mesh gr_mesh_data_view(const gr_mesh_data *m);

/* Writes a mesh as OBJ (v and f lines, %.9g). Atomic. */
GR_API gr_status gr_obj_write(const char *path, const gr_mesh *mesh, gr_error *err);

/* ---- environment maps --------------------------------------------------- */

/* PFM ("PF" colour, "Pf" grey expanded to RGB; either byte order; rows are
 * stored bottom-up in the file and returned top-down) and Radiance .hdr
 * (RGBE, "32-bit_rle_rgbe", -Y H +X W orientation, new-style RLE and flat
 * scanlines; values divided by the product of the EXPOSURE lines, which
 * restores radiance). Limits: 32768 x 32768 texels. Non-finite or negative
 * values are an error. out->rgb is 3 * width * height floats allocated
 * through a; release it with gr_envmap_free(out, a). */
GR_API gr_status gr_pfm_parse(const unsigned char *data, size_t len, const char *name,
                              const gr_allocator *a, gr_envmap *out, gr_error *err);
GR_API gr_status gr_hdr_parse(const unsigned char *data, size_t len, const char *name,
                              const gr_allocator *a, gr_envmap *out, gr_error *err);
/* By content (PF/Pf or #?RADIANCE/#?RGBE magic). */
GR_API gr_status gr_envmap_load(const char *path, const gr_allocator *a, gr_envmap *out,
                                gr_error *err);
GR_API void gr_envmap_free(gr_envmap *m, const gr_allocator *a);

/* ---- image output -------------------------------------------------------- */

/* 1 if PNG output was compiled in (Debian's libstb-dev header present). */
GR_API int gr_png_available(void);

/* Writes img to path in the format its extension names: .ppm (P6, 8-bit,
 * tone mapped with exposure_stops), .pfm (linear float RGB, little-endian,
 * unscaled radiance) or .png (8-bit RGB, tone mapped). Atomic (temporary
 * file, flushed, renamed). GR_EINVAL for an unknown extension or PNG
 * without stb; GR_EIO when the file cannot be written. */
GR_API gr_status gr_image_write(const char *path, const gr_image *img, float exposure_stops,
                                gr_error *err);

/* The encoders behind it, into a buffer allocated through a (free with
 * a->realloc(ud, p, *size, 0)). Pure: no file access. */
GR_API gr_status gr_ppm_encode(const gr_image *img, float exposure_stops, const gr_allocator *a,
                               unsigned char **out, size_t *size, gr_error *err);
GR_API gr_status gr_pfm_encode(const gr_image *img, const gr_allocator *a, unsigned char **out,
                               size_t *size, gr_error *err);
GR_API gr_status gr_png_encode(const gr_image *img, float exposure_stops, const gr_allocator *a,
                               unsigned char **out, size_t *size, gr_error *err);

/* The same with a tone curve for the 8-bit formats (gr_image_to_srgb8_tone;
 * the functions above are these with GR_TONE_CLAMP). PFM ignores both the
 * exposure and the tone. */
GR_API gr_status gr_image_write_tone(const char *path, const gr_image *img, float exposure_stops,
                                     gr_tone tone, gr_error *err);
/* 8-bit sRGB pixels (3 a pixel, row after row; e.g. gr_fx_tonemap's) as
 * a .ppm or .png file, written atomically. */
GR_API gr_status gr_image_write_rgb8(const char *path, const uint8_t *rgb, int width, int height,
                                     gr_error *err);
GR_API gr_status gr_ppm_encode_tone(const gr_image *img, float exposure_stops, gr_tone tone,
                                    const gr_allocator *a, unsigned char **out, size_t *size,
                                    gr_error *err);
GR_API gr_status gr_png_encode_tone(const gr_image *img, float exposure_stops, gr_tone tone,
                                    const gr_allocator *a, unsigned char **out, size_t *size,
                                    gr_error *err);

/* For 8-bit pixels made elsewhere (the CLI tone maps a band at a time):
 * rgb (width x height x 3 bytes, rows from the top) as PNG, as the
 * encoders above do after their tone mapping; and a P6 PPM's header into
 * head, returning its length (the pixels follow it as they are). */
GR_API gr_status gr_png_encode_rgb8(int width, int height, const uint8_t *rgb,
                                    const gr_allocator *a, unsigned char **out, size_t *size,
                                    gr_error *err);
GR_API size_t gr_ppm_header(int width, int height, char head[64]);

/* Writes bytes to path atomically (temporary file in the same directory,
 * fflush + fsync, rename). On failure the temporary file is removed and
 * any existing file at path is untouched. */
GR_API gr_status gr_write_file_atomic(const char *path, const void *data, size_t size,
                                      gr_error *err);

/* ---- the precompute cache's file (docs/cache.md; the format itself, in
 * memory, is grotto/cache.h) ---------------------------------------------- */

/* Encodes (into a temporary buffer of gr_cache_encoded_size bytes from the C
 * library) and writes to path with gr_write_file_atomic: a failed write
 * leaves any old file untouched and no temporary file. Errors as
 * gr_cache_encode, plus GR_ENOMEM and GR_EIO. */
GR_API gr_status gr_cache_write(const char *path, uint64_t key, const gr_cache_section *secs,
                                int n, gr_error *err);

/* Reads the cache at path into the caller's sections [0, n), which name the
 * expected tags and counts in the order they are in the file. Returns GR_OK
 * with *why = GR_CACHE_OK only if everything matches: magic, version, byte
 * order mark, both checksums, lengths, key, the number of sections and each
 * one's tag and count, and every float is finite. Otherwise *why says what
 * was found, err has a one-line message "PATH: ..." (docs/cache.md lists
 * them), the status is GR_EIO (MISSING, ERROR from the file system),
 * GR_EINVAL or GR_ERANGE (ERROR from bad arguments) or GR_EFORMAT (STALE,
 * CORRUPT, VERSION, FOREIGN), and the caller's buffers are in an
 * unspecified state. Streams the file through a fixed stack buffer: no
 * allocation, and no byte is written outside the caller's sections,
 * whatever the file holds. why may be NULL. */
GR_API gr_status gr_cache_read(const char *path, uint64_t key, gr_cache_section *secs, int n,
                               gr_cache_result *why, gr_error *err);

/* The key's hashing helpers (gr_hash_bytes ...) are in grotto/core.h. */

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_IO_H */
