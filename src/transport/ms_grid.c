/*
 * ms_grid.c - the fast path's multiple scattering (render.scattering =
 * multiple): the light's orders of scattering gathered on a grid, by
 * discrete ordinates, with the rock as a wall.
 *
 * What the pixels need of the multiply scattered light is, along the
 * refracted view ray, the light of two or more interactions scattered
 * toward the eye, J(p, -w_v) = sigma_s integral L_d(p, w) rho(w . -w_v) dw
 * (L_d: radiance that has met the water, the floor or the rock at least
 * once; w a propagation direction), and at the floor the irradiance E_d of
 * L_d. Both are smooth in p but for walls (many scatterings blur them).
 *
 * The solver keeps, at each node of an ms_nx x ms_nz x ms_ny grid over
 * the extent and the depth, the radiance in GR_TR_MS_D direction cells of
 * equal solid angle (bands equal in y, times azimuths), and gathers the
 * orders one after the other, deterministically:
 *   sources  the light that arrives unscattered (the sky through the
 *            surface, along fixed air directions, each tested for the
 *            rock in the air and in the water; the sun by its visibility)
 *            gives J_1 (in-scattered, per cell) and the irradiance E_0 on
 *            six axis normals (an irradiance cube);
 *   order k  L_k(x, w_i), the radiance of light that has met exactly k
 *            things, is the integral of J_k back along -w_i, attenuated,
 *            to what the node sees that way: the floor or the rock, which
 *            send f_r E_(k-1) (Lambertian, the cube read at the end point
 *            for its normal), or the surface from below, which reflects
 *            (Fresnel, and totally beyond the critical angle) what comes
 *            up along the mirrored direction, marched on in the same way.
 *            Then J_(k+1) = sigma_s P L_k (P: the phase function averaged
 *            over the cells) and E_k, the cube of L_k.
 * The pixels' J adds sigma_s rho(-w_v) L_k (k >= 1) at the grid's views,
 * the floor's E_d the cube's upward face of E_k (k >= 1); after
 * render.ms_orders orders the rest of the series is added as a geometric
 * tail (each order is about rho times the one before, rho measured on
 * the last two, per channel). Along a march the grid is read trilinearly,
 * the nodes inside the rock left out; beyond the extent its edge
 * (clamped: the water there is taken as the edge's, the open sea).
 * The phase function's average over a pair of cells is its mean over
 * 4 x 4 directions in each, scaled so that every row and every column
 * sums to 1 (no light made or lost, an isotropic field kept isotropic);
 * the forward peak of the water's HG (g ~ 0.9) is narrower than a cell,
 * and a third of the light a cell scatters stays in it (its mean cosine
 * is 0.88 for the water's 0.89). A node marches each cell along a
 * direction drawn in the cell per node (against ray effects), and its
 * sky along directions drawn in fixed strata per node.
 * Every work item is one node (or one cell for the tables) writing its
 * own outputs, and every sum runs in a fixed order: the same bits for
 * any thread count.
 */
#include "transport_int.h"

#include "grotto/optics.h"

#define MS_SUB 4   /* sub-directions per side of a cell for the tables */
#define MS_REFL_SUB 256 /* heights in a band for its Fresnel reflectance */
#define MS_SKY_T 12 /* air directions for the sky: cos theta strata */
#define MS_SKY_P 24 /* azimuths */
#define MS_SKY (MS_SKY_T * MS_SKY_P)
#define MS_TAIL_MAX GR_R(0.95) /* the geometric tail's largest ratio */
/* the solver's phases (tr->ms_phase) */
#define PH_TABLES 0  /* one item per cell of directions */
#define PH_SOURCES 1 /* one per node: weights, sight lines, J_1, E_0 */
#define PH_CELLS 2   /* one per grid cell: the sub-cells' sight of the corners */
#define PH_ORDER0 3  /* then one phase per order gathered, an item per node */
#define MS_SUBCELL 4 /* sub-cells per side of a grid cell that a wall cuts */
#define MS_SUBCELLS GR_TR_MS_SUBCELLS
#if GR_TR_MS_SUBCELLS != MS_SUBCELL * MS_SUBCELL * MS_SUBCELL
#error "GR_TR_MS_SUBCELLS must be MS_SUBCELL cubed"
#endif
#define MS_ALL_PAIRS 0x0fffffffu /* ms_conn: the 28 pairs' bits */
#define MS_CLEAN 0x80000000u     /* ms_conn: all eight corners in the water, all pairs clear */

/* ms_tab's parts, in floats */
#define TAB_REFL 0                                  /* D: Fresnel from below */
#define TAB_FACE (TAB_REFL + GR_TR_MS_D)            /* D x 6: cube weights */
#define TAB_PM (TAB_FACE + (6 * GR_TR_MS_D))        /* D x D: cell to cell */
#define TAB_PV (TAB_PM + (GR_TR_MS_D * GR_TR_MS_D)) /* views x D */
#define TAB_PS (TAB_PV + (GR_TR_MS_DIRS * GR_TR_MS_D)) /* D x sky directions */
#define TAB_PSUN (TAB_PS + (GR_TR_MS_D * MS_SKY))   /* D: the sun */
#define TAB_SIZE (TAB_PSUN + GR_TR_MS_D)

size_t gr__tr_ms_tab_floats(void) { return (size_t)TAB_SIZE; }

static gr_real domega(void) { return GR_R(4.0) * GR_PIF / (gr_real)GR_TR_MS_D; }

/* Sub-direction (u, v) of MS_SUB x MS_SUB in cell i (u = v = -1: its
 * centre). Cell i = band * NA + azimuth; band b spans y in
 * [-1 + 2 b / NB, -1 + 2 (b + 1) / NB]. */
static gr_vec3 cell_dir_at(int i, gr_real fu, gr_real fv)
{
    int b = i / GR_TR_MS_NA, a = i % GR_TR_MS_NA;
    gr_real y = GR_R(-1.0) + (GR_R(2.0) * ((gr_real)b + fu) / (gr_real)GR_TR_MS_NB);
    gr_real phi = GR_R(2.0) * GR_PIF * ((gr_real)a + fv) / (gr_real)GR_TR_MS_NA;
    gr_real s = gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (y * y)));
    return gr_v3(s * gr_cosf(phi), y, s * gr_sinf(phi));
}

static gr_vec3 cell_dir(int i, int u, int v)
{
    gr_real fu = (u < 0) ? GR_R(0.5) : (((gr_real)u + GR_R(0.5)) / (gr_real)MS_SUB);
    gr_real fv = (v < 0) ? GR_R(0.5) : (((gr_real)v + GR_R(0.5)) / (gr_real)MS_SUB);
    return cell_dir_at(i, fu, fv);
}

