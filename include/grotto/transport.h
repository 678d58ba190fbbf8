/*
 * grotto/transport.h - the paper's light transport under the water
 * (Kakuta et al. eq. 4-14): the precomputed visibility fields on spherical
 * harmonics, their per-pixel use, and the brute-force reference integrator
 * that measures them. docs/transport.md derives every formula used here.
 *
 * The fields depend on the geometry and the water only, never on the sky,
 * the sun or the camera, so one precompute serves an animation and a
 * change of sky (the cache file of io/ stores them):
 *   floor  E_f(P_i, w')  = V T exp(-sigma_t l') (n_P . w')        eq. 8
 *   volume E_v(p_i, w')  = V T exp(-sigma_t l_p)                   eq. 12
 * at N floor points (y = -depth) and K volume points (y in [-depth, 0]),
 * each as bands^2 SH coefficients per RGB channel over the UNDERWATER
 * direction w' toward the surface. V tests the underwater segment p -> P'
 * against the rock too (the paper tests only P' -> sky; render.occlusion
 * = above_water gives the paper's form). The sky enters per frame as its
 * SH seen from under the water (its radiance along the refracted
 * direction), so eq. 7 is a dot product and eq. 11 a triple product.
 *
 * Memory: caller-owned. gr_transport_size says how many bytes the fields
 * and tables need; gr_transport_init lays them out in one block.
 * Threads: the precompute calls take disjoint point ranges and may run
 * concurrently; everything else reads the context only.
 */
#ifndef GROTTO_TRANSPORT_H
#define GROTTO_TRANSPORT_H

#include "grotto/core.h"
#include "grotto/geom.h"
#include "grotto/scene.h"
#include "grotto/sh.h"
#include "grotto/sky.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GR_TR_MAX_COEFFS 64 /* 8 bands, the scene's limit */
#define GR_TR_TABLE 17      /* nodes per side of the scattering table */

/* The parts of the radiance of a pixel (the --aov names), each as it
 * reaches the eye: water pixels are refl + the four transmitted parts +
 * rock_below (rock seen through the water). */
typedef struct gr_tr_parts {
    gr_vec3 refl;       /* R L_R */
    gr_vec3 floor_sun;  /* T L_bottom^sun exp(-sigma_t L) */
    gr_vec3 floor_sky;  /* T L_bottom^sky exp(-sigma_t L) */
    gr_vec3 scat_sun;   /* T integral L_s^sun exp(-sigma_t l) */
    gr_vec3 scat_sky;   /* T integral L_s^sky exp(-sigma_t l) */
    gr_vec3 rock_below; /* T L_rock exp(-sigma_t L) for rock under water */
    gr_vec3 multi;      /* T x the light of two or more interactions under
                           the water (render.scattering = multiple): the
                           glow; 0 with single */
} gr_tr_parts;

/* The views at which the multiple-scattering grid keeps J: the centre of
 * the disc of q = n (w_v.x, w_v.z) and GR_TR_MS_AZ azimuths on each of
 * GR_TR_MS_RINGS rings (radii in transport/multiple.c; the last is the
 * disc's edge, the grazing views a camera near the water sees most). */
#define GR_TR_MS_AZ 8
#define GR_TR_MS_RINGS 3
#define GR_TR_MS_DIRS (1 + (GR_TR_MS_RINGS * GR_TR_MS_AZ))
/* The multiple-scattering solver's direction cells: GR_TR_MS_NB bands of
 * equal height in the direction's y (so equal solid angle) times
 * GR_TR_MS_NA azimuths. */
#ifndef GR_TR_MS_NB
#define GR_TR_MS_NB 8
#endif
#ifndef GR_TR_MS_NA
#define GR_TR_MS_NA 16
#endif
#define GR_TR_MS_D (GR_TR_MS_NB * GR_TR_MS_NA)
#define GR_TR_MS_SUBCELLS 64 /* sub-cells of a grid cell that a wall cuts */
/* The floor's and the volume's cells cut by a wall: sub-cells a cell
 * (4 x 4 on the floor, 4 x 4 x 2 in the volume; walls.c) */
