/*
 * transport.c - the paper's transmitted light L_T (Kakuta et al. eq. 4-14):
 * setup, the precompute of the floor and volume fields on SH, the sky seen
 * from under the water, and the per-pixel fast path.
 *
 * Conventions (docs/transport.md derives them):
 *   w   an underwater direction toward the surface (w.y > 0); fields are
 *       functions of w, zero outside the critical cone.
 *   a   the air direction w came from: a_h = ior w_h.
 *   Solid angles: dw = da cos(theta_a) / (ior^2 cos(theta_w)) (Snell).
 *   The sky seen from under the water S'(w) = L_sky(a(w)), so eq. 7 is
 *   E_f . S' and eq. 11 the triple product of S', E_v and rho. Fresnel T
 *   at P' is inside E (as the paper has it), and so is the n^2 by which
 *   radiance grows entering the water (physical form); the view ray's own
 *   T (and 1/n^2 leaving the water, physical form) is applied at the end.
 * Determinism: fixed loop orders, accumulation in double where a sum is
 * long, hashes for the jitter: the same bits for any thread split.
 */
#include "transport_int.h"

#include "grotto/optics.h"

/* The sun map's depth codes (gr_transport.sun_map): 0 the air above the
 * texel's surface point is blocked; k in [1, SM_FAR) the distance t down
 * to the first rock lies in [sm_low(k), sm_low(k + 1)); SM_FAR t is at
 * least sm_low(SM_FAR), or there is no rock. A step at distance l
 * down the refracted ray is lit iff l < t, which the code answers unless
 * l falls in the texel's band; then the texel is traced again, so the
 * answer is always the one of the exact float t (2 bytes a texel instead
 * of 4, the same bits). */
#define SM_BLOCKED 0u
#define SM_FAR 0xffffu

#define TR_FIELD_LIMIT ((uint64_t)1 << 28) /* floats of the two fields */
#define TR_KEY_VERSION 2u /* 2: the volume field normalised by vol_rate */
#define VOL_S GR_R(1.2)    /* the mean path factor 1 / cos(theta_w) taken out */

/* Floats and bytes of each part of the block. */
typedef struct tr_layout {
    uint64_t floor_f, vol_f, skym_f, n_gaunt, sun_f, wt_f, gram_d, ms_v, ms_f, smap_f, wall_b;
    size_t off_floor, off_vol, off_skym, off_gaunt, off_gaunt_d, off_sun, off_wt, off_gram, off_ms,
        off_smap, off_wall, total;
} tr_layout;

static size_t align16(size_t n) { return (n + 15u) & ~(size_t)15u; }

/* The multiple-scattering grid's floats (int32 counted as floats): the
 * pixels' J and floor, the weights, and the solver's state and tables
 * (include/grotto/transport.h, ms_grid.c). */
static uint64_t ms_floats(const tr_layout *lo)
{
    if (lo->ms_v == 0) {
        return 0;
    }
    return (lo->ms_v * (3u * GR_TR_MS_DIRS + 1u)) + (lo->ms_f * 3u) +
           (lo->ms_v * ((2u * 3u * GR_TR_MS_D) + 36u + (3u * GR_TR_MS_D) + 1u + (GR_TR_MS_SUBCELLS / 4u) + 18u)) +
           (uint64_t)gr__tr_ms_tab_floats();
}

static gr_status layout(const gr_scene *s, tr_layout *lo, gr_error *err)
{
    /* Zeroed first, so that no field is ever read unset: gcc -O3 cannot
     * see that the callers read lo only after GR_OK, and with -Werror its
     * maybe-uninitialized warning stopped a CFLAGS=-O3 build. */
    static const tr_layout zero;
    uint64_t nc = (uint64_t)s->render.sh_bands * (uint64_t)s->render.sh_bands;
    uint64_t nf = (uint64_t)s->render.floor_grid[0] * (uint64_t)s->render.floor_grid[1];
    uint64_t nv = (uint64_t)s->render.volume_grid[0] * (uint64_t)s->render.volume_grid[1] *
                  (uint64_t)s->render.volume_grid[2];
    size_t off = 0;
    *lo = zero;
    if (s->render.sh_bands < 1 || s->render.sh_bands > 8) {
        return gr_error_set(err, GR_ERANGE, "render.sh_bands %d outside [1, 8]",
                            s->render.sh_bands);
    }
    /* Each grid side is at most 1024 (the scene's limit), so nv <= 2^30
     * and the products below stay far inside 64 bits. */
    /* (and past the grids the fields with no rock: a floor point and a
     * column of volume points, gr_transport_open) */
    lo->floor_f = (nf + 1u) * 3u * nc;
    lo->vol_f = (nv + (uint64_t)s->render.volume_grid[2]) * 3u * nc;
    if (lo->floor_f + lo->vol_f > TR_FIELD_LIMIT) {
        /* (The core's formatter has no 64-bit conversion; millions fit.) */
        return gr_error_set(err, GR_ERANGE,
                            "render.floor_grid and render.volume_grid: %lu million floats of "
                            "precomputed fields, more than the limit of 268 million (2^28; "
                            "docs/transport.md)",
                            (unsigned long)((lo->floor_f + lo->vol_f) / 1000000u));
    }
    lo->skym_f = 3u * nc * nc;
    lo->sun_f = s->render.sun_grid ? nv : 0;
    lo->wt_f = s->render.scatter_triple ? 0 : (uint64_t)GR_TR_TABLE * GR_TR_TABLE * 3u * nc;
    lo->n_gaunt = gr_sh_gaunt_count(s->render.sh_bands);
    lo->off_floor = off;
    off = align16(off + (size_t)lo->floor_f * sizeof(float));
    lo->off_vol = off;
    off = align16(off + (size_t)lo->vol_f * sizeof(float));
    lo->off_skym = off;
    off = align16(off + (size_t)lo->skym_f * sizeof(gr_real));
    lo->off_gaunt = off;
    off = align16(off + (size_t)lo->n_gaunt * sizeof(gr_sh_gaunt_entryf));
    lo->off_gaunt_d = off;
    off = align16(off + (size_t)lo->n_gaunt * sizeof(gr_sh_gaunt_entry));
    lo->off_sun = off;
    off = align16(off + (size_t)lo->sun_f * sizeof(float));
    lo->off_wt = off;
    off = align16(off + (size_t)lo->wt_f * sizeof(gr_real));
    lo->gram_d = nc * nc;
    lo->off_gram = off;
    off = align16(off + (size_t)lo->gram_d * sizeof(double));
    if (s->render.multiple) {
        lo->ms_f = (uint64_t)s->render.ms_grid[0] * (uint64_t)s->render.ms_grid[1];
        lo->ms_v = lo->ms_f * (uint64_t)s->render.ms_grid[2];
    }
    lo->smap_f = s->render.sun_map ? (uint64_t)GR_TR_SUN_MAP * GR_TR_SUN_MAP : 0;
    lo->off_smap = off;
    off = align16(off + (size_t)lo->smap_f * sizeof(uint16_t));
    lo->off_ms = off;
    off = align16(off + (size_t)ms_floats(lo) * sizeof(float));
    /* the walls' masks: a byte a point, and the sub-cells' masks */
    lo->wall_b = s->render.linear_reads ? 0u : (nf * (1u + GR_TR_WALL_FSUB)) + (nv * (1u + GR_TR_WALL_VSUB));
    lo->off_wall = off;
    off = align16(off + (size_t)lo->wall_b);
    lo->total = off;
    return GR_OK;
}

int gr_transport_advise(const gr_scene *s, const gr_mesh *mesh, gr_error *note)
{
    gr_real st = 0, span = 0, mfp = 0;
    int levels = 0;
    (void)mesh; /* for rules that need the cave's extent */
    if (s == NULL || s->render.method != GR_METHOD_FAST) {
        return 0;
    }
    /* The volume field is interpolated linearly between depth levels
     * (times e^{+1.2 sigma_t z}); over a level more than 8 mean free paths
     * thick in the clearest channel that overshoots (tests/scenes/
     * deep-few-levels: 2 levels over 120 m, 11 mean free paths a level,
     * read 225 % in the scattered sky light; 8 levels, 1.6, within the
     * reference's noise; turbid-water's 4.1 a level is within it too). */
    st = gr_minr(s->water.sigma_a.x + s->water.sigma_s.x,
                 gr_minr(s->water.sigma_a.y + s->water.sigma_s.y,
                         s->water.sigma_a.z + s->water.sigma_s.z));
    levels = s->render.volume_grid[2];
    if (levels >= 2) {
        span = s->water.depth / (gr_real)(levels - 1);
        mfp = span * st;
        if (mfp > GR_R(8.0)) {
            gr_error_set(note, GR_OK,
                         "render.volume_grid: %d depth levels over %d m of water, %d mean free "
                         "paths of its clearest channel a level (over 8): the scattered light "
                         "will be far off; use %d levels or more (docs/limits.md)",
                         levels, (int)(s->water.depth + GR_R(0.5)), (int)(mfp + GR_R(0.5)),
                         (int)(s->water.depth * st / GR_R(8.0)) + 2);
            return 1;
        }
    }
    /* The sun's visibility from the volume grid blurs shadow edges
     * between nodes: 33.5 % on demos/paper.ini where the map reads 1.4 %. */
    if (s->render.sun_grid) {
        gr_error_set(note, GR_OK,
                     "render.sun_visibility = grid: the sun's shadows blur between the volume "
                     "grid's nodes (34 %% off on demos/paper.ini, where map, the default, reads "
                     "1.4 %%) (docs/limits.md)");
        return 1;
    }
    return 0;
}

gr_status gr_transport_size(const gr_scene *scene, size_t *bytes, gr_error *err)
{
    tr_layout lo;
    gr_status st = layout(scene, &lo, err);
    *bytes = (st == GR_OK) ? lo.total : 0;
    return st;
}