/* The direction node m marches for cell i: a point of the cell drawn
 * per node and cell (a hash), the same for every order. A direction
 * fixed for all nodes makes ray effects (a small opening lights the
 * nodes whose cell centres pass through it and skips the others: bright
 * and dark patches); drawn per node, the cell's solid angle is sampled
 * across neighbouring nodes, which the trilinear reads average. */
static gr_vec3 march_dir(size_t m, int i)
{
    uint64_t h = gr_hash64(((uint64_t)m << 12) ^ (uint64_t)i ^ 0x6d73676964ull);
    return cell_dir_at(i, gr_hash_unit(h), gr_hash_unit(gr_hash64(h)));
}

/* The cell of the mirror image (y -> -y) of cell i. */
static int mirror(int i)
{
    return ((GR_TR_MS_NB - 1 - (i / GR_TR_MS_NA)) * GR_TR_MS_NA) + (i % GR_TR_MS_NA);
}

/* Air direction s of the sky's fixed set: midpoints of MS_SKY_T strata
 * of cos theta times MS_SKY_P azimuths (each 2 pi / MS_SKY sr of air). */
static gr_vec3 sky_dir(int s)
{
    gr_real ca = GR_R(1.0) - (((gr_real)(s % MS_SKY_T) + GR_R(0.5)) / (gr_real)MS_SKY_T);
    gr_real phi = GR_R(2.0) * GR_PIF * ((gr_real)(s / MS_SKY_T) + GR_R(0.5)) / (gr_real)MS_SKY_P;
    gr_real sa = gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (ca * ca)));
    return gr_v3(sa * gr_cosf(phi), ca, sa * gr_sinf(phi));
}

/* The water direction along which node m tests the sky's direction s for
 * the rock: a point of s's stratum drawn per node (the radiance and the
 * phase function are those of the stratum's centre, smooth in it; the
 * rock's edges are not: a window a stratum wide would be seen by some
 * nodes and missed by others, the same for all of them were the
 * directions fixed). */
static gr_vec3 sky_jitter(const gr_transport *tr, size_t m, int s)
{
    uint64_t h = gr_hash64(((uint64_t)m << 12) ^ (uint64_t)s ^ 0x736b796aull);
    gr_real ca = GR_R(1.0) - (((gr_real)(s % MS_SKY_T) + gr_hash_unit(h)) / (gr_real)MS_SKY_T);
    gr_real phi = GR_R(2.0) * GR_PIF * ((gr_real)(s / MS_SKY_T) + gr_hash_unit(gr_hash64(h))) /
                  (gr_real)MS_SKY_P;
    gr_real sa = gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (ca * ca)));
    return gr__tr_water_dir(tr, gr_v3(sa * gr_cosf(phi), ca, sa * gr_sinf(phi)));
}