#define GR_TR_WALL_FSUB 16
#define GR_TR_WALL_VSUB 32

typedef struct gr_transport {
    const gr_scene *scene;
    const gr_mesh *mesh;
    const gr_bvh *bvh; /* NULL: the exhaustive loops (same bits) */
    gr_sun sun;
    int bands, nc;     /* nc = bands^2 */
    /* optics, resolved from the scene */
    gr_vec3 sigma_t, sigma_s;
    gr_real g, ior, depth;
    int physical;      /* 1: n^2 radiance and beam narrowing (default) */
    int underwater;    /* 1: the segment under the water is tested too */
    int multiple;      /* 1: render.scattering = multiple */
    /* per channel, 1/m: vol_e is stored times exp(vol_rate * depth), so
     * that its depth profile is nearly flat between levels */
    gr_vec3 vol_rate;
    /* the grids: nodes at x0 + i (x1 - x0) / (nx - 1), likewise z; the
     * volume's depth levels at y = -depth * k / (ny - 1) */
    gr_real x0, z0, x1, z1;
    int fnx, fnz, vnx, vnz, vny;
    int rays_theta, rays_phi; /* M = rays_theta * rays_phi */
    float *floor_e;  /* fnx * fnz points, 3 * nc floats each (channel-major) */
    float *vol_e;    /* vnx * vnz * vny points, 3 * nc floats each */
    /* The fields read with the rock as a wall (walls.c; NULL with
     * render.interpolation = linear): per point (floor, then volume) 1 in
     * the water, 0 in the rock; per floor and volume node, as its cell's
     * lowest corner, GR_TR_WALL_FSUB or GR_TR_WALL_VSUB sub-cells' masks
     * of the corners in sight. Used once walls_ready is set. */
    uint8_t *wall_node, *wall_fsub, *wall_vsub;
    int walls_ready;
    /* Past the grids' extent the fields move toward the open water's (no
     * rock; gr_transport_open fills them after floor_e's fnx * fnz
     * points and vol_e's vnx * vnz * vny, a floor point and a column of
     * vny), all of it open_blend metres out (0: no rock, the edge holds).
     * Used once open_ready is set. */
    gr_real open_blend;
    int open_ready;
    /* render.sun_visibility = grid: the refracted sun's visibility (0 or
     * 1) at the volume points, interpolated in between (filled by
     * gr_transport_sun_grid for the scene's sun); NULL: traced */
    float *sun_v;
    /* render.sun_visibility = map: per texel of a GR_TR_SUN_MAP^2 map of
     * the water plane (origin sm_x0, sm_z0, texel sm_dx x sm_dz), the
     * refracted sun's path from that surface point in a 16-bit code: 0 if
     * the air above is blocked, else the band of sm_unit metres that
     * holds the distance along the refracted ray down to the first rock
     * (0xffff: that far or farther, or none); a step within its texel's
     * band is traced (transport.c, sun_map_at), so the answers are those
     * of the exact distance. Filled by gr_transport_sun_map, per sun;
     * used once sun_map_ready is set (else the sun is traced). */
    uint16_t *sun_map;
    gr_real sm_x0, sm_z0, sm_dx, sm_dz, sm_unit;
    int sun_map_ready;
    /* render.scattering = multiple, the fast path (transport/ms_grid.c,
     * per sky and sun): the light's orders gathered on an ms_nx x ms_nz x
     * ms_ny grid over the same extent and depth levels, with the radiance
     * kept in GR_TR_MS_D direction cells. What the pixels read: per node
     * the in-scattered light of two or more interactions toward the
     * refracted view w_v at the GR_TR_MS_DIRS views ms_wv (ms_j, 3 *
     * GR_TR_MS_DIRS floats, per channel; between them interpolated on the
     * disc of q = n (w_v.x, w_v.z)), per node of the bottom level the
     * floor's irradiance by light that has met something (ms_floor, 3
     * floats), and a weight per node (ms_w: 0 inside the rock, 1 in
     * the water; interpolation skips the rock). The solver's state: J of
     * the current and the next order per node and cell (ms_jc, ms_jn,
     * 3 * GR_TR_MS_D floats), the irradiance on six axis normals of the
     * current and next order (ms_ec, ms_en, 18 floats), what each node
     * sees along each cell's direction (ms_t: two lengths, ms_prim: the
     * rock triangle at the end or -1), which corners of each cell see each
     * other (ms_conn), and the tables of the direction
     * cells (ms_tab). NULL with single. sky_irr: the sky's irradiance on
     * the surface. */
    int ms_nx, ms_nz, ms_ny, ms_orders;
    int ms_phase;    /* the solver's phase (ms_grid.c) */
    gr_vec3 sky_irr;
    float *ms_j, *ms_floor, *ms_w;
    float *ms_jc, *ms_jn, *ms_ec, *ms_en, *ms_t, *ms_tab;
    float *ms_cube;  /* per node: the irradiance cube of the light that has met something */
    int32_t *ms_prim;
    uint32_t *ms_conn; /* per node: which corners of its cell see each other */
    uint8_t *ms_sub;   /* per node: its cell's sub-cells' corners in sight */
    gr_vec3 ms_rho;  /* the last order's ratio to the one before, per channel */
    double ms_jsum[3]; /* the current order's J summed over the grid */
    gr_vec3 ms_wv[GR_TR_MS_DIRS];
    /* set when the last phase is finished: the grid is filled */
    int ms_done;
    /* per sky (gr_transport_set_sky): the sky's SH seen from under the
     * water and its product matrix per channel */
    gr_real sky_w[3 * GR_TR_MAX_COEFFS];
    gr_real *sky_m;  /* 3 * nc * nc */
    /* render.scatter_sky = table: per view direction w_v on a
     * GR_TR_TABLE x GR_TR_TABLE grid over the refracted view cone,
     * W_c,k(w_v) = integral S'_c(w) rho(w . w_v) y_k(w) dw, so eq. 11 is
     * sigma_s E_v . W; 3 * nc floats a node (NULL with triple) */
    gr_real *sky_wt;
    /* the Gram matrix of the basis over the Snell window, factored
     * (LDL^T, nc x nc doubles): the sky's coefficients are its least-
     * squares fit there (gr_transport_set_sky) */
    double *gram;
    gr_sh_gaunt_entryf *gaunt;
    size_t n_gaunt;
    gr_real hg_zonal[8];
    /* the refracted sun: direction in the water toward the sun (unit,
     * y > 0) and its irradiance normal to that beam just under the
     * surface; 0 when the sun is below the horizon */
    gr_vec3 sun_w, sun_e;
    int sun_up;
    /* the sun's disc (sun.angular_radius > 0): sin^2 of half its angular
     * radius (0 for a delta sun) and two unit vectors across it */
    gr_real sun_s2;
    gr_vec3 sun_du, sun_dv;
    /* the fast path's pattern over the disc (gr_transport_sun_visible):
     * each direction in the air and refracted into the water */
    gr_vec3 sun_pat_a[16], sun_pat_w[16];
} gr_transport;