gr_real gr_transport_open_blend(const gr_scene *s, const gr_mesh *mesh)
{
    gr_real h = GR_R(0.0), lo = GR_R(0.0), hi = GR_R(0.0), span = GR_R(0.0);
    uint32_t i = 0;
    (void)s;
    if (mesh == NULL || mesh->n_verts == 0 || mesh->n_tris == 0) {
        return GR_R(0.0); /* nothing occludes: the grids are the open water */
    }
    /* Rock H above the water hides the sky below the elevation atan(H /
     * D) from water D away: a share sin^2 of the sky's irradiance, times
     * the low Fresnel transmission near the horizon, about 5 % at D = 3 H
     * (docs/transport.md, "Past the grids"). Capped at the footprint's
     * larger side, so a tall cliff does not spread the grids thin. */
    lo = mesh->verts[0].x;
    hi = lo;
    for (i = 0; i < mesh->n_verts; i++) {
        h = gr_maxr(h, mesh->verts[i].y);
        lo = gr_minr(lo, gr_minr(mesh->verts[i].x, mesh->verts[i].z));
        hi = gr_maxr(hi, gr_maxr(mesh->verts[i].x, mesh->verts[i].z));
    }
    span = hi - lo;
    return gr_maxr(GR_R(1.0), gr_minr(GR_R(3.0) * h, span));
}

void gr_transport_extent(const gr_scene *s, const gr_mesh *mesh, gr_real ext[4])
{
    uint32_t i = 0;
    gr_real m = 0, reach = 0;
    if (!s->render.extent_auto) {
        for (i = 0; i < 4; i++) {
            ext[i] = s->render.extent[i];
        }
        return;
    }
    /* reach: how far sideways a refracted ray goes from the surface to the
     * floor at most (at the critical angle, tan = 1 / sqrt(n^2 - 1)): the
     * floor the camera sees through water at the grid's edge lies that
     * far beyond it. */
    reach = s->water.depth / gr_sqrtf(gr_maxr(GR_R(1e-6), (s->water.ior * s->water.ior) - 1.0f));
    if (s->cave.builtin) {
        /* The chamber (x within +-15 m, z from the entrance at 0 to the
         * back wall at -58) and the open water in front of the cliff
         * (docs/cave.md): 12 m, where the cliff's shadow changes the
         * light, or the floor's reach, whichever is more (16 m deep: 17.9
         * m; at the old 12 m the floor beyond read its edge values, and
         * the transmitted light was 1.4 % off against 1.1 %). */
        ext[0] = GR_R(-16.0);
        ext[1] = GR_R(-60.0);
        ext[2] = GR_R(16.0);
        ext[3] = gr_maxr(GR_R(12.0), reach);
        return;
    }
    if (mesh == NULL || mesh->n_verts == 0) {
        /* No occluder: every point sees the same; any extent serves. */
        ext[0] = ext[1] = GR_R(-16.0);
        ext[2] = ext[3] = GR_R(16.0);
        return;
    }
    ext[0] = ext[2] = mesh->verts[0].x;
    ext[1] = ext[3] = mesh->verts[0].z;
    for (i = 1; i < mesh->n_verts; i++) {
        ext[0] = gr_minr(ext[0], mesh->verts[i].x);
        ext[2] = gr_maxr(ext[2], mesh->verts[i].x);
        ext[1] = gr_minr(ext[1], mesh->verts[i].z);
        ext[3] = gr_maxr(ext[3], mesh->verts[i].z);
    }
    /* The water around the footprint, where the rock's shadow still falls
     * at the floor and where the floor seen through the water at the
     * footprint's edge lies: the floor's reach, and where the rock still
     * hides much of the sky (gr_transport_open_blend); never a flat box. */
    m = gr_maxr(GR_R(1.0), gr_maxr(reach, gr_transport_open_blend(s, mesh)));
    ext[0] -= m;
    ext[1] -= m;
    ext[2] += m;
    ext[3] += m;
}

gr_status gr_transport_init(gr_transport *tr, const gr_scene *s, const gr_mesh *mesh,
                            const gr_bvh *bvh, void *mem, size_t size, gr_error *err)
{
    tr_layout lo;
    gr_status st = GR_OK;
    gr_real ext[4];
    double hz[8];
    size_t n = 0;
    int l = 0, M = s->render.rays, d = 0;
    unsigned char *base = (unsigned char *)mem;

    st = layout(s, &lo, err);
    if (st != GR_OK) {
        return st;
    }
    if (mem == NULL || size < lo.total || ((uintptr_t)mem & 15u) != 0) {
        return gr_error_set(err, GR_EINVAL, "gr_transport_init: memory missing, short or misaligned");
    }
    tr->scene = s;
    tr->mesh = mesh;
    tr->bvh = bvh;
    gr_sun_init(&tr->sun, &s->sun);
    tr->bands = s->render.sh_bands;
    tr->nc = tr->bands * tr->bands;
    tr->sigma_t = gr_v3_add(s->water.sigma_a, s->water.sigma_s);
    tr->sigma_s = s->water.sigma_s;
    tr->g = s->water.g;
    tr->ior = s->water.ior;
    tr->depth = s->water.depth;
    tr->physical = !s->render.paper_interface;
    tr->underwater = !s->render.above_water_only;
    tr->multiple = s->render.multiple;
    /* The volume field falls with depth about as exp(-sigma_t depth s)
     * with s = 1 / cos(theta_w) in [1, 1.5] over the window, which linear
     * interpolation between depth levels overestimates (by 7 % in red at
     * 20 m with 8 levels). Stored times exp(+sigma_t VOL_S depth), the
     * field varies as exp(-sigma_t depth (s - VOL_S)) between levels,
     * several times less; the rate is capped so that the factor stays
     * below e^60 at the floor (float range, turbid water). */
    {
        gr_vec3 r = gr_v3_scale(tr->sigma_t, VOL_S);
        gr_real cap = GR_R(60.0) / gr_maxr(s->water.depth, GR_R(1e-3));
        tr->vol_rate = gr_v3(gr_minr(r.x, cap), gr_minr(r.y, cap), gr_minr(r.z, cap));
    }
    gr_transport_extent(s, mesh, ext);
    tr->x0 = ext[0];
    tr->z0 = ext[1];
    tr->x1 = ext[2];
    tr->z1 = ext[3];
    tr->fnx = s->render.floor_grid[0];
    tr->fnz = s->render.floor_grid[1];
    tr->vnx = s->render.volume_grid[0];
    tr->vnz = s->render.volume_grid[1];
    tr->vny = s->render.volume_grid[2];
    /* M = n_theta x n_phi strata with about twice as many azimuths as
     * polar steps (a hemisphere is 2 pi wide and pi / 2 high): the
     * largest divisor of M up to sqrt(M / 2). 3072 = 32 x 96. */
    tr->rays_theta = 1;
    for (d = 1; (2 * d * d) <= M; d++) {
        if (M % d == 0) {
            tr->rays_theta = d;
        }
    }
    tr->rays_phi = M / tr->rays_theta;
    tr->floor_e = (float *)(void *)(base + lo.off_floor);
    tr->vol_e = (float *)(void *)(base + lo.off_vol);
    tr->wall_node = tr->wall_fsub = tr->wall_vsub = NULL;
    tr->walls_ready = 0;
    tr->open_ready = 0;
    tr->open_blend = gr_transport_open_blend(s, mesh);
    if (lo.wall_b > 0) {
        size_t np = (size_t)(tr->fnx * tr->fnz) + (size_t)(tr->vnx * tr->vnz * tr->vny);
        tr->wall_node = base + lo.off_wall;
        tr->wall_fsub = tr->wall_node + np;
        tr->wall_vsub = tr->wall_fsub + ((size_t)(tr->fnx * tr->fnz) * GR_TR_WALL_FSUB);
        for (n = 0; n < (size_t)lo.wall_b; n++) {
            tr->wall_node[n] = 0xffu; /* every node in the water, every corner in sight */
        }
    }
    tr->sky_m = (gr_real *)(void *)(base + lo.off_skym);
    tr->gaunt = (gr_sh_gaunt_entryf *)(void *)(base + lo.off_gaunt);
    tr->sun_v = (lo.sun_f > 0) ? (float *)(void *)(base + lo.off_sun) : NULL;
    tr->sky_wt = (lo.wt_f > 0) ? (gr_real *)(void *)(base + lo.off_wt) : NULL;
    tr->gram = (double *)(void *)(base + lo.off_gram);
    tr->ms_nx = s->render.ms_grid[0];
    tr->ms_nz = s->render.ms_grid[1];
    tr->ms_ny = s->render.ms_grid[2];
    tr->ms_orders = s->render.ms_orders;
    tr->ms_j = tr->ms_floor = tr->ms_w = NULL;
    tr->ms_jc = tr->ms_jn = tr->ms_ec = tr->ms_en = tr->ms_t = tr->ms_tab = NULL;
    tr->ms_prim = NULL;
    tr->ms_conn = NULL;
    tr->ms_sub = NULL;
    tr->ms_cube = NULL;
    tr->ms_phase = 0;
    tr->ms_done = 0;
    if (lo.ms_v > 0) {
        float *m = (float *)(void *)(base + lo.off_ms);
        size_t k = 0, dv = (size_t)lo.ms_v * (3u * GR_TR_MS_D);
        tr->ms_j = m;
        tr->ms_floor = m + (size_t)lo.ms_v * (3u * GR_TR_MS_DIRS);
        tr->ms_w = tr->ms_floor + (size_t)lo.ms_f * 3u;
        tr->ms_jc = tr->ms_w + (size_t)lo.ms_v;
        tr->ms_jn = tr->ms_jc + dv;
        tr->ms_ec = tr->ms_jn + dv;
        tr->ms_en = tr->ms_ec + (size_t)lo.ms_v * 18u;
        tr->ms_t = tr->ms_en + (size_t)lo.ms_v * 18u;
        tr->ms_prim = (int32_t *)(void *)(tr->ms_t + (size_t)lo.ms_v * (2u * GR_TR_MS_D));
        tr->ms_conn = (uint32_t *)(void *)(tr->ms_prim + (size_t)lo.ms_v * GR_TR_MS_D);
        tr->ms_sub = (uint8_t *)(void *)(tr->ms_conn + (size_t)lo.ms_v);
        tr->ms_cube = (float *)(void *)(tr->ms_sub + (size_t)lo.ms_v * GR_TR_MS_SUBCELLS);
        tr->ms_tab = tr->ms_cube + (size_t)lo.ms_v * 18u;
        for (k = 0; k < (size_t)ms_floats(&lo); k++) {
            m[k] = 0.0f;
        }
        gr__tr_ms_views(tr);
    }
    for (n = 0; n < lo.off_gaunt; n++) {
        base[n] = 0;
    }
    for (l = 0; l < 3 * GR_TR_MAX_COEFFS; l++) {
        tr->sky_w[l] = GR_R(0.0);
    }
    st = gr_sh_gaunt_build(tr->bands, (gr_sh_gaunt_entry *)(void *)(base + lo.off_gaunt_d),
                           (size_t)lo.n_gaunt, &n, err);
    if (st != GR_OK) {
        return st;
    }
    gr_sh_gaunt_compact((const gr_sh_gaunt_entry *)(void *)(base + lo.off_gaunt_d), n, tr->gaunt);
    tr->n_gaunt = n;
    gr_sh_zonal_hg(tr->bands, (double)tr->g, hz);
    for (l = 0; l < 8; l++) {
        tr->hg_zonal[l] = (l < tr->bands) ? (gr_real)hz[l] : GR_R(0.0);
    }
    /* The refracted sun (eq. 6 and 10). Its beam narrows by
     * cos(theta) / cos(theta') entering the water (the physical form);
     * the paper keeps T L_sun. */
    tr->sun_up = (tr->sun.dir.y > GR_R(1e-6));
    tr->sun_w = gr_v3(0.0f, 1.0f, 0.0f);
    tr->sun_e = gr_v3(0.0f, 0.0f, 0.0f);
    if (tr->sun_up) {
        gr_real t = 0;
        tr->sun_w = gr__tr_water_dir(tr, tr->sun.dir);
        t = GR_R(1.0) - gr_fresnel_dielectric(tr->sun.dir.y, tr->ior);
        if (tr->physical) {
            t *= tr->sun.dir.y / tr->sun_w.y;
        }
        tr->sun_e = gr_v3_scale(tr->sun.irradiance, t);
    }
    /* The disc: its radiometry stays that of the centre direction (T, the
     * beam's narrowing and its path length vary by well under a per cent
     * across a few degrees); what the disc changes is how much of it a
     * point sees past the rock (gr_transport_sun_visible). */
    tr->sun_s2 = GR_R(0.0);
    tr->sun_du = gr_v3(1.0f, 0.0f, 0.0f);
    tr->sun_dv = gr_v3(0.0f, 0.0f, 1.0f);
    if (tr->sun_up && tr->sun.cos_radius < GR_R(1.0)) {
        gr_vec3 up = (gr_absr(tr->sun.dir.y) < GR_R(0.9)) ? gr_v3(0.0f, 1.0f, 0.0f)
                                                          : gr_v3(1.0f, 0.0f, 0.0f);
        tr->sun_s2 = GR_R(0.5) * (GR_R(1.0) - tr->sun.cos_radius);
        tr->sun_du = gr_v3_normalize(gr_v3_cross(up, tr->sun.dir));
        tr->sun_dv = gr_v3_cross(tr->sun.dir, tr->sun_du);
    }
    gr__tr_sun_pattern(tr);
    /* The sun map covers the grids' extent grown by the refracted sun's
     * horizontal travel from the floor to the surface, so every point
     * under the extent finds its surface point in it. */
    tr->sun_map = (lo.smap_f > 0 && tr->sun_up) ? (uint16_t *)(void *)(base + lo.off_smap) : NULL;
    tr->sun_map_ready = 0;
    {
        gr_real mx = gr_absr(tr->depth * tr->sun_w.x / tr->sun_w.y) + GR_R(0.5);
        gr_real mz = gr_absr(tr->depth * tr->sun_w.z / tr->sun_w.y) + GR_R(0.5);
        tr->sm_x0 = tr->x0 - mx;
        tr->sm_z0 = tr->z0 - mz;
        tr->sm_dx = (tr->x1 - tr->x0 + GR_R(2.0) * mx) / (gr_real)GR_TR_SUN_MAP;
        tr->sm_dz = (tr->z1 - tr->z0 + GR_R(2.0) * mz) / (gr_real)GR_TR_SUN_MAP;
        /* The depth code's unit: the codes span twice the path down to
         * the grids' floor (and a metre more), where every point the
         * steps ask about lies, so a point falls in its texel's band (and
         * is traced) only within about 2 (depth + 1) / sun_w.y / 65534 of
         * the rock. The answers do not depend on it, only how often a
         * step is traced. */
        tr->sm_unit = (tr->sun_up && tr->sun_w.y > GR_R(0.0))
                          ? (GR_R(2.0) * (tr->depth + GR_R(1.0)) / tr->sun_w.y) /
                                (gr_real)(SM_FAR - 1u)
                          : GR_R(1.0);
    }
    gr_error_clear(err);
    return GR_OK;
}