static const gr_real face_n[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                     {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};

/* The mean over cell i's sub-directions of rho(w . d). */
static gr_real phase_avg(const gr_transport *tr, int i, gr_vec3 d)
{
    gr_real s = GR_R(0.0);
    int u = 0, v = 0;
    for (u = 0; u < MS_SUB; u++) {
        for (v = 0; v < MS_SUB; v++) {
            s += gr_transport_phase(tr, gr_v3_dot(cell_dir(i, u, v), d));
        }
    }
    return s / (gr_real)(MS_SUB * MS_SUB);
}

/* Phase 0, item i: the tables of cell i (its row of P, its column of
 * the views', the sky's and the sun's weights); the columns are
 * normalised once all are done (tables_finish). */
static void tables_item(gr_transport *tr, int i)
{
    float *t = tr->ms_tab;
    gr_vec3 sub[MS_SUB * MS_SUB];
    gr_real dw = domega(), row = GR_R(0.0), r = GR_R(0.0), fw[6] = {0, 0, 0, 0, 0, 0};
    int u = 0, j = 0, k = 0, f = 0, ns = MS_SUB * MS_SUB;
    for (u = 0; u < ns; u++) {
        sub[u] = cell_dir(i, u / MS_SUB, u % MS_SUB);

        for (f = 0; f < 6; f++) {
            gr_real d = -((face_n[f][0] * sub[u].x) + (face_n[f][1] * sub[u].y) +
                          (face_n[f][2] * sub[u].z));
            fw[f] += gr_maxr(d, GR_R(0.0));
        }
    }
    /* Fresnel from below (or, going down, at the mirror image), averaged
     * over the cell's band finely: the critical angle cuts a band, and
     * MS_SUB samples put it a quarter band off, which at equilibrium left
     * 5 % too much light in the water (too much total reflection) */
    for (u = 0; u < MS_REFL_SUB; u++) {
        int b = i / GR_TR_MS_NA;
        gr_real y = GR_R(-1.0) + (GR_R(2.0) * ((gr_real)b + (((gr_real)u + GR_R(0.5)) /
                                                             (gr_real)MS_REFL_SUB)) /
                                  (gr_real)GR_TR_MS_NB);
        r += gr_fresnel_dielectric(gr_absr(y), GR_R(1.0) / tr->ior);
    }
    t[TAB_REFL + i] = (float)(r / (gr_real)MS_REFL_SUB);
    for (f = 0; f < 6; f++) {
        t[TAB_FACE + (6 * i) + f] = (float)(fw[f] * dw / (gr_real)ns);
    }
    /* P's row i: the mean over w in cell i and w' in cell j of
     * rho(w . w') dw', normalised so that the row sums to 1 */
    for (j = 0; j < GR_TR_MS_D; j++) {
        gr_real s = GR_R(0.0);
        gr_vec3 sj[MS_SUB * MS_SUB];
        for (k = 0; k < ns; k++) {
            sj[k] = cell_dir(j, k / MS_SUB, k % MS_SUB);
        }
        for (u = 0; u < ns; u++) {
            for (k = 0; k < ns; k++) {
                s += gr_transport_phase(tr, gr_v3_dot(sub[u], sj[k]));
            }
        }
        t[TAB_PM + (i * GR_TR_MS_D) + j] = (float)s;
        row += s;
    }
    for (j = 0; j < GR_TR_MS_D; j++) {
        t[TAB_PM + (i * GR_TR_MS_D) + j] = (float)(t[TAB_PM + (i * GR_TR_MS_D) + j] / row);
    }
    /* the views: light in cell i scattered toward the eye (-w_v) */
    for (k = 0; k < GR_TR_MS_DIRS; k++) {
        t[TAB_PV + (k * GR_TR_MS_D) + i] =
            (float)(phase_avg(tr, i, gr_v3_scale(tr->ms_wv[k], GR_R(-1.0))) * dw);
    }
    /* the sky's directions: light going down along -w(a_s) scattered into
     * cell i, and the sun's */
    for (k = 0; k < MS_SKY; k++) {
        gr_vec3 w = gr__tr_water_dir(tr, sky_dir(k));
        t[TAB_PS + (i * MS_SKY) + k] = (float)phase_avg(tr, i, gr_v3_scale(w, GR_R(-1.0)));
    }
    t[TAB_PSUN + i] = (float)phase_avg(tr, i, gr_v3_scale(tr->sun_w, GR_R(-1.0)));
}

/* Normalises the views' rows over the cells (each sums to 1: the cells
 * hold all the light) and the sky's and the sun's columns (each scatters
 * its whole light over the cells). */
static void tables_finish(gr_transport *tr)
{
    float *t = tr->ms_tab;
    gr_real dw = domega();
    int i = 0, k = 0, it = 0;
    /* P's columns too: light of cell j scatters into the cells in all
     * (a column sums to 1) as an isotropic field stays isotropic (a row
     * sums to 1). The rows were normalised alone; the cells' shapes (thin
     * at the poles) leave the columns 0.99-1.01, a gain or loss at every
     * scattering. Alternate scalings (Sinkhorn) make both 1 to within
     * float rounding. */
    for (it = 0; it < 32; it++) {
        for (k = 0; k < GR_TR_MS_D; k++) {
            double c = 0.0;
            for (i = 0; i < GR_TR_MS_D; i++) {
                c += (double)t[TAB_PM + (i * GR_TR_MS_D) + k];
            }
            for (i = 0; i < GR_TR_MS_D && c > 0.0; i++) {
                t[TAB_PM + (i * GR_TR_MS_D) + k] = (float)((double)t[TAB_PM + (i * GR_TR_MS_D) + k] / c);
            }
        }
        for (i = 0; i < GR_TR_MS_D; i++) {
            double r = 0.0;
            for (k = 0; k < GR_TR_MS_D; k++) {
                r += (double)t[TAB_PM + (i * GR_TR_MS_D) + k];
            }
            for (k = 0; k < GR_TR_MS_D && r > 0.0; k++) {
                t[TAB_PM + (i * GR_TR_MS_D) + k] = (float)((double)t[TAB_PM + (i * GR_TR_MS_D) + k] / r);
            }
        }
    }
    for (k = 0; k < GR_TR_MS_DIRS; k++) {
        gr_real s = GR_R(0.0);
        for (i = 0; i < GR_TR_MS_D; i++) {
            s += t[TAB_PV + (k * GR_TR_MS_D) + i];
        }
        for (i = 0; i < GR_TR_MS_D && s > GR_R(0.0); i++) {
            t[TAB_PV + (k * GR_TR_MS_D) + i] = (float)(t[TAB_PV + (k * GR_TR_MS_D) + i] / s);
        }
    }
    for (k = 0; k <= MS_SKY; k++) {
        gr_real s = GR_R(0.0);
        float *col = (k < MS_SKY) ? &t[TAB_PS + k] : &t[TAB_PSUN];
        size_t stride = (k < MS_SKY) ? (size_t)MS_SKY : 1u;
        for (i = 0; i < GR_TR_MS_D; i++) {
            s += col[(size_t)i * stride] * dw;
        }
        for (i = 0; i < GR_TR_MS_D && s > GR_R(0.0); i++) {
            col[(size_t)i * stride] = (float)(col[(size_t)i * stride] / s);
        }
    }
}

static size_t plane_of(const gr_transport *tr) { return (size_t)tr->ms_nx * (size_t)tr->ms_nz; }

static size_t nodes_of(const gr_transport *tr) { return plane_of(tr) * (size_t)tr->ms_ny; }

/* Node m's position (inside the water by GR_TR_EPS) and level. */
static gr_vec3 node_pos(const gr_transport *tr, size_t m, int *lev)
{
    size_t plane = plane_of(tr), r = m % plane;
    int cx = (int)(r % (size_t)tr->ms_nx), cz = (int)(r / (size_t)tr->ms_nx);
    gr_vec3 p;
    *lev = (int)(m / plane);
    p = gr_v3(gr__tr_lerp(tr->x0, tr->x1, cx, tr->ms_nx),
              -tr->depth * (gr_real)*lev / (gr_real)(tr->ms_ny - 1),
              gr__tr_lerp(tr->z0, tr->z1, cz, tr->ms_nz));
    p.y = gr_clampr(p.y, -tr->depth + GR_TR_EPS, -GR_TR_EPS);
    return p;
}

static int sub_index(int a, int b) { return (a < b) ? a : b; }

/* The bit of the pair of cell corners (a, b), a != b, in a node's
 * ms_conn mask (28 pairs of the 8 corners; corner q = dx + 2 dz + 4 dy). */
static int pair_bit(int a, int b)
{
    int lo = (a < b) ? a : b, hi = (a < b) ? b : a;
    /* pairs (0,1)..(0,7), (1,2)..(1,7), ...: row lo starts at
     * lo * (15 - lo) / 2 */
    return ((lo * (15 - lo)) / 2) + (hi - lo - 1);
}

/* The trilinear stencil of p over the water's nodes: up to eight node
 * indices and weights, renormalised over the corners that count: outside
 * the rock, and joined by a clear straight segment to the corner nearest
 * p (the cell's ms_conn mask), so that a wall through the cell keeps the
 * light of one side from the other. None if all are rock. Returns the
 * count. */
int gr__tr_ms_stencil_at(const gr_transport *tr, gr_vec3 p, size_t *nd, gr_real *wt)
{
    int ix = 0, iz = 0, iy = 0, q = 0, n = 0, best = -1;
    gr_real fx = 0, fz = 0, fy = 0, ws = GR_R(0.0), w8[8], wb = GR_R(0.0);
    size_t plane = plane_of(tr), base = 0, k8[8];
    uint32_t conn = 0, sub = 0;
    gr__tr_cell(p.x, tr->x0, tr->x1, tr->ms_nx, &ix, &fx);
    gr__tr_cell(p.z, tr->z0, tr->z1, tr->ms_nz, &iz, &fz);
    gr__tr_cell(-p.y, GR_R(0.0), tr->depth, tr->ms_ny, &iy, &fy);
    base = ((size_t)iy * plane) + (size_t)(iz * tr->ms_nx) + (size_t)ix;
    conn = tr->ms_conn[base];
    if (conn & MS_CLEAN) {
        /* all eight corners in the water and in sight of each other */
        for (q = 0; q < 8; q++) {
            int dx = q & 1, dz = (q >> 1) & 1, dy = q >> 2;
            nd[q] = base + ((size_t)dy * plane) + (size_t)(dz * tr->ms_nx) + (size_t)dx;
            wt[q] = (dx ? fx : GR_R(1.0) - fx) * (dz ? fz : GR_R(1.0) - fz) *
                    (dy ? fy : GR_R(1.0) - fy);
        }
        return 8;
    }
    if (tr->ms_phase > PH_CELLS) {
        /* the corners p's sub-cell sees */
        int sx = sub_index((int)(fx * (gr_real)MS_SUBCELL), MS_SUBCELL - 1);
        int sz = sub_index((int)(fz * (gr_real)MS_SUBCELL), MS_SUBCELL - 1);
        int sy = sub_index((int)(fy * (gr_real)MS_SUBCELL), MS_SUBCELL - 1);
        sub = tr->ms_sub[(base * MS_SUBCELLS) + (size_t)((((sy * MS_SUBCELL) + sz) * MS_SUBCELL) + sx)];
    }
    for (q = 0; q < 8; q++) {
        int dx = q & 1, dz = (q >> 1) & 1, dy = q >> 2;
        k8[q] = base + ((size_t)dy * plane) + (size_t)(dz * tr->ms_nx) + (size_t)dx;
        w8[q] = (dx ? fx : GR_R(1.0) - fx) * (dz ? fz : GR_R(1.0) - fz) *
                (dy ? fy : GR_R(1.0) - fy) * tr->ms_w[k8[q]];
        if (w8[q] > wb) {
            wb = w8[q];
            best = q;
        }
    }
    for (q = 0; q < 8 && best >= 0; q++) {
        int ok = (sub != 0u) ? (int)((sub >> q) & 1u)
                             : (q == best || ((conn >> pair_bit(q, best)) & 1u));
        if (w8[q] > GR_R(0.0) && ok) {
            nd[n] = k8[q];
            wt[n] = w8[q];
            ws += w8[q];
            n++;
        }
    }
    for (q = 0; q < n; q++) {
        wt[q] /= ws;
    }
    return n;
}

#define stencil gr__tr_ms_stencil_at

/* Node m's ms_conn: which pairs of its cell's corners (m the lowest in
 * x, z and depth) see each other along a straight clear segment. */
static uint32_t cell_conn(const gr_transport *tr, size_t m)
{
    size_t plane = plane_of(tr), r = m % plane;
    int cx = (int)(r % (size_t)tr->ms_nx), cz = (int)(r / (size_t)tr->ms_nx);
    int lev = (int)(m / plane), a = 0, b = 0;
    gr_vec3 c[8];
    uint32_t mask = 0;
    if (cx > tr->ms_nx - 2 || cz > tr->ms_nz - 2 || lev > tr->ms_ny - 2) {
        return 0u;
    }
    for (a = 0; a < 8; a++) {
        int l = 0;
        c[a] = node_pos(tr, m + ((size_t)(a >> 2) * plane) + (size_t)(((a >> 1) & 1) * tr->ms_nx) +
                               (size_t)(a & 1),
                        &l);
    }
    for (a = 0; a < 8; a++) {
        for (b = a + 1; b < 8; b++) {
            gr_vec3 d = gr_v3_sub(c[b], c[a]);
            gr_real len = gr_sqrtf(gr_v3_dot(d, d));
            if (tr->mesh == NULL || tr->mesh->n_tris == 0 ||
                !gr__tr_occluded(tr, c[a], gr_v3_scale(d, GR_R(1.0) / len), len)) {
                mask |= 1u << pair_bit(a, b);
            }
        }
    }
    return mask;
}

/* The irradiance at p on a surface with unit normal nn facing the water,
 * from the irradiance cubes cb (18 floats a node): the sum over the axes
 * of n_a^2 E(the face on n's side). */
static gr_vec3 cube_read(const gr_transport *tr, const float *cb, gr_vec3 p, gr_vec3 nn)
{
    size_t nd[8];
    gr_real wt[8], a[3] = {nn.x * nn.x, nn.y * nn.y, nn.z * nn.z};
    int f[3] = {(nn.x >= GR_R(0.0)) ? 0 : 1, (nn.y >= GR_R(0.0)) ? 2 : 3, (nn.z >= GR_R(0.0)) ? 4 : 5};
    int n = stencil(tr, p, nd, wt), q = 0, k = 0;
    gr_real e[3] = {0, 0, 0};
    for (q = 0; q < n; q++) {
        const float *c = &cb[nd[q] * 18u];
        for (k = 0; k < 3; k++) {
            gr_real s = wt[q] * a[k];
            e[0] += s * c[(3 * f[k]) + 0];
            e[1] += s * c[(3 * f[k]) + 1];
            e[2] += s * c[(3 * f[k]) + 2];
        }
    }
    return gr_v3(e[0], e[1], e[2]);
}

/* The order before's irradiance (the march's walls and floor). */
static gr_vec3 cube_at(const gr_transport *tr, gr_vec3 p, gr_vec3 nn)
{
    return cube_read(tr, tr->ms_ec, p, nn);
}

gr_vec3 gr__tr_ms_irradiance(const gr_transport *tr, gr_vec3 p, gr_vec3 nn)
{
    return cube_read(tr, tr->ms_cube, p, nn);
}

/* The march's steps: MS_LEVEL steps of h0 (three quarters of the grid's
 * finest spacing), then MS_LEVEL of 2 h0, of 4 h0, ...: the far water is
 * dimmer and, past the extent, the edge's. The attenuation of a step of
 * each size and its integral are tabled once per node (ms_steps). */
#define MS_LEVEL 8
#define MS_LEVELS 12
typedef struct ms_steps {
    gr_real h[MS_LEVELS], e[MS_LEVELS][3], span[MS_LEVELS][3];
} ms_steps;

/* The transmittance of dt metres and its integral (1 - e) / sigma. */
static void step_exp(const gr_transport *tr, gr_real dt, gr_real *e, gr_real *span)
{
    const gr_real sig[3] = {tr->sigma_t.x, tr->sigma_t.y, tr->sigma_t.z};
    int c = 0;
    for (c = 0; c < 3; c++) {
        gr_real x = sig[c] * dt;
        e[c] = gr_expf(-x);
        span[c] = (x < GR_R(1e-4)) ? dt * (GR_R(1.0) - (GR_R(0.5) * x)) : (GR_R(1.0) - e[c]) / sig[c];
    }
}

static void steps_init(const gr_transport *tr, gr_real h0, ms_steps *st)
{
    int k = 0;
    for (k = 0; k < MS_LEVELS; k++) {
        st->h[k] = h0 * (gr_real)(1u << k);
        step_exp(tr, st->h[k], st->e[k], st->span[k]);
    }
}

/* Adds to *acc the integral over [0, len] of J (cell i, the current
 * order) back along m from q, times the transmittance *trn (updated);
 * 0 once the light is all but gone. */
static int march_seg(const gr_transport *tr, gr_vec3 q, gr_vec3 m, gr_real len, int i,
                     const ms_steps *st, gr_real *acc, gr_real *trn)
{
    gr_real t = GR_R(0.0);
    int n = 0;
    while (t < len) {
        int lev = (n / MS_LEVEL < MS_LEVELS) ? n / MS_LEVEL : MS_LEVELS - 1, k = 0, c = 0, cnt = 0;
        gr_real dt = st->h[lev], wt[8], j[3] = {0, 0, 0}, eb[3], sb[3];
        const gr_real *e = st->e[lev], *span = st->span[lev];
        size_t nd[8];
        if (dt > len - t) {
            dt = len - t;
            step_exp(tr, dt, eb, sb);
            e = eb;
            span = sb;
        }
        cnt = stencil(tr, gr_v3_madd(q, m, t + (GR_R(0.5) * dt)), nd, wt);
        for (k = 0; k < cnt; k++) {
            const float *v = &tr->ms_jc[((nd[k] * GR_TR_MS_D) + (size_t)i) * 3u];
            j[0] += wt[k] * v[0];
            j[1] += wt[k] * v[1];
            j[2] += wt[k] * v[2];
        }
        for (c = 0; c < 3; c++) {
            acc[c] += trn[c] * j[c] * span[c];
            trn[c] *= e[c];
        }
        t += dt;
        n++;
        if (gr_maxr(trn[0], gr_maxr(trn[1], trn[2])) < GR_R(1e-4)) {
            return 0;
        }
    }
    return 1;
}

/* L_k at node p along cell i: the march back along -w_i, reflected at
 * the surface from below, to the floor or the rock and what they send. */
static gr_vec3 march(const gr_transport *tr, gr_vec3 p, int i, gr_vec3 m, const float *geo,
                     int32_t prim, const ms_steps *st)
{
    gr_vec3 q = p, e;
    gr_real acc[3] = {0, 0, 0}, trn[3] = {1, 1, 1};
    int c = 0;
    if (!march_seg(tr, q, m, geo[0], i, st, acc, trn)) {
        return gr_v3(acc[0], acc[1], acc[2]);
    }
    q = gr_v3_madd(q, m, geo[0]);
    if (geo[1] >= GR_R(0.0)) {
        /* the surface from below: what comes up along the mirror image */
        gr_real r = tr->ms_tab[TAB_REFL + i];
        int im = mirror(i);
        for (c = 0; c < 3; c++) {
            trn[c] *= r;
        }
        m.y = -m.y;
        q.y = -GR_TR_EPS;
        if (!march_seg(tr, q, m, geo[1], im, st, acc, trn)) {
            return gr_v3(acc[0], acc[1], acc[2]);
        }
        q = gr_v3_madd(q, m, geo[1]);
    }
    if (prim >= 0) {
        /* the rock's normal, facing the water the march came through */
        int behind = 0;
        gr_vec3 nn = gr__tr_tri_normal(tr, (uint32_t)prim, m, &behind);
        if (gr_v3_dot(nn, m) > GR_R(0.0)) {
            nn = gr_v3_scale(nn, GR_R(-1.0));
        }
        e = gr_v3_mul(cube_at(tr, q, nn), gr_v3_scale(tr->scene->cave.albedo, GR_R(1.0) / GR_PIF));
    } else if (m.y < GR_R(0.0)) {
        e = gr_v3_mul(cube_at(tr, q, gr_v3(0.0f, 1.0f, 0.0f)),
                      gr_v3_scale(tr->scene->water.floor_albedo, GR_R(1.0) / GR_PIF));
    } else {
        e = gr_v3(0.0f, 0.0f, 0.0f);
    }
    return gr_v3(acc[0] + (trn[0] * e.x), acc[1] + (trn[1] * e.y), acc[2] + (trn[2] * e.z));
}

/* Phase 1, node m: its weight, what it sees along each cell, and the
 * unscattered light's J_1 and irradiance cube E_0. */
static void sources_item(gr_transport *tr, const gr_sky *sky, size_t m)
{
    const float *tab = tr->ms_tab;
    size_t plane = plane_of(tr), r = m % plane, k = 0;
    float *jc = &tr->ms_jc[m * (3u * GR_TR_MS_D)], *ec = &tr->ms_ec[m * 18u];
    float *geo = &tr->ms_t[m * (2u * GR_TR_MS_D)];
    int32_t *pr = &tr->ms_prim[m * (size_t)GR_TR_MS_D];
    int lev = 0, i = 0, s = 0, f = 0, c = 0;
    gr_vec3 p = node_pos(tr, m, &lev);
    float w = 1.0f;
    gr_real cube[18], jsum[3 * GR_TR_MS_D];
    if (tr->mesh != NULL && tr->mesh->n_tris > 0 && gr__tr_inside_rock(tr, p)) {
        w = 0.0f;
    }
    tr->ms_w[m] = w;
    tr->ms_conn[m] = cell_conn(tr, m);
    if (lev == tr->ms_ny - 1) {
        for (c = 0; c < 3; c++) {
            tr->ms_floor[(r * 3u) + (size_t)c] = 0.0f;
        }
    }
    for (k = 0; k < 3u * GR_TR_MS_DIRS; k++) {
        tr->ms_j[(m * (3u * GR_TR_MS_DIRS)) + k] = 0.0f;
    }
    for (k = 0; k < 18u; k++) {
        cube[k] = GR_R(0.0);
        tr->ms_cube[(m * 18u) + k] = 0.0f;
    }
    for (k = 0; k < 3u * GR_TR_MS_D; k++) {
        jsum[k] = GR_R(0.0);
    }
    for (i = 0; i < GR_TR_MS_D; i++) {
        geo[2 * i] = 0.0f;
        geo[(2 * i) + 1] = -1.0f;
        pr[i] = -1;
    }
    if (w > 0.0f) {
        /* what the node sees back along each cell's direction */
        for (i = 0; i < GR_TR_MS_D; i++) {
            gr_vec3 md = gr_v3_scale(march_dir(m, i), GR_R(-1.0));
            gr_real tb = (md.y < GR_R(0.0)) ? (p.y + tr->depth) / -md.y : -p.y / md.y;
            gr_hit h;
            if (gr__tr_closest(tr, p, md, tb, &h)) {
                geo[2 * i] = (float)h.t;
                pr[i] = (int32_t)h.prim;
            } else if (md.y < GR_R(0.0)) {
                geo[2 * i] = (float)tb;
            } else {
                /* the surface, then down along the mirror image */
                gr_vec3 q = gr_v3_madd(p, md, tb);
                gr_real t2 = (tr->depth - GR_TR_EPS) / md.y;
                geo[2 * i] = (float)tb;
                q.y = -GR_TR_EPS;
                md.y = -md.y;
                if (gr__tr_closest(tr, q, md, t2, &h)) {
                    t2 = h.t;
                    pr[i] = (int32_t)h.prim;
                }
                geo[(2 * i) + 1] = (float)t2;
            }
        }
        /* the sky along the fixed air directions */
        for (s = 0; s < MS_SKY; s++) {
            gr_vec3 a = sky_dir(s), wd = gr__tr_water_dir(tr, a);
            gr_vec3 e = gr_transport_path(tr, p, sky_jitter(tr, m, s), NULL), l;
            gr_real jac = GR_R(2.0) * GR_PIF * a.y / ((gr_real)MS_SKY * tr->ior * tr->ior * wd.y);
            if (!(e.x > GR_R(0.0) || e.y > GR_R(0.0) || e.z > GR_R(0.0))) {
                continue;
            }
            l = gr_v3_scale(gr_v3_mul(e, gr_sky_radiance(sky, a)), jac);
            for (i = 0; i < GR_TR_MS_D; i++) {
                gr_real ps = tab[TAB_PS + (i * MS_SKY) + s];
                jsum[3 * i] += ps * l.x;
                jsum[(3 * i) + 1] += ps * l.y;
                jsum[(3 * i) + 2] += ps * l.z;
            }
            for (f = 0; f < 6; f++) {
                gr_real cs = (face_n[f][0] * wd.x) + (face_n[f][1] * wd.y) + (face_n[f][2] * wd.z);
                if (cs > GR_R(0.0)) {
                    cube[3 * f] += cs * l.x;
                    cube[(3 * f) + 1] += cs * l.y;
                    cube[(3 * f) + 2] += cs * l.z;
                }
            }
        }
        /* the sun */
        if (tr->sun_up) {
            gr_real v = gr_transport_sun_visible(tr, p);
            if (v > GR_R(0.0)) {
                gr_vec3 es = gr__tr_sun_at(tr, -p.y / tr->sun_w.y, v);
                for (i = 0; i < GR_TR_MS_D; i++) {
                    gr_real ps = tab[TAB_PSUN + i];
                    jsum[3 * i] += ps * es.x;
                    jsum[(3 * i) + 1] += ps * es.y;
                    jsum[(3 * i) + 2] += ps * es.z;
                }
                for (f = 0; f < 6; f++) {
                    gr_real cs = (face_n[f][0] * tr->sun_w.x) + (face_n[f][1] * tr->sun_w.y) +
                                 (face_n[f][2] * tr->sun_w.z);
                    if (cs > GR_R(0.0)) {
                        cube[3 * f] += cs * es.x;
                        cube[(3 * f) + 1] += cs * es.y;
                        cube[(3 * f) + 2] += cs * es.z;
                    }
                }
            }
        }
    }
    for (i = 0; i < GR_TR_MS_D; i++) {
        jc[3 * i] = (float)(tr->sigma_s.x * jsum[3 * i]);
        jc[(3 * i) + 1] = (float)(tr->sigma_s.y * jsum[(3 * i) + 1]);
        jc[(3 * i) + 2] = (float)(tr->sigma_s.z * jsum[(3 * i) + 2]);
    }
    for (k = 0; k < 18u; k++) {
        ec[k] = (float)cube[k];
    }
}

/* PH_CELLS, cell m (m its lowest corner): for a cell that a wall cuts
 * (not MS_CLEAN), which of its corners in the water each of its
 * MS_SUBCELLS sub-cells sees from its centre along a clear segment
 * (ms_sub, a bit a corner; 0: none, and the reads fall back on the
 * corners in sight of the nearest). A point then reads the light of the
 * water it is in, not of the water behind the wall. */
static void cell_item(gr_transport *tr, size_t m)
{
    size_t plane = plane_of(tr), r = m % plane;
    int cx = (int)(r % (size_t)tr->ms_nx), cz = (int)(r / (size_t)tr->ms_nx), q = 0, k = 0, l = 0;
    uint8_t *out = &tr->ms_sub[m * MS_SUBCELLS];
    gr_vec3 c[8];
    for (k = 0; k < MS_SUBCELLS; k++) {
        out[k] = 0u;
    }
    if (cx > tr->ms_nx - 2 || cz > tr->ms_nz - 2 || m / plane > (size_t)(tr->ms_ny - 2) ||
        (tr->ms_conn[m] & MS_CLEAN) || tr->mesh == NULL || tr->mesh->n_tris == 0) {
        return;
    }
    for (q = 0; q < 8; q++) {
        c[q] = node_pos(tr, m + ((size_t)(q >> 2) * plane) + (size_t)(((q >> 1) & 1) * tr->ms_nx) +
                               (size_t)(q & 1),
                        &l);
    }
    for (k = 0; k < MS_SUBCELLS; k++) {
        gr_real u = ((gr_real)(k % MS_SUBCELL) + GR_R(0.5)) / (gr_real)MS_SUBCELL;
        gr_real v = ((gr_real)((k / MS_SUBCELL) % MS_SUBCELL) + GR_R(0.5)) / (gr_real)MS_SUBCELL;
        gr_real w = ((gr_real)(k / (MS_SUBCELL * MS_SUBCELL)) + GR_R(0.5)) / (gr_real)MS_SUBCELL;
        gr_vec3 p = gr_v3(c[0].x + (u * (c[1].x - c[0].x)), c[0].y + (w * (c[4].y - c[0].y)),
                          c[0].z + (v * (c[2].z - c[0].z)));
        uint8_t mask = 0u;
        for (q = 0; q < 8; q++) {
            size_t nq = m + ((size_t)(q >> 2) * plane) + (size_t)(((q >> 1) & 1) * tr->ms_nx) +
                        (size_t)(q & 1);
            gr_vec3 d = gr_v3_sub(c[q], p);
            gr_real len = gr_sqrtf(gr_v3_dot(d, d));
            if (tr->ms_w[nq] > 0.0f &&
                !gr__tr_occluded(tr, p, gr_v3_scale(d, GR_R(1.0) / len), len)) {
                mask = (uint8_t)(mask | (1u << q));
            }
        }
        out[k] = mask;
    }
}

/* Phases PH_ORDER0.., node m: L_k by marching every cell, then J_(k+1) and E_k
 * for the next order, and their shares of the pixels' J and the floor's
 * E_d (times the tail's factor on the last order). */
static void order_item(gr_transport *tr, size_t m)
{
    const float *tab = tr->ms_tab;
    size_t plane = plane_of(tr), r = m % plane, k = 0;
    float *jn = &tr->ms_jn[m * (3u * GR_TR_MS_D)], *en = &tr->ms_en[m * 18u];
    const float *geo = &tr->ms_t[m * (2u * GR_TR_MS_D)];
    const int32_t *pr = &tr->ms_prim[m * (size_t)GR_TR_MS_D];
    int lev = 0, i = 0, j = 0, f = 0;
    gr_vec3 p = node_pos(tr, m, &lev), L[GR_TR_MS_D];
    ms_steps st;
    gr_real h0 = GR_R(0.75) * gr_minr(gr_minr((tr->x1 - tr->x0) / (gr_real)(tr->ms_nx - 1),
                                              (tr->z1 - tr->z0) / (gr_real)(tr->ms_nz - 1)),
                                      tr->depth / (gr_real)(tr->ms_ny - 1));
    int last = (tr->ms_phase == PH_ORDER0 + tr->ms_orders - 1);
    if (!(tr->ms_w[m] > 0.0f)) {
        for (k = 0; k < 3u * GR_TR_MS_D; k++) {
            jn[k] = 0.0f;
        }
        for (k = 0; k < 18u; k++) {
            en[k] = 0.0f;
        }
        return;
    }
    steps_init(tr, h0, &st);
    for (i = 0; i < GR_TR_MS_D; i++) {
        L[i] = march(tr, p, i, gr_v3_scale(march_dir(m, i), GR_R(-1.0)), &geo[2 * i], pr[i], &st);
    }
    for (i = 0; i < GR_TR_MS_D; i++) {
        const float *row = &tab[TAB_PM + (i * GR_TR_MS_D)];
        gr_vec3 s = gr_v3(0.0f, 0.0f, 0.0f);
        for (j = 0; j < GR_TR_MS_D; j++) {
            s = gr_v3_madd(s, L[j], row[j]);
        }
        s = gr_v3_mul(s, tr->sigma_s);
        jn[3 * i] = (float)s.x;
        jn[(3 * i) + 1] = (float)s.y;
        jn[(3 * i) + 2] = (float)s.z;
    }
    for (f = 0; f < 6; f++) {
        gr_vec3 s = gr_v3(0.0f, 0.0f, 0.0f);
        for (j = 0; j < GR_TR_MS_D; j++) {
            s = gr_v3_madd(s, L[j], tab[TAB_FACE + (6 * j) + f]);
        }
        en[3 * f] = (float)s.x;
        en[(3 * f) + 1] = (float)s.y;
        en[(3 * f) + 2] = (float)s.z;
    }
    {
        gr_real rho[3] = {tr->ms_rho.x, tr->ms_rho.y, tr->ms_rho.z}, tl[3], ss[3];
        int c = 0;
        float *out = &tr->ms_j[m * (3u * GR_TR_MS_DIRS)];
        ss[0] = tr->sigma_s.x;
        ss[1] = tr->sigma_s.y;
        ss[2] = tr->sigma_s.z;
        for (c = 0; c < 3; c++) {
            tl[c] = last ? GR_R(1.0) / (GR_R(1.0) - gr_clampr(rho[c], GR_R(0.0), MS_TAIL_MAX)) : GR_R(1.0);
        }
        for (k = 0; k < (size_t)GR_TR_MS_DIRS; k++) {
            const float *pv = &tab[TAB_PV + (k * GR_TR_MS_D)];
            gr_vec3 s = gr_v3(0.0f, 0.0f, 0.0f);
            for (j = 0; j < GR_TR_MS_D; j++) {
                s = gr_v3_madd(s, L[j], pv[j]);
            }
            out[k] = (float)(out[k] + (tl[0] * ss[0] * s.x));
            out[GR_TR_MS_DIRS + k] = (float)(out[GR_TR_MS_DIRS + k] + (tl[1] * ss[1] * s.y));
            out[(2 * GR_TR_MS_DIRS) + k] =
                (float)(out[(2 * GR_TR_MS_DIRS) + k] + (tl[2] * ss[2] * s.z));
        }
        for (f = 0; f < 6; f++) {
            for (c = 0; c < 3; c++) {
                float *o = &tr->ms_cube[(m * 18u) + (size_t)((3 * f) + c)];
                *o = (float)(*o + (tl[c] * en[(3 * f) + c]));
            }
        }
        if (lev == tr->ms_ny - 1) {
            for (c = 0; c < 3; c++) {
                tr->ms_floor[(r * 3u) + (size_t)c] =
                    (float)(tr->ms_floor[(r * 3u) + (size_t)c] + (tl[c] * en[(3 * 2) + c]));
            }
        }
    }
}

/* The grid's rings of views: radii on the disc of q = n (w_v.x, w_v.z)
 * (1 = the critical angle: the air's horizon). Cameras near the water
 * look mostly at grazing views, where J rises steeply toward the edge
 * (light travelling sideways, scattered forward toward the eye): the
 * outer rings are closer together. */
static const gr_real ms_ring[GR_TR_MS_RINGS] = {0.55f, 0.85f, 1.0f};
static const gr_real ms_cos[GR_TR_MS_AZ] = {1.0f,  0.70710678f,  0.0f, -0.70710678f,
                                            -1.0f, -0.70710678f, 0.0f, 0.70710678f};
static const gr_real ms_sin[GR_TR_MS_AZ] = {0.0f,  0.70710678f,  1.0f, 0.70710678f,
                                            0.0f,  -0.70710678f, -1.0f, -0.70710678f};

void gr__tr_ms_views(gr_transport *tr)
{
    gr_real s = GR_R(1.0) / tr->ior;
    int r = 0, a = 0;
    tr->ms_wv[0] = gr_v3(0.0f, -1.0f, 0.0f);
    for (r = 0; r < GR_TR_MS_RINGS; r++) {
        for (a = 0; a < GR_TR_MS_AZ; a++) {
            gr_real qx = ms_ring[r] * ms_cos[a], qz = ms_ring[r] * ms_sin[a];
            gr_real q2 = ms_ring[r] * ms_ring[r];
            tr->ms_wv[1 + (r * GR_TR_MS_AZ) + a] =
                gr_v3(qx * s, -gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (q2 * s * s))), qz * s);
        }
    }
}