/* Settings of scene (over mesh, the cave's: NULL for the built-in or no
 * cave) known to fail badly (docs/limits.md): 1 and a one-line note in
 * *note (its code GR_OK) for the first one found, 0 if none. The settings
 * still render; the note says what to expect and what to change. */
GR_API int gr_transport_advise(const gr_scene *scene, const gr_mesh *mesh, gr_error *note);

/* Bytes of the block gr_transport_init lays its fields and tables in, for
 * this scene. GR_ERANGE if the sizes overflow or exceed the documented
 * limits (docs/transport.md). */
GR_API gr_status gr_transport_size(const gr_scene *scene, size_t *bytes, gr_error *err);

/* The distance past the grids' extent over which the fields blend into
 * the open water's: where rock H above the water still hides a share of
 * the sky (3 H, at most the mesh's footprint, at least 1 m); 0 with no
 * mesh. The automatic extent's margin is at least this. */
GR_API gr_real gr_transport_open_blend(const gr_scene *scene, const gr_mesh *mesh);

/* The fields of the open water (no rock), which the reads blend into
 * past the extent; after the fields are precomputed or loaded (cheap: a
 * floor point and a column of volume points). Sets open_ready. */
GR_API void gr_transport_open(gr_transport *tr);

/* The grid extent the scene asks for: render.extent, or (auto) the
 * mesh's footprint as docs/transport.md says. */