uint32_t gr_transport_points(const gr_transport *tr)
{
    return (uint32_t)((tr->fnx * tr->fnz) + (tr->vnx * tr->vnz * tr->vny));
}

/* The channel c of a vector. */
static gr_real ch(gr_vec3 v, int c) { return (c == 0) ? v.x : ((c == 1) ? v.y : v.z); }

gr_vec3 gr__tr_item_pos(const gr_transport *tr, uint32_t i, int *is_floor)
{
    uint32_t nf = (uint32_t)(tr->fnx * tr->fnz);
    if (i < nf) {
        *is_floor = 1;
        return gr_v3(gr__tr_lerp(tr->x0, tr->x1, (int)(i % (uint32_t)tr->fnx), tr->fnx), -tr->depth,
                     gr__tr_lerp(tr->z0, tr->z1, (int)(i / (uint32_t)tr->fnx), tr->fnz));
    }
    i -= nf;
    *is_floor = 0;
    {
        uint32_t plane = (uint32_t)(tr->vnx * tr->vnz);
        uint32_t k = i / plane, r = i % plane;
        return gr_v3(gr__tr_lerp(tr->x0, tr->x1, (int)(r % (uint32_t)tr->vnx), tr->vnx),
                     -tr->depth * (gr_real)k / (gr_real)(tr->vny - 1),
                     gr__tr_lerp(tr->z0, tr->z1, (int)(r / (uint32_t)tr->vnx), tr->vnz));
    }
}

/* The field of point p (is_floor: the floor's), keyed by i, into out
 * (3 * nc floats). */
static void point_field(const gr_transport *tr, uint32_t i, gr_vec3 p, int is_floor, float *out)
{
    int nc = tr->nc, nt = tr->rays_theta, np = tr->rays_phi, M = nt * np, j = 0, k = 0;
    double acc[3 * GR_TR_MAX_COEFFS];
    gr_real y[GR_TR_MAX_COEFFS];
    uint64_t key = gr_hash64(((uint64_t)tr->scene->render.seed << 32) ^ 0x7472616e73ull);
    for (k = 0; k < 3 * nc; k++) {
        acc[k] = 0.0;
    }
    for (j = 0; j < M; j++) {
        uint64_t h = gr_hash64(gr_hash64(key + i) + (uint64_t)j);
        gr_vec3 a = gr__tr_stratum_dir(j, nt, np, h);
        gr_real ca = a.y;
        gr_vec3 w = gr__tr_water_dir(tr, a);
        gr_vec3 e = gr_transport_path(tr, p, w, NULL);
        /* Uniform in the air's solid angle: each ray weighs 2 pi / M
         * there, times the Jacobian to the water's solid angle. */
        double wt = (2.0 * 3.14159265358979323846 / (double)M) * (double)ca /
                    ((double)tr->ior * (double)tr->ior * (double)w.y);
        if (is_floor) {
            wt *= (double)w.y; /* n_P . w' with n_P = up (eq. 8) */
        }
        if (e.x == GR_R(0.0) && e.y == GR_R(0.0) && e.z == GR_R(0.0)) {
            continue;
        }
        gr_sh_eval_f(tr->bands, w, y);
        for (k = 0; k < nc; k++) {
            double yk = (double)y[k] * wt;
            acc[k] += (double)e.x * yk;
            acc[nc + k] += (double)e.y * yk;
            acc[(2 * nc) + k] += (double)e.z * yk;
        }
    }
    if (!is_floor) {
        /* Stored with the mean attenuation from the surface taken
         * out (see vol_rate), put back exactly along the view ray. */
        int c = 0;
        for (c = 0; c < 3; c++) {
            double f = gr_exp((double)ch(tr->vol_rate, c) * (double)(-p.y));
            for (k = 0; k < nc; k++) {
                acc[(c * nc) + k] *= f;
            }
        }
    }
    for (k = 0; k < 3 * nc; k++) {
        out[k] = (float)acc[k];
    }
}