void gr__tr_ms_stencil(gr_real qx, gr_real qz, int *vi, gr_real *vw)
{
    gr_real q = gr_minr(gr_sqrtf((qx * qx) + (qz * qz)), GR_R(1.0));
    gr_real ph = gr_atan2f(qz, qx), t = 0, f = 0;
    int a = 0, b = 0, r = 0, hi = 1; /* hi: the outer ring's first view */
    if (ph < GR_R(0.0)) {
        ph += GR_R(2.0) * GR_PIF;
    }
    t = ph * ((gr_real)GR_TR_MS_AZ / (GR_R(2.0) * GR_PIF));
    a = (int)t;
    t -= (gr_real)a;
    a %= GR_TR_MS_AZ;
    b = (a + 1) % GR_TR_MS_AZ;
    if (q < ms_ring[0]) {
        /* between the centre (both inner views) and the first ring */
        f = q / ms_ring[0];
        vi[0] = vi[1] = 0;
    } else {
        /* between rings r and r + 1 */
        for (r = 0; r < GR_TR_MS_RINGS - 2 && q > ms_ring[r + 1]; r++) {
        }
        f = gr_clampr((q - ms_ring[r]) / (ms_ring[r + 1] - ms_ring[r]), GR_R(0.0), GR_R(1.0));
        vi[0] = 1 + (r * GR_TR_MS_AZ) + a;
        vi[1] = 1 + (r * GR_TR_MS_AZ) + b;
        hi = 1 + ((r + 1) * GR_TR_MS_AZ);
    }
    vi[2] = hi + a;
    vi[3] = hi + b;
    vw[0] = (GR_R(1.0) - f) * (GR_R(1.0) - t);
    vw[1] = (GR_R(1.0) - f) * t;
    vw[2] = f * (GR_R(1.0) - t);
    vw[3] = f * t;
}