GR_API void gr_transport_extent(const gr_scene *scene, const gr_mesh *mesh, gr_real ext[4]);

/* Sets up tr in mem[0 .. size) (16-byte aligned, gr_transport_size
 * bytes): optics, grids, the Gaunt table, the refracted sun. The fields
 * are zero until precomputed or loaded. GR_OK, GR_EINVAL or GR_ERANGE. */
GR_API gr_status gr_transport_init(gr_transport *tr, const gr_scene *scene, const gr_mesh *mesh,
                                   const gr_bvh *bvh, void *mem, size_t size, gr_error *err);

/* The number of floor and volume points (the precompute's work items:
 * items [0, n_floor) are floor points, the rest volume points). */
GR_API uint32_t gr_transport_points(const gr_transport *tr);

/* The walls' masks (walls.c): the work items of both steps (the points;
 * 0 with no mesh or render.interpolation = linear); first every item's
 * node (in the rock or not), then every item's cell. Set walls_ready
 * after the second. */
GR_API uint32_t gr_transport_walls_items(const gr_transport *tr);
GR_API void gr_transport_walls_nodes(gr_transport *tr, uint32_t i0, uint32_t i1);
GR_API void gr_transport_walls_cells(gr_transport *tr, uint32_t i0, uint32_t i1);

/* Precomputes items [i0, i1) (see gr_transport_points). Independent per
 * item, so ranges may run concurrently; the same bits for any split. */
GR_API void gr_transport_precompute(gr_transport *tr, uint32_t i0, uint32_t i1);

/* With render.sun_visibility = grid: fills the sun's visibility at the
 * volume points [i0, i1) of [0, vnx * vnz * vny); independent per point.
 * Depends on the sun, so it is not part of the cache. */
GR_API void gr_transport_sun_grid(gr_transport *tr, uint32_t i0, uint32_t i1);

/* With render.scattering = multiple: the number of work items of the
 * multiple-scattering solver's current phase (the direction tables,
 * then one item per node for its sources, then one per node for each
 * order gathered); 0 once the last phase is finished, or with single. */
GR_API uint32_t gr_transport_ms_points(const gr_transport *tr);

/* Items [i0, i1) of the current phase for this sky and the scene's sun
 * (after gr_transport_set_sky; ms_grid.c). Independent per item, so
 * ranges may run concurrently; then gr_transport_ms_finish once, which
 * moves on to the next phase. Call the three in a loop until
 * gr_transport_ms_points is 0. The same bits for any split. */
GR_API void gr_transport_ms(gr_transport *tr, const gr_sky *sky, uint32_t i0, uint32_t i1);
GR_API void gr_transport_ms_finish(gr_transport *tr);

#define GR_TR_SUN_MAP 1024

/* With render.sun_visibility = map: fills rows [r0, r1) of the sun map
 * (of GR_TR_SUN_MAP; independent per row, so ranges may run
 * concurrently); then set tr->sun_map_ready = 1. */
GR_API void gr_transport_sun_map(gr_transport *tr, uint32_t r0, uint32_t r1);

/* Projects the sky as seen from under the water (eq. 7 and 11 need it)
 * and builds its product matrices. Call after init and whenever the sky
 * changes; cheap (a fixed quadrature of the sky, no rays). */
GR_API void gr_transport_set_sky(gr_transport *tr, const gr_sky *sky);

/* A hash of every input the fields depend on (mesh bytes, water optics,
 * depth, grids, extent, rays, bands, seed, the transport options and the
 * format version), for the cache file's key. */