void gr_transport_precompute(gr_transport *tr, uint32_t i0, uint32_t i1)
{
    uint32_t i = 0, n = gr_transport_points(tr), nf = (uint32_t)(tr->fnx * tr->fnz);
    size_t m = 3u * (size_t)tr->nc;
    for (i = i0; i < i1 && i < n; i++) {
        int is_floor = 0;
        gr_vec3 p = gr__tr_item_pos(tr, i, &is_floor);
        point_field(tr, i, p, is_floor,
                    is_floor ? &tr->floor_e[(size_t)i * m] : &tr->vol_e[(size_t)(i - nf) * m]);
    }
}

void gr_transport_open(gr_transport *tr)
{
    /* the same rays with no rock: a floor point and a column of volume
     * points, keyed past every grid point */
    gr_transport bare = *tr;
    uint32_t n = gr_transport_points(tr), k = 0;
    uint32_t nv = (uint32_t)(tr->vnx * tr->vnz * tr->vny);
    size_t m = 3u * (size_t)tr->nc;
    if (tr->open_blend <= GR_R(0.0)) {
        return;
    }
    bare.mesh = NULL;
    bare.bvh = NULL;
    point_field(&bare, n, gr_v3(tr->x1, -tr->depth, tr->z1), 1,
                &tr->floor_e[(size_t)(tr->fnx * tr->fnz) * m]);
    for (k = 0; k < (uint32_t)tr->vny; k++) {
        gr_vec3 p = gr_v3(tr->x1, -tr->depth * (gr_real)k / (gr_real)(tr->vny - 1), tr->z1);
        point_field(&bare, n + 1u + k, p, 0, &tr->vol_e[(size_t)(nv + k) * m]);
    }
    tr->open_ready = 1;
}

void gr_transport_sun_grid(gr_transport *tr, uint32_t i0, uint32_t i1)
{
    uint32_t i = 0, nf = (uint32_t)(tr->fnx * tr->fnz);
    uint32_t n = (uint32_t)(tr->vnx * tr->vnz * tr->vny);
    for (i = i0; tr->sun_v != NULL && i < i1 && i < n; i++) {
        int is_floor = 0;
        gr_vec3 p = gr__tr_item_pos(tr, nf + i, &is_floor);
        tr->sun_v[i] = (float)gr_transport_sun_visible(tr, p);
    }
}


/* The lower end of code k's band: (k - 1) units, increasing in k (k and
 * k - 1 are exact in float, and a product by a positive unit rounds
 * monotonically). */
static gr_real sm_low(const gr_transport *tr, uint32_t k)
{
    return (gr_real)(k - 1u) * tr->sm_unit;
}

/* The exact distance from texel (r, c)'s surface point down the refracted
 * sun to the first rock (FLT_MAX: none), the air above it taken as clear:
 * the water segment of path_clear. */
static float sm_depth(const gr_transport *tr, uint32_t r, uint32_t c)
{
    gr_real z = tr->sm_z0 + (tr->sm_dz * (GR_R(r) + GR_R(0.5)));
    gr_real x = tr->sm_x0 + (tr->sm_dx * (GR_R(c) + GR_R(0.5)));
    gr_hit h;
    if (tr->underwater &&
        gr__tr_closest(tr, gr_v3(x, GR_R(0.0), z), gr_v3_scale(tr->sun_w, GR_R(-1.0)), GR_TR_FAR,
                       &h)) {
        return (float)h.t;
    }
    return FLT_MAX;
}

/* The code of an unblocked texel whose exact distance is t >= 0: the k
 * with sm_low(k) <= t < sm_low(k + 1), found from t / unit and then
 * corrected by the very sm_low the lookup compares with. */
static uint16_t sm_code(const gr_transport *tr, float t)
{
    gr_real q = t / tr->sm_unit;
    uint32_t k = (q < (gr_real)(SM_FAR - 1u)) ? 1u + (uint32_t)q : SM_FAR;
    while (k > 1u && sm_low(tr, k) > t) {
        k--;
    }
    while (k < SM_FAR && sm_low(tr, k + 1u) <= t) {
        k++;
    }
    return (uint16_t)k;
}

void gr_transport_sun_map(gr_transport *tr, uint32_t r0, uint32_t r1)
{
    uint32_t r = 0, c = 0;
    for (r = r0; tr->sun_map != NULL && r < r1 && r < (uint32_t)GR_TR_SUN_MAP; r++) {
        gr_real z = tr->sm_z0 + (tr->sm_dz * (GR_R(r) + GR_R(0.5)));
        for (c = 0; c < (uint32_t)GR_TR_SUN_MAP; c++) {
            gr_real x = tr->sm_x0 + (tr->sm_dx * (GR_R(c) + GR_R(0.5)));
            uint16_t *o = &tr->sun_map[((size_t)r * GR_TR_SUN_MAP) + c];
            /* the same two segments as path_clear: the air above the
             * surface point, then the water below it */
            if (gr__tr_occluded(tr, gr_v3(x, GR_TR_EPS, z), tr->sun.dir, GR_TR_FAR)) {
                *o = (uint16_t)SM_BLOCKED;
            } else {
                float t = sm_depth(tr, r, c);
                /* a hit's t is never negative; if it were, l < t never
                 * holds for the l >= 0 asked about, as for blocked */
                *o = (t >= 0.0f) ? sm_code(tr, t) : (uint16_t)SM_BLOCKED;
            }
        }
    }
}

/* The sun map's answer for p (under the water): 1 visible, 0 not, -1
 * outside the map (then the caller traces). */
static int sun_map_at(const gr_transport *tr, gr_vec3 p)
{
    gr_real l = -p.y / tr->sun_w.y;
    gr_real x = p.x + (tr->sun_w.x * l), z = p.z + (tr->sun_w.z * l);
    gr_real u = (x - tr->sm_x0) / tr->sm_dx, v = (z - tr->sm_z0) / tr->sm_dz;
    uint32_t k = 0, iu = 0, iv = 0;
    if (!(u >= GR_R(0.0) && v >= GR_R(0.0) && u < (gr_real)GR_TR_SUN_MAP &&
          v < (gr_real)GR_TR_SUN_MAP)) {
        return -1;
    }
    iu = (uint32_t)(int)u;
    iv = (uint32_t)(int)v;
    k = tr->sun_map[((size_t)iv * GR_TR_SUN_MAP) + (size_t)iu];
    if (k == SM_BLOCKED) {
        return 0;
    }
    if (l < sm_low(tr, k)) {
        return 1;
    }
    if (k < SM_FAR && l >= sm_low(tr, k + 1u)) {
        return 0;
    }
    /* within the band: the texel's exact distance decides */
    return (l < sm_depth(tr, iv, iu)) ? 1 : 0;
}

uint32_t gr_transport_sun_signature(const gr_transport *tr, gr_vec3 x, gr_vec3 d)
{
    gr_vec3 wv;
    gr_real exit = 0, len = 0;
    uint32_t sig = 1u; /* nonzero: a signature was taken */
    int k = 0, map = tr->sun_map_ready && tr->sun_v == NULL;
    if (!tr->sun_up) {
        return 0u;
    }
    x.y = GR_R(0.0);
    if (!gr__tr_view(tr, d, &wv, &exit, &len)) {
        return 0u;
    }
    /* the map's answer (-1, 0, 1) at 4 midpoints of the ray to the floor
     * plane and at its end, 2 bits each; with no map (the sun traced, or
     * the paper's occlusion above the water only) a ray of the disc's
     * centre at 2 midpoints and at the end */
    for (k = 0; k <= 4; k++) {
        gr_real l = (k < 4) ? (len * ((gr_real)k + GR_R(0.5)) / GR_R(4.0)) : len;
        gr_vec3 p = gr_v3_madd(x, wv, l);
        int v = 0;
        p.y = gr_minr(p.y, -GR_TR_EPS);
        if (map) {
            v = sun_map_at(tr, p) + 1;
        } else if (k == 1 || k == 3 || k == 4) {
            v = gr_transport_sun_dir_visible(tr, p, 0) ? 2 : 1;
        }
        sig |= (uint32_t)v << (2 * k + 1);
    }
    /* and at the floor two opposite points of the disc's rim: a penumbra
     * the disc's centre does not see (the floor's sun is the disc's
     * visible fraction). With the map, its answer at the point whose
     * centre ray meets the surface where the rim's ray from the floor
     * does (the two parallel in the water but for the disc's 0.2 degrees:
     * a signature, not the light); without, traced. */
    if (tr->sun_s2 > GR_R(0.0)) {
        gr_vec3 p = gr_v3_madd(x, wv, len);
        int j = 0;
        p.y = gr_minr(p.y, -GR_TR_EPS);
        for (j = 0; j <= 2; j += 2) {
            gr_vec3 a = tr->sun_pat_w[j], q = p;
            int v = 0;
            if (!(a.y > GR_R(1e-6))) {
                continue;
            }
            if (map) {
                q.x += -p.y * ((a.x / a.y) - (tr->sun_w.x / tr->sun_w.y));
                q.z += -p.y * ((a.z / a.y) - (tr->sun_w.z / tr->sun_w.y));
                v = sun_map_at(tr, q) + 1;
            } else {
                v = gr_transport_sun_dir_visible(tr, p, j) ? 2 : 1;
            }
            sig |= (uint32_t)v << (11 + j);
        }
    }
    return sig;
}

/* The view direction under the water of scattering-table node (i, j):
 * its horizontal part on a square grid over the disc of refracted view
 * directions (radius 1/n, the critical angle's sine), clamped to it. */