uint32_t gr_transport_ms_points(const gr_transport *tr)
{
    if (tr->ms_j == NULL || tr->ms_done) {
        return 0u;
    }
    return (tr->ms_phase == PH_TABLES) ? (uint32_t)GR_TR_MS_D : (uint32_t)nodes_of(tr);
}

void gr_transport_ms(gr_transport *tr, const gr_sky *sky, uint32_t i0, uint32_t i1)
{
    uint32_t i = 0, n = gr_transport_ms_points(tr);
    for (i = i0; i < i1 && i < n; i++) {
        if (tr->ms_phase == PH_TABLES) {
            tables_item(tr, (int)i);
        } else if (tr->ms_phase == PH_SOURCES) {
            sources_item(tr, sky, (size_t)i);
        } else if (tr->ms_phase == PH_CELLS) {
            cell_item(tr, (size_t)i);
        } else {
            order_item(tr, (size_t)i);
        }
    }
}

void gr_transport_ms_finish(gr_transport *tr)
{
    if (tr->ms_j == NULL || tr->ms_done) {
        return;
    }
    if (tr->ms_phase == PH_TABLES) {
        tables_finish(tr);
        tr->ms_rho = gr_v3(0.0f, 0.0f, 0.0f);
    } else if (tr->ms_phase == PH_SOURCES) {
        /* mark the cells whose corners are all water and all in sight of
         * each other: their reads skip the checks */
        size_t m = 0, n = nodes_of(tr), plane = plane_of(tr);
        for (m = 0; m < n; m++) {
            size_t r = m % plane;
            int cx = (int)(r % (size_t)tr->ms_nx), cz = (int)(r / (size_t)tr->ms_nx), q = 0, ok = 0;
            if (cx > tr->ms_nx - 2 || cz > tr->ms_nz - 2 || m / plane > (size_t)(tr->ms_ny - 2)) {
                continue;
            }
            ok = ((tr->ms_conn[m] & MS_ALL_PAIRS) == MS_ALL_PAIRS);
            for (q = 0; q < 8 && ok; q++) {
                ok = (tr->ms_w[m + ((size_t)(q >> 2) * plane) + (size_t)(((q >> 1) & 1) * tr->ms_nx) +
                               (size_t)(q & 1)] > 0.0f);
            }
            if (ok) {
                tr->ms_conn[m] |= MS_CLEAN;
            }
        }
    } else if (tr->ms_phase >= PH_ORDER0) {
        /* the ratio of this order's J to the last one's, per channel
         * (over the whole grid, in node order), for the tail; then the
         * next order's buffers become the current ones */
        size_t n = nodes_of(tr) * (3u * GR_TR_MS_D), k = 0;
        double sn[3] = {0, 0, 0}, sc[3] = {tr->ms_jsum[0], tr->ms_jsum[1], tr->ms_jsum[2]};
        float *t = tr->ms_jc;
        for (k = 0; k < n; k++) {
            sn[k % 3u] += (double)tr->ms_jn[k];
        }
        tr->ms_jsum[0] = sn[0];
        tr->ms_jsum[1] = sn[1];
        tr->ms_jsum[2] = sn[2];
        tr->ms_rho = gr_v3((sc[0] > 0.0) ? (gr_real)(sn[0] / sc[0]) : GR_R(0.0),
                           (sc[1] > 0.0) ? (gr_real)(sn[1] / sc[1]) : GR_R(0.0),
                           (sc[2] > 0.0) ? (gr_real)(sn[2] / sc[2]) : GR_R(0.0));
        tr->ms_jc = tr->ms_jn;
        tr->ms_jn = t;
        t = tr->ms_ec;
        tr->ms_ec = tr->ms_en;
        tr->ms_en = t;
    } else if (tr->ms_phase == PH_CELLS) {
        size_t n = nodes_of(tr) * (3u * GR_TR_MS_D), k = 0;
        double sc[3] = {0, 0, 0};
        for (k = 0; k < n; k++) {
            sc[k % 3u] += (double)tr->ms_jc[k];
        }
        tr->ms_jsum[0] = sc[0];
        tr->ms_jsum[1] = sc[1];
        tr->ms_jsum[2] = sc[2];
    }
    tr->ms_phase++;
    if (tr->ms_phase >= PH_ORDER0 + tr->ms_orders) {
        tr->ms_done = 1;
    }
}