GR_API uint64_t gr_transport_key(const gr_transport *tr);

/* The transmitted parts for the view direction d (unit, d.y < 0) meeting
 * the mean surface at x (x.y = 0): the fast path of the paper. Rock met
 * by the refracted ray under the water is shaded by rock_fn (the caller's
 * shading of rock at a hit; NULL: black). */
typedef gr_vec3 (*gr_tr_rock_fn)(const void *ctx, gr_vec3 p, const gr_hit *h, gr_vec3 d);
GR_API void gr_transport_pixel(const gr_transport *tr, gr_vec3 x, gr_vec3 d, gr_tr_rock_fn rock_fn,
                               const void *rock_ctx, gr_tr_parts *out);

/* The same quantities by brute force (--method reference): visibility by
 * a ray at every sample, the sky integrals by stratified Monte Carlo over
 * spp directions, the scattering integral by spp stratified distances
 * along the ray; with render.scattering = multiple also out->multi, by
 * spp paths of the light scattered and bounced any number of times
 * (multiple.c). Deterministic for (seed, key). */
GR_API void gr_transport_reference(const gr_transport *tr, const gr_sky *sky, gr_vec3 x, gr_vec3 d,
                                   int spp, uint64_t key, gr_tr_rock_fn rock_fn,
                                   const void *rock_ctx, gr_tr_parts *out);

/* ---- the pieces both paths share (transport/path.c) ---- */

/* Light from above reaching p (under the water) along the underwater
 * direction w (unit, w.y > 0, toward the surface): 0 if blocked (rock on
 * p -> P' when tr->underwater, rock above P' along the refracted
 * direction), or per channel T exp(-sigma_t l) [n^2 when physical]; the
 * air direction it came from goes to *air. Also 0 beyond the critical
 * angle (that light is reflected back down). */
GR_API gr_vec3 gr_transport_path(const gr_transport *tr, gr_vec3 p, gr_vec3 w, gr_vec3 *air);

/* How much of the refracted sun is visible from p (under the water): the
 * same two segments as gr_transport_path, along each direction of the
 * sun's disc. A delta sun gives 0 or 1; a disc the fraction of a fixed
 * pattern of GR_TR_SUN_DIRS directions over it (its four outer
 * directions first: when they agree, that is the answer), so a shadow's
 * edge has a penumbra as wide as the disc makes it. */
#define GR_TR_SUN_DIRS 16

/* Where the sun is seen along the refracted view of d from x on the
 * surface, as bits: the sun map's answers at 4 points of the ray down to
 * the floor plane and at the floor (no ray traced but in a texel's depth
 * band), or, with no map (the sun traced or from the grid, or the paper's
 * occlusion test), the disc centre traced at 2 of them and at the floor;
 * and two opposite points of the disc's rim at the floor (from the map,
 * or traced). 0 with no sun. Cheap beside a march: render.transmission_tol
 * lets two pixels share their light only where the middle one's
 * signature is theirs, so a patch of sun on the floor or a shadow or
 * shaft narrower than the pixels' spacing is not averaged away. */
GR_API uint32_t gr_transport_sun_signature(const gr_transport *tr, gr_vec3 x, gr_vec3 d);
GR_API gr_real gr_transport_sun_visible(const gr_transport *tr, gr_vec3 p);

/* Is direction j of that pattern (j mod GR_TR_SUN_DIRS) clear from p?
 * The fast path's steps through the water take one each, in turn. */
GR_API int gr_transport_sun_dir_visible(const gr_transport *tr, gr_vec3 p, int j);

/* Irradiance of the sun on a surface at p under the water with unit
 * normal n (0 if the sun is below the horizon, hidden, or behind n). */
GR_API gr_vec3 gr_transport_sun_irradiance(const gr_transport *tr, gr_vec3 p, gr_vec3 n);

/* Henyey-Greenstein phase for the cosine between the propagation
 * directions. */
GR_API gr_real gr_transport_phase(const gr_transport *tr, gr_real cos_theta);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_TRANSPORT_H */