static gr_vec3 table_dir(const gr_transport *tr, int i, int j)
{
    gr_real s = GR_R(1.0) / tr->ior, n1 = (gr_real)(GR_TR_TABLE - 1);
    gr_real qx = GR_R(-1.0) + (GR_R(2.0) * (gr_real)i / n1);
    gr_real qz = GR_R(-1.0) + (GR_R(2.0) * (gr_real)j / n1);
    gr_real q2 = (qx * qx) + (qz * qz);
    if (q2 > GR_R(1.0)) {
        gr_real f = GR_R(1.0) / gr_sqrtf(q2);
        qx *= f;
        qz *= f;
        q2 = GR_R(1.0);
    }
    return gr_v3(qx * s, -gr_sqrtf(GR_R(1.0) - (q2 * s * s)), qz * s);
}

/* LDL^T of the symmetric n x n matrix a (row-major, lower triangle
 * read), in place: L below the diagonal (unit diagonal implied), D on it.
 * No square roots, so no libm and the same bits everywhere. */
static void ldl_factor(double *a, int n)
{
    int i = 0, j = 0, k = 0;
    for (j = 0; j < n; j++) {
        double d = a[(j * n) + j];
        for (k = 0; k < j; k++) {
            d -= a[(j * n) + k] * a[(j * n) + k] * a[(k * n) + k];
        }
        a[(j * n) + j] = d;
        for (i = j + 1; i < n; i++) {
            double v = a[(i * n) + j];
            for (k = 0; k < j; k++) {
                v -= a[(i * n) + k] * a[(j * n) + k] * a[(k * n) + k];
            }
            a[(i * n) + j] = v / d;
        }
    }
}

/* x = A^-1 x with A factored by ldl_factor. */
static void ldl_solve(const double *a, int n, double *x)
{
    int i = 0, k = 0;
    for (i = 0; i < n; i++) {
        for (k = 0; k < i; k++) {
            x[i] -= a[(i * n) + k] * x[k];
        }
    }
    for (i = 0; i < n; i++) {
        x[i] /= a[(i * n) + i];
    }
    for (i = n; i-- > 0;) {
        for (k = i + 1; k < n; k++) {
            x[i] -= a[(k * n) + i] * x[k];
        }
    }
}

/* Replaces each channel's nc coefficients at v by the fit: A^-1 v. */
static void fit_coeffs(const gr_transport *tr, gr_real *v)
{
    int c = 0, k = 0, nc = tr->nc;
    double x[GR_TR_MAX_COEFFS];
    for (c = 0; c < 3; c++) {
        for (k = 0; k < nc; k++) {
            x[k] = (double)v[(c * nc) + k];
        }
        ldl_solve(tr->gram, nc, x);
        for (k = 0; k < nc; k++) {
            v[(c * nc) + k] = (gr_real)x[k];
        }
    }
}

/* ---- the sky's coefficients: a fit over the Snell window ----
 *
 * The fields E_f and E_v are zero outside the critical cone (no sky light
 * comes from there), so the sky function S' may be anything there without
 * changing the exact integral of S' E. Its SH dot product does change:
 * with S' projected as zero outside, the window's edge is a step in both
 * factors, and four bands of a step lose 4-14 % of the light in open
 * water. So S' is not projected but fitted: its coefficients are those of
 * the band-limited function G closest to S' in the least-squares sense
 * OVER THE WINDOW ONLY (G is free outside it). Then sum_k E_k G_k is the
 * integral of E G exactly (G is in the span), and G = S' on the window up
 * to the fit's residual: a constant sky is fitted exactly, a smooth one to
 * a fraction of a per cent, and a field that is only a sliver of the
 * window (under the rock) is weighed against the right sky there too.
 * The fit is G = A^-1 b, with b the plain projection over the window and
 * A_ij = integral over the window of y_i y_j (the Gram matrix, positive
 * definite: no polynomial vanishes on an open cap), factored once per
 * sky. The same for the table's product S' rho. The paper's triple
 * product keeps the plain projection (its Gaunt product assumes it). */

/* W_c,k(w_v) = integral S'_c(w) rho(w . w_v) y_k(w) dw at every node: the
 * sky and the exact phase function together, projected on the basis the
 * volume field E_v is in, then fitted over the window (above). Eq. 11 is
 * then exact up to the fit's residual (the paper's triple product also
 * truncates rho, which for sea water's forward peak, g ~ 0.9, is far from
 * band-limited). A midpoint rule of 64 x 128 cells over the air's
 * hemisphere, each direction's sky, basis and weight computed once and
 * spread over every node, summed in a fixed order. */
static void scatter_table(gr_transport *tr, const gr_sky *sky)
{
    const int nt = 64, np = 128, nodes = GR_TR_TABLE * GR_TR_TABLE;
    int a = 0, b = 0, k = 0, q = 0, nc = tr->nc;
    gr_real da = (GR_R(1.0) / (gr_real)nt) * (GR_R(2.0) * GR_PIF / (gr_real)np);
    gr_vec3 wvs[GR_TR_TABLE * GR_TR_TABLE];
    for (q = 0; q < nodes; q++) {
        wvs[q] = table_dir(tr, q % GR_TR_TABLE, q / GR_TR_TABLE);
    }
    for (k = 0; k < nodes * 3 * nc; k++) {
        tr->sky_wt[k] = GR_R(0.0);
    }
    for (a = 0; a < nt; a++) {
        gr_real ca = (GR_R(a) + GR_R(0.5)) / (gr_real)nt;
        gr_real sa = gr_sqrtf(GR_R(1.0) - (ca * ca));
        for (b = 0; b < np; b++) {
            gr_real phi = GR_R(2.0) * GR_PIF * (GR_R(b) + GR_R(0.5)) / (gr_real)np;
            gr_vec3 ad = gr_v3(sa * gr_cosf(phi), ca, sa * gr_sinf(phi));
            gr_vec3 w = gr__tr_water_dir(tr, ad);
            gr_vec3 L = gr_sky_radiance(sky, ad);
            gr_real base = da * ca / (tr->ior * tr->ior * w.y), y[GR_TR_MAX_COEFFS];
            gr_real ly[3 * GR_TR_MAX_COEFFS];
            gr_sh_eval_f(tr->bands, w, y);
            for (k = 0; k < nc; k++) {
                ly[k] = L.x * y[k] * base;
                ly[nc + k] = L.y * y[k] * base;
                ly[(2 * nc) + k] = L.z * y[k] * base;
            }
            for (q = 0; q < nodes; q++) {
                gr_real f = gr_transport_phase(tr, gr_v3_dot(w, wvs[q]));
                gr_real *out = &tr->sky_wt[(size_t)q * 3u * (size_t)nc];
                for (k = 0; k < 3 * nc; k++) {
                    out[k] += ly[k] * f;
                }
            }
        }
    }
    for (q = 0; q < nodes; q++) {
        fit_coeffs(tr, &tr->sky_wt[(size_t)q * 3u * (size_t)nc]);
    }
}

/* The table's W at the view direction wv (bilinear between nodes). */
static void table_at(const gr_transport *tr, gr_vec3 wv, gr_real *out)
{
    gr_real s = GR_R(1.0) / tr->ior, n1 = (gr_real)(GR_TR_TABLE - 1);
    gr_real tx = ((wv.x / s) + GR_R(1.0)) * GR_R(0.5) * n1;
    gr_real tz = ((wv.z / s) + GR_R(1.0)) * GR_R(0.5) * n1;
    int ix = 0, iz = 0, k = 0, m = 3 * tr->nc;
    gr_real fx = 0, fz = 0;
    const gr_real *a, *b, *c, *d;
    tx = gr_clampr(tx, GR_R(0.0), n1);
    tz = gr_clampr(tz, GR_R(0.0), n1);
    ix = (int)tx;
    iz = (int)tz;
    if (ix > GR_TR_TABLE - 2) {
        ix = GR_TR_TABLE - 2;
    }
    if (iz > GR_TR_TABLE - 2) {
        iz = GR_TR_TABLE - 2;
    }
    fx = tx - (gr_real)ix;
    fz = tz - (gr_real)iz;
    a = &tr->sky_wt[(size_t)((iz * GR_TR_TABLE) + ix) * (size_t)m];
    b = a + m;
    c = a + ((size_t)GR_TR_TABLE * (size_t)m);
    d = c + m;
    for (k = 0; k < m; k++) {
        gr_real lo = a[k] + (fx * (b[k] - a[k]));
        gr_real hi = c[k] + (fx * (d[k] - c[k]));
        out[k] = lo + (fz * (hi - lo));
    }
}

void gr_transport_set_sky(gr_transport *tr, const gr_sky *sky)
{
    /* A midpoint rule over the air's hemisphere in (cos theta, phi):
     * S'_k = integral L_sky(a) y_k(w(a)) (dw / da) da. (The n^2 of the
     * physical form is inside the fields, with T: gr_transport_path.)
     * The integrand is smooth in a (the sky is; the map a -> w is smooth
     * on the open hemisphere), so 128 x 256 cells are ample for 8 bands. */
    const int nt = 128, np = 256;
    int i = 0, j = 0, k = 0, c = 0, nc = tr->nc;
    double acc[3 * GR_TR_MAX_COEFFS], irr[3] = {0.0, 0.0, 0.0};
    gr_real y[GR_TR_MAX_COEFFS];
    double da = (1.0 / (double)nt) * (2.0 * 3.14159265358979323846 / (double)np);

    for (k = 0; k < 3 * nc; k++) {
        acc[k] = 0.0;
    }
    for (k = 0; k < nc * nc; k++) {
        tr->gram[k] = 0.0;
    }
    for (i = 0; i < nt; i++) {
        gr_real ca = (GR_R(i) + GR_R(0.5)) / (gr_real)nt;
        gr_real sa = gr_sqrtf(GR_R(1.0) - (ca * ca));
        for (j = 0; j < np; j++) {
            gr_real phi = GR_R(2.0) * GR_PIF * (GR_R(j) + GR_R(0.5)) / (gr_real)np;
            gr_vec3 a = gr_v3(sa * gr_cosf(phi), ca, sa * gr_sinf(phi));
            gr_vec3 w = gr__tr_water_dir(tr, a);
            gr_vec3 L = gr_sky_radiance(sky, a);
            double jac = da * (double)ca /
                         ((double)tr->ior * (double)tr->ior * (double)w.y);
            irr[0] += (double)L.x * da * (double)ca;
            irr[1] += (double)L.y * da * (double)ca;
            irr[2] += (double)L.z * da * (double)ca;
            gr_sh_eval_f(tr->bands, w, y);
            for (k = 0; k < nc; k++) {
                int q = 0;
                for (q = 0; q <= k; q++) {
                    tr->gram[(k * nc) + q] += (double)y[k] * (double)y[q] * jac;
                }
            }
            for (k = 0; k < nc; k++) {
                double yk = (double)y[k] * jac;
                acc[k] += (double)L.x * yk;
                acc[nc + k] += (double)L.y * yk;
                acc[(2 * nc) + k] += (double)L.z * yk;
            }
        }
    }
    tr->sky_irr = gr_v3((gr_real)irr[0], (gr_real)irr[1], (gr_real)irr[2]);
    for (k = 0; k < 3 * nc; k++) {
        tr->sky_w[k] = (gr_real)acc[k];
    }
    for (c = 0; c < 3; c++) {
        gr_sh_product_matrixf(tr->gaunt, tr->n_gaunt, tr->bands, &tr->sky_w[c * nc],
                              &tr->sky_m[(size_t)c * (size_t)nc * (size_t)nc]);
    }
    {
        /* A ridge of 1e-6 of the largest diagonal term: over the Snell
         * window's cap the SH functions are nearly dependent from 5 or 6
         * bands on (the Gram matrix's condition number grows without
         * bound), and the fit amplified the small mismatch between this
         * quadrature and the scattering table's: 6 bands read 18 % in the
         * open sea's scattered sky light where 4 read 5.8 % (the
         * reference's noise). With the ridge 6 bands read 5.8 %; 4 bands
         * move by under 1e-4 relative. */
        double dmax = 0.0;
        for (k = 0; k < nc; k++) {
            dmax = (tr->gram[(k * nc) + k] > dmax) ? tr->gram[(k * nc) + k] : dmax;
        }
        for (k = 0; k < nc; k++) {
            tr->gram[(k * nc) + k] += 1e-6 * dmax;
        }
    }
    ldl_factor(tr->gram, nc);
    fit_coeffs(tr, tr->sky_w);
    if (tr->sky_wt != NULL) {
        scatter_table(tr, sky);
    }
    tr->ms_done = 0; /* the multiple-scattering grid is per sky */
    tr->ms_phase = 0;
}

static uint64_t fnv_real(uint64_t h, gr_real x) { return gr_hash_f32(h, x); }

static uint64_t fnv_int(uint64_t h, int64_t x) { return gr_hash_u64(h, (uint64_t)x); }

uint64_t gr_transport_key(const gr_transport *tr)
{
    uint64_t h = GR_HASH_INIT;
    uint32_t i = 0;
    h = fnv_int(h, TR_KEY_VERSION);
    h = fnv_int(h, (int64_t)sizeof(gr_real));
    if (tr->mesh != NULL) {
        h = fnv_int(h, tr->mesh->n_verts);
        h = fnv_int(h, tr->mesh->n_tris);
        for (i = 0; i < tr->mesh->n_verts; i++) {
            h = fnv_real(h, tr->mesh->verts[i].x);
            h = fnv_real(h, tr->mesh->verts[i].y);
            h = fnv_real(h, tr->mesh->verts[i].z);
        }
        for (i = 0; i < 3u * tr->mesh->n_tris; i++) {
            h = fnv_int(h, tr->mesh->idx[i]);
        }
    }
    h = fnv_real(h, tr->sigma_t.x);
    h = fnv_real(h, tr->sigma_t.y);
    h = fnv_real(h, tr->sigma_t.z);
    h = fnv_real(h, tr->ior);
    h = fnv_real(h, tr->depth);
    h = fnv_real(h, tr->x0);
    h = fnv_real(h, tr->z0);
    h = fnv_real(h, tr->x1);
    h = fnv_real(h, tr->z1);
    h = fnv_int(h, tr->fnx);
    h = fnv_int(h, tr->fnz);
    h = fnv_int(h, tr->vnx);
    h = fnv_int(h, tr->vnz);
    h = fnv_int(h, tr->vny);
    h = fnv_int(h, tr->rays_theta * tr->rays_phi);
    h = fnv_int(h, tr->bands);
    h = fnv_int(h, (int64_t)tr->scene->render.seed);
    h = fnv_int(h, tr->physical);
    h = fnv_int(h, tr->underwater);
    h = fnv_int(h, tr->rays_theta);
    return h;
}

/* ---- the per-pixel fast path ---- */

/* How far past the grids' extent (x, z) lies, as a share of the blend
 * distance: 0 inside, 1 where the open water's fields hold alone. */
static gr_real open_share(const gr_transport *tr, gr_real x, gr_real z)
{
    gr_real d = gr_maxr(gr_maxr(tr->x0 - x, x - tr->x1), gr_maxr(tr->z0 - z, z - tr->z1));
    if (!tr->open_ready || !(d > GR_R(0.0))) {
        return GR_R(0.0);
    }
    return gr_minr(GR_R(1.0), d / tr->open_blend);
}

/* out (m values, the edge's) moved toward the open water's (o) past the
 * extent. */
static void open_blend(const gr_transport *tr, gr_real x, gr_real z, int m, const float *o,
                       gr_real *out)
{
    gr_real t = open_share(tr, x, z);
    int k = 0;
    for (k = 0; k < m && t > GR_R(0.0); k++) {
        out[k] += t * (o[k] - out[k]);
    }
}

static void floor_interp(const gr_transport *tr, gr_real x, gr_real z, gr_real *out)
{
    int ix = 0, iz = 0, k = 0, m = 3 * tr->nc;
    gr_real fx = 0, fz = 0;
    const float *a, *b, *c, *d;
    gr__tr_cell(x, tr->x0, tr->x1, tr->fnx, &ix, &fx);
    gr__tr_cell(z, tr->z0, tr->z1, tr->fnz, &iz, &fz);
    a = &tr->floor_e[(size_t)((iz * tr->fnx) + ix) * (size_t)m];
    b = a + m;
    c = a + ((size_t)tr->fnx * (size_t)m);
    d = c + m;
    if (tr->walls_ready) {
        /* a cell a wall cuts: the corners the point's sub-cell sees */
        uint8_t mask = gr__tr_wall_fmask(tr, ix, iz, fx, fz);
        if (mask != 0x0fu) {
            uint32_t i0 = (uint32_t)((iz * tr->fnx) + ix);
            uint32_t idx[4] = {i0, i0 + 1u, i0 + (uint32_t)tr->fnx, i0 + (uint32_t)tr->fnx + 1u};
            gr_real w[4] = {(GR_R(1.0) - fx) * (GR_R(1.0) - fz), fx * (GR_R(1.0) - fz),
                            (GR_R(1.0) - fx) * fz, fx * fz};
            if (mask == 0u) {
                mask = gr__tr_wall_trace(tr, gr_v3(x, -tr->depth, z), idx, 4);
            }
            (void)gr__tr_wall_weights(tr, idx, w, 4, mask);
            for (k = 0; k < m; k++) {
                out[k] = (w[0] * a[k]) + (w[1] * b[k]) + (w[2] * c[k]) + (w[3] * d[k]);
            }
            open_blend(tr, x, z, m, &tr->floor_e[(size_t)(tr->fnx * tr->fnz) * (size_t)m], out);
            return;
        }
    }
    for (k = 0; k < m; k++) {
        gr_real lo = a[k] + (fx * (b[k] - a[k]));
        gr_real hi = c[k] + (fx * (d[k] - c[k]));
        out[k] = lo + (fz * (hi - lo));
    }
    open_blend(tr, x, z, m, &tr->floor_e[(size_t)(tr->fnx * tr->fnz) * (size_t)m], out);
}

/* The integral of e^{-k l} over the march's equal steps, by recurrence:
 * over step s it is e^{-k s dl} (1 - e^{-k dl}) / k = q_s w with
 * q_{s+1} = q_s e^{-k dl}, so a ray needs one exponential a channel where
 * the direct form took two a step (the small-k form, the midpoint, as
 * exp(-k mid) dl, for k dl < 1e-4). */
typedef struct seg_rec {
    gr_real q, r, w;
} seg_rec;

static void seg_rec_init(seg_rec *sr, gr_real k, gr_real dl)
{
    sr->q = GR_R(1.0);
    sr->r = gr_expf(-k * dl);
    sr->w = (k * dl < GR_R(1e-4)) ? dl * gr_expf(-GR_R(0.5) * k * dl) : (GR_R(1.0) - sr->r) / k;
}

/* This step's integral, and on to the next step. */
static gr_real seg_rec_next(seg_rec *sr)
{
    gr_real v = sr->q * sr->w;
    sr->q *= sr->r;
    return v;
}

/* The march's volume field by nodes: a step adds each of its eight
 * trilinear corners' weight (times the step's exact integral of the
 * attenuation, per channel) to that node, and only at the end is each
 * node touched by the ray read, once: the same sum as interpolating the
 * 48 coefficients at every step (by linearity), with the reads done once
 * a node instead of once a corner and step. A small open-addressed table
 * keyed by the node's index keeps the weights; it is walked in slot
 * order, so the sum's order is fixed. */
#define NODE_SLOTS 128 /* half full: flushed (exact either way) */
typedef struct node_acc {
    uint32_t key[NODE_SLOTS]; /* node index + 1; 0: empty */
    gr_real w[NODE_SLOTS][3];
    int used;
} node_acc;

static void node_flush(const gr_transport *tr, node_acc *na, gr_real *acc)
{
    int s = 0, c = 0, k = 0, nc = tr->nc;
    for (s = 0; s < NODE_SLOTS && na->used > 0; s++) {
        const float *e = NULL;
        if (na->key[s] == 0u) {
            continue;
        }
        e = &tr->vol_e[(size_t)(na->key[s] - 1u) * 3u * (size_t)nc];
        for (c = 0; c < 3; c++) {
            gr_real w = na->w[s][c];
            for (k = 0; k < nc; k++) {
                acc[(c * nc) + k] += w * e[(c * nc) + k];
            }
        }
        na->key[s] = 0u;
        na->used--;
    }
    na->used = 0;
}

static void node_add(const gr_transport *tr, node_acc *na, uint32_t node, const gr_real *w3,
                     gr_real f, gr_real *acc)
{
    uint32_t h = (node * 2654435761u) & (uint32_t)(NODE_SLOTS - 1);
    if (na->used >= NODE_SLOTS / 2) {
        node_flush(tr, na, acc); /* keep the table sparse: exact either way */
    }
    while (na->key[h] != 0u && na->key[h] != node + 1u) {
        h = (h + 1u) & (uint32_t)(NODE_SLOTS - 1);
    }
    if (na->key[h] == 0u) {
        na->key[h] = node + 1u;
        na->w[h][0] = na->w[h][1] = na->w[h][2] = GR_R(0.0);
        na->used++;
    }
    na->w[h][0] += f * w3[0];
    na->w[h][1] += f * w3[1];
    na->w[h][2] += f * w3[2];
}

/* Adds the step at p, weighing seg[c] per channel, to the nodes. */
static void vol_add(const gr_transport *tr, gr_vec3 p, const gr_real *seg, node_acc *na,
                    gr_real *acc)
{
    int ix = 0, iz = 0, iy = 0, q = 0;
    gr_real fx = 0, fz = 0, fy = 0, t = open_share(tr, p.x, p.z), sg[3];
    uint32_t plane = (uint32_t)(tr->vnx * tr->vnz);
    gr__tr_cell(p.x, tr->x0, tr->x1, tr->vnx, &ix, &fx);
    gr__tr_cell(p.z, tr->z0, tr->z1, tr->vnz, &iz, &fz);
    gr__tr_cell(-p.y, GR_R(0.0), tr->depth, tr->vny, &iy, &fy);
    if (t > GR_R(0.0)) {
        /* past the extent: toward the open water's column, by depth */
        uint32_t nv = plane * (uint32_t)tr->vny;
        node_add(tr, na, nv + (uint32_t)iy, seg, t * (GR_R(1.0) - fy), acc);
        node_add(tr, na, nv + (uint32_t)iy + 1u, seg, t * fy, acc);
        if (!(t < GR_R(1.0))) {
            return;
        }
        sg[0] = seg[0] * (GR_R(1.0) - t);
        sg[1] = seg[1] * (GR_R(1.0) - t);
        sg[2] = seg[2] * (GR_R(1.0) - t);
        seg = sg;
    }
    if (tr->walls_ready) {
        uint32_t n0 = ((uint32_t)iy * plane) + (uint32_t)((iz * tr->vnx) + ix);
        uint8_t mask = gr__tr_wall_vmask(tr, n0, fx, fz, fy);
        if (mask != 0xffu) {
            /* a cell a wall cuts: the corners the point's sub-cell sees */
            uint32_t idx[8], nf = (uint32_t)(tr->fnx * tr->fnz);
            gr_real w[8];
            for (q = 0; q < 8; q++) {
                int dx = q & 1, dz = (q >> 1) & 1, dy = q >> 2;
                w[q] = (dx ? fx : GR_R(1.0) - fx) * (dz ? fz : GR_R(1.0) - fz) *
                       (dy ? fy : GR_R(1.0) - fy);
                idx[q] = nf + n0 + ((uint32_t)dy * plane) + (uint32_t)((dz * tr->vnx) + dx);
            }
            if (mask == 0u) {
                mask = gr__tr_wall_trace(tr, p, idx, 8);
            }
            (void)gr__tr_wall_weights(tr, idx, w, 8, mask);
            for (q = 0; q < 8; q++) {
                if (w[q] > GR_R(0.0)) {
                    node_add(tr, na, idx[q] - nf, seg, w[q], acc);
                }
            }
            return;
        }
    }
    for (q = 0; q < 8; q++) {
        int dx = q & 1, dz = (q >> 1) & 1, dy = q >> 2;
        gr_real w = (dx ? fx : GR_R(1.0) - fx) * (dz ? fz : GR_R(1.0) - fz) *
                    (dy ? fy : GR_R(1.0) - fy);
        uint32_t n = ((uint32_t)(iy + dy) * plane) + (uint32_t)(((iz + dz) * tr->vnx) + ix + dx);
        if (w > GR_R(0.0)) {
            node_add(tr, na, n, seg, w, acc);
        }
    }
}

/* The sun's visibility at p under the water, a number in [0, 1]: traced
 * (j < 0: the visible fraction of the disc; j >= 0: direction j of its
 * pattern alone, so that the steps along a ray share the pattern out), or
 * (sun grid) interpolated between the volume points. */
static gr_real sun_vis(const gr_transport *tr, gr_vec3 p, int j)
{
    int ix = 0, iz = 0, iy = 0;
    gr_real fx = 0, fz = 0, fy = 0;
    size_t plane = (size_t)tr->vnx * (size_t)tr->vnz, o = 0;
    const float *v = tr->sun_v;
    gr_real a, b, c, d;
    if (v == NULL) {
        if (j >= 0 && tr->sun_map_ready && tr->sun_up) {
            /* the map answers for the disc's centre: along the view ray
             * the disc's own penumbra is left out (render.sun_visibility
             * = traced keeps it) */
            int m = sun_map_at(tr, p);
            if (m >= 0) {
                return (gr_real)m;
            }
        }
        if (j < 0) {
            return gr_transport_sun_visible(tr, p);
        }
        return gr_transport_sun_dir_visible(tr, p, j) ? GR_R(1.0) : GR_R(0.0);
    }
    if (!tr->sun_up) {
        return GR_R(0.0);
    }
    gr__tr_cell(p.x, tr->x0, tr->x1, tr->vnx, &ix, &fx);
    gr__tr_cell(p.z, tr->z0, tr->z1, tr->vnz, &iz, &fz);
    gr__tr_cell(-p.y, GR_R(0.0), tr->depth, tr->vny, &iy, &fy);
    o = ((size_t)iy * plane) + (size_t)((iz * tr->vnx) + ix);
    a = v[o] + (fx * (v[o + 1] - v[o]));
    b = v[o + (size_t)tr->vnx] + (fx * (v[o + (size_t)tr->vnx + 1] - v[o + (size_t)tr->vnx]));
    c = v[o + plane] + (fx * (v[o + plane + 1] - v[o + plane]));
    d = v[o + plane + (size_t)tr->vnx] +
        (fx * (v[o + plane + (size_t)tr->vnx + 1] - v[o + plane + (size_t)tr->vnx]));
    a = a + (fz * (b - a));
    c = c + (fz * (d - c));
    return a + (fy * (c - a));
}

/* The multiple-scattering grid at p for the view whose stencil over the
 * grid's views is (vi, vw): J per channel, the nodes inside the rock
 * left out and the others' trilinear weights renormalised (0 where all
 * eight are rock). */
static void ms_interp(const gr_transport *tr, gr_vec3 p, const int *vi, const gr_real *vw,
                      gr_real *out)
{
    size_t nd[8];
    gr_real wt[8];
    int n = gr__tr_ms_stencil_at(tr, p, nd, wt), k = 0, q = 0, c = 0;
    out[0] = out[1] = out[2] = GR_R(0.0);
    for (q = 0; q < n; q++) {
        const float *v = &tr->ms_j[nd[q] * (3u * GR_TR_MS_DIRS)];
        for (c = 0; c < 3; c++) {
            gr_real j = GR_R(0.0);
            for (k = 0; k < 4; k++) {
                j += vw[k] * v[(c * GR_TR_MS_DIRS) + vi[k]];
            }
            out[c] += wt[q] * j;
        }
    }
}

/* The floor's irradiance by the multiply scattered light at (x, z),
 * likewise (the bottom level's nodes). */
static gr_vec3 ms_floor_at(const gr_transport *tr, gr_real x, gr_real z)
{
    size_t nd[8], plane = (size_t)tr->ms_nx * (size_t)tr->ms_nz, bot = plane * (size_t)(tr->ms_ny - 1);
    gr_real wt[8];
    int n = gr__tr_ms_stencil_at(tr, gr_v3(x, -tr->depth, z), nd, wt), q = 0;
    gr_vec3 e = gr_v3(0.0f, 0.0f, 0.0f);
    for (q = 0; q < n; q++) {
        const float *v = nd[q] >= bot ? &tr->ms_floor[(nd[q] - bot) * 3u] : NULL;
        if (v != NULL) {
            e = gr_v3_add(e, gr_v3(wt[q] * v[0], wt[q] * v[1], wt[q] * v[2]));
        }
    }
    return e;
}

int gr__tr_view(const gr_transport *tr, gr_vec3 d, gr_vec3 *wv, gr_real *exit, gr_real *len)
{
    gr_real c = -d.y;
    if (!(c > GR_R(1e-6)) || !gr_refract(d, gr_v3(0.0f, 1.0f, 0.0f), tr->ior, wv)) {
        return 0;
    }
    *exit = GR_R(1.0) - gr_fresnel_dielectric(c, tr->ior);
    if (tr->physical) {
        *exit /= tr->ior * tr->ior;
    }
    *len = tr->depth / -wv->y;
    return 1;
}

static gr_vec3 v3_pos(gr_vec3 a)
{
    return gr_v3(gr_maxr(a.x, GR_R(0.0)), gr_maxr(a.y, GR_R(0.0)), gr_maxr(a.z, GR_R(0.0)));
}

static gr_real dot_n(const gr_real *a, const gr_real *b, int n)
{
    gr_real s = 0;
    int k = 0;
    for (k = 0; k < n; k++) {
        s += a[k] * b[k];
    }
    return s;
}


void gr__tr_parts_zero(gr_tr_parts *o)
{
    gr_vec3 z = gr_v3(0.0f, 0.0f, 0.0f);
    o->refl = o->floor_sun = o->floor_sky = o->scat_sun = o->scat_sky = o->rock_below = z;
    o->multi = z;
}

void gr_transport_pixel(const gr_transport *tr, gr_vec3 x, gr_vec3 d, gr_tr_rock_fn rock_fn,
                        const void *rock_ctx, gr_tr_parts *out)
{
    gr_vec3 wv, sig_t = tr->sigma_t;
    gr_real exit = 0, len = 0, lend = 0, dl = 0, ph_sun = 0;
    gr_real rho[GR_TR_MAX_COEFFS], e[3 * GR_TR_MAX_COEFFS], acc[3 * GR_TR_MAX_COEFFS];
    gr_real wsk[GR_TR_MAX_COEFFS];
    gr_real ksun[3], kvol[3], sun_acc[3] = {0, 0, 0}, scat_sky[3], fl_sky[3];
    gr_real ms_acc[3] = {0, 0, 0}, ms_vw[4];
    int ms_vi[4];
    node_acc na;
    seg_rec rv[3], rm[3], rs[3];
    int nc = tr->nc, s = 0, k = 0, c = 0, steps = tr->scene->render.steps, hit = 0;
    gr_hit h;

    gr__tr_parts_zero(out);
    x.y = GR_R(0.0);
    if (!gr__tr_view(tr, d, &wv, &exit, &len)) {
        return;
    }
    hit = gr__tr_closest(tr, x, wv, len, &h);
    lend = hit ? h.t : len;
    dl = lend / (gr_real)steps;
    for (k = 0; k < 3 * nc; k++) {
        acc[k] = GR_R(0.0);
    }
    /* rho(w', wv) as an SH function of w': HG about the axis wv, with the
     * cosine between the propagation directions -w' and -wv (eq. 14). */
    if (tr->sky_wt == NULL) {
        gr_sh_zonal_rotate_f(tr->bands, tr->hg_zonal, wv, rho);
    }
    ph_sun = gr_transport_phase(tr, gr_v3_dot(tr->sun_w, wv));
    if (tr->ms_j != NULL) {
        gr__tr_ms_stencil(wv.x * tr->ior, wv.z * tr->ior, ms_vi, ms_vw);
    }
    for (c = 0; c < 3; c++) {
        /* The volume field carries exp(+vol_rate depth) (precompute);
         * the view ray's depth is l |wv.y|, so the step weight folds its
         * exp(-vol_rate l |wv.y|) into the exact integral of each step. */
        kvol[c] = ch(sig_t, c) + (ch(tr->vol_rate, c) * -wv.y);
        /* The sun's path to depth z = l |wv.y| is z / sun_w.y long. */
        ksun[c] = ch(sig_t, c) * (GR_R(1.0) + (-wv.y / tr->sun_w.y));
    }
    for (k = 0; k < NODE_SLOTS; k++) {
        na.key[k] = 0u;
    }
    na.used = 0;
    for (c = 0; c < 3; c++) {
        seg_rec_init(&rv[c], kvol[c], dl);
        seg_rec_init(&rs[c], ksun[c], dl);
    }
    for (s = 0; s < steps; s++) {
        gr_real l0 = dl * (gr_real)s, l1 = dl * (gr_real)(s + 1);
        gr_vec3 p = gr_v3_madd(x, wv, GR_R(0.5) * (l0 + l1));
        {
            gr_real seg[3];
            for (c = 0; c < 3; c++) {
                seg[c] = seg_rec_next(&rv[c]);
            }
            vol_add(tr, p, seg, &na, acc);
        }
        /* Eq. 10 with the exponentials integrated exactly over the step;
         * the visibility at the step's midpoint. */
        if (tr->sun_up) {
            /* 5 is prime to GR_TR_SUN_DIRS: 16 steps visit every
             * direction of the disc's pattern once, rings mixed. */
            gr_real vis = sun_vis(tr, p, (s * 5) % GR_TR_SUN_DIRS);
            for (c = 0; c < 3; c++) {
                sun_acc[c] += vis * seg_rec_next(&rs[c]);
            }
        }
    }
    if (tr->ms_j != NULL) {
        /* The light of two or more interactions scattered toward the eye,
         * J(w_v), from the grid, read at render.ms_steps midpoints of
         * their own, not at every step of the march: J is trilinear
         * between nodes about 2 m apart, and the read (a stencil that
         * skips the rock, then 8 corners x 4 views x 3 channels) is the
         * march's costliest. docs/transport.md measures the quadrature. */
        int ms_steps = tr->scene->render.ms_steps;
        gr_real dm = lend / (gr_real)ms_steps;
        for (c = 0; c < 3; c++) {
            seg_rec_init(&rm[c], ch(sig_t, c), dm);
        }
        for (s = 0; s < ms_steps; s++) {
            gr_real mj[3], l0 = dm * (gr_real)s, l1 = dm * (gr_real)(s + 1);
            ms_interp(tr, gr_v3_madd(x, wv, GR_R(0.5) * (l0 + l1)), ms_vi, ms_vw, mj);
            for (c = 0; c < 3; c++) {
                ms_acc[c] += mj[c] * seg_rec_next(&rm[c]);
            }
        }
    }
    node_flush(tr, &na, acc);
    if (tr->sky_wt != NULL) {
        table_at(tr, wv, e);
    }
    for (c = 0; c < 3; c++) {
        if (tr->sky_wt != NULL) {
            scat_sky[c] = ch(tr->sigma_s, c) * dot_n(&acc[c * nc], &e[c * nc], nc);
        } else {
            const gr_real *m = &tr->sky_m[(size_t)c * (size_t)nc * (size_t)nc];
            for (k = 0; k < nc; k++) {
                wsk[k] = dot_n(&m[(size_t)k * (size_t)nc], rho, nc);
            }
            scat_sky[c] = ch(tr->sigma_s, c) * dot_n(&acc[c * nc], wsk, nc);
        }
        sun_acc[c] *= ch(tr->sigma_s, c) * ch(tr->sun_e, c) * ph_sun;
    }
    out->scat_sky = v3_pos(gr_v3_scale(gr_v3(scat_sky[0], scat_sky[1], scat_sky[2]), exit));
    out->scat_sun = gr_v3_scale(gr_v3(sun_acc[0], sun_acc[1], sun_acc[2]), exit);
    {
        gr_vec3 att = gr_v3(gr_expf(-sig_t.x * lend), gr_expf(-sig_t.y * lend),
                            gr_expf(-sig_t.z * lend));
        gr_vec3 bottom = gr_v3_madd(x, wv, lend);
        att = gr_v3_scale(att, exit);
        if (tr->ms_j != NULL) {
            out->multi = v3_pos(gr_v3_scale(gr_v3(ms_acc[0], ms_acc[1], ms_acc[2]), exit));
            if (hit) {
                /* the rock under the water lit by that light: f_r E */
                int behind = 0;
                gr_vec3 nn = gr__tr_tri_normal(tr, h.prim, wv, &behind);
                gr_vec3 fr = gr_v3_scale(tr->scene->cave.albedo, GR_R(1.0) / GR_PIF);
                if (gr_v3_dot(nn, wv) > GR_R(0.0)) {
                    nn = gr_v3_scale(nn, GR_R(-1.0));
                }
                out->multi = gr_v3_add(out->multi,
                                       gr_v3_mul(gr_v3_mul(fr, att), gr__tr_ms_irradiance(tr, bottom, nn)));
            } else {
                /* the floor lit by that light: f_r E_d */
                gr_vec3 fr = gr_v3_scale(tr->scene->water.floor_albedo, GR_R(1.0) / GR_PIF);
                out->multi = gr_v3_add(out->multi, gr_v3_mul(gr_v3_mul(fr, att),
                                                             ms_floor_at(tr, bottom.x, bottom.z)));
            }
        }
        if (hit) {
            if (rock_fn != NULL) {
                out->rock_below = gr_v3_mul(att, rock_fn(rock_ctx, bottom, &h, wv));
            }
            return;
        }
        /* Eq. 5-9: f_r = albedo / pi, the floor facing up. */
        floor_interp(tr, bottom.x, bottom.z, e);
        for (c = 0; c < 3; c++) {
            fl_sky[c] = dot_n(&e[c * nc], &tr->sky_w[c * nc], nc);
        }
        {
            gr_vec3 fr = gr_v3_scale(tr->scene->water.floor_albedo, GR_R(1.0) / GR_PIF);
            gr_vec3 esun = gr_v3(0.0f, 0.0f, 0.0f);
            if (tr->sun_up) {
                /* eq. 6: T L_sun exp(-sigma_t L') V (n_P . w'_sun) */
                gr_real lp = tr->depth / tr->sun_w.y;
                esun = gr__tr_sun_at(tr, lp, sun_vis(tr, bottom, -1) * tr->sun_w.y);
            }
            out->floor_sky = v3_pos(gr_v3_mul(gr_v3_mul(fr, att), gr_v3(fl_sky[0], fl_sky[1], fl_sky[2])));
            out->floor_sun = gr_v3_mul(gr_v3_mul(fr, att), esun);
        }
    }
}
