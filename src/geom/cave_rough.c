/*
 * cave_rough.c - a rough-rock sea cave of about 130 k triangles, generated
 * in code: the benchmark mesh "like a scanned grotto" (issue 3, item 5).
 *
 * The layout is the built-in cave's (cave.c, docs/cave.md): a chamber
 * along -z from z = 0 to z = -56 with vertical walls down to y = -40 and a
 * half-ellipse vault, the entrance slab between z = 0 and z = 2.5 pierced
 * by the entrance hole (x in [-1, 1], y in [-0.3, 1]) and the submerged
 * opening (x in [-2.25, 2.25], y in [-6.3, -1.8]), each lined with a
 * tunnel, and the cliff top at y = 25 back to z = -70. The layout
 * tables, the mesh builder's primitives, the value noise, the tunnels, the
 * cliff top and the zipper are shared with cave.c (cave_common.c, declared
 * in cave_int.h). What differs is the tessellation and the rock:
 *   - the chamber is TUBE_STATIONS rings of TUBE_RING vertices (about
 *     0.35 m apart on the walls and 0.38 m between rings), displaced along
 *     the cross-section normal (and a little along z) by four octaves of
 *     hash-based value noise (features of 6, 2.5, 1.1 and 0.45 m), damped
 *     near the mouth;
 *   - the slab's inner face is a 0.5 m grid round the openings, zipped to
 *     the fine mouth ring as in cave.c (the same greedy pseudo-angle
 *     zipper);
 *   - the cliff is a grid of about 1.25 m (0.5 m inside the openings'
 *     lines, which it shares with the inner face and the tunnels), its
 *     relief made of the same four-octave noise.
 *
 * Invariants (as cave.c): counting and building run the same code, so
 * gr_cave_rough_counts() returns exactly what gr_cave_rough_build()
 * writes; every index < n_verts; every triangle is counter-clockwise seen
 * from open space; surfaces that meet share identical edge endpoints (the
 * hole lines are subdivided by one function with the same arguments for
 * every face that uses them), so there are no T-junctions and the
 * watertight ray test finds no crack.
 *
 * Determinism: only float +, -, *, /, the correctly rounded gr_sqrtf and
 * the exact gr_floorf, integer hashing, no trigonometry (the vault uses
 * the rational parametrisation of the circle), in a fixed order; with
 * -ffp-contract=off the bytes are the same on every platform
 * (tests/geom/test_cave_rough.c pins a checksum). Freestanding: no libc.
 */
#include "cave_int.h"

/* The chamber's ring: NWALL vertices up each wall (from the bottom corner
 * to just below the water line), ARCH_N over the vault (springline to
 * springline), NBOT along the bottom between the corners. */
#define NWALL 110
#define ARCH_N 120
#define NBOT 60
#define TUBE_RING (2 * NWALL + ARCH_N + NBOT)
#define TUBE_STATIONS 150
#define NOISE_SEED 0x726f756768636176ULL /* "roughcav" */

/* Grid spacings, m: the inner face and the openings' lines, the cliff. */
#define H_FINE 0.5f
#define H_CLIFF 1.25f
#define MAX_LINES 160 /* per axis, for any face; checked by the counts */

/* The base grid lines, the openings and the profile knots are cave.c's
 * (shared: gr__cave_* in cave_int.h and cave_common.c); the hole edges
 * are among the lines. */
/* The box round both openings: intervals inside it get H_FINE on every
 * face, so the tunnels' rims match both faces. */
#define OPEN_X0 (-2.25f)
#define OPEN_X1 2.25f
#define OPEN_Y0 (-6.3f)
#define OPEN_Y1 1.0f

/* Subdivided grid lines of one face axis. */
typedef struct lines {
    float v[MAX_LINES];
    uint32_t n;
} lines;

typedef struct builder {
    gr__cave_mesh m; /* the mesh so far (cave_int.h) */
    uint32_t mouth_first;
    gr_vec3 mouth[TUBE_RING];
    lines ix, iy, ox, oy; /* the inner face's and the cliff's lines */
    /* The last grid's outline, as vertex indices: its bottom and top rows
     * (by column) and its left and right columns (by row). */
    uint32_t row_lo[MAX_LINES], row_hi[MAX_LINES], col_lo[MAX_LINES], col_hi[MAX_LINES];
} builder;

/* Four octaves, about [-1.4, 1.4]. The finer octaves fall off faster than
 * 1/f so the surface slope stays moderate at the 0.35 m tessellation (no
 * folds); fine weighs the two finest (0 at the mouth, 1 inside). */
static float rock_noise(gr_vec3 p, uint64_t seed, float fine)
{
    float n1 = gr__cave_value_noise(gr_v3_scale(p, 1.0f / 6.0f), seed);
    float n2 = gr__cave_value_noise(gr_v3_scale(p, 1.0f / 2.5f), seed ^ 0x5bd1e995ULL);
    float n3 = gr__cave_value_noise(gr_v3_scale(p, 1.0f / 1.1f), seed ^ 0x27d4eb2f165667c5ULL);
    float n4 = gr__cave_value_noise(gr_v3_scale(p, 1.0f / 0.45f), seed ^ 0x85ebca77c2b2ae63ULL);
    return (0.7f * n1) + (0.45f * n2) + (fine * ((0.18f * n3) + (0.07f * n4)));
}

/* Roughness amplitude (m) and the fine octaves' weight at f: small at the
 * mouth, whose ring must stay star-shaped round the inner face's centre
 * for the zipper, full from f = 0.12 on. */
static float rough_amp(float f) { return 0.3f + (0.7f * gr__cave_smooth01(f / 0.12f)); }
static float rough_fine(float f) { return gr__cave_smooth01(f / 0.12f); }

/* The lines of one axis: each base interval [a, b] cut into
 * ceil((b - a) / h) equal pieces, h = H_FINE inside [lo, hi] (the
 * openings' box) and h_out elsewhere. The same a, b, h give the same
 * floats on every face. */
static void make_lines(lines *l, const float *base, size_t n, float lo, float hi, float h_out)
{
    size_t i;
    l->n = 0;
    for (i = 0; i + 1 < n; i++) {
        float a = base[i], b = base[i + 1];
        float h = (a >= lo && b <= hi) ? H_FINE : h_out;
        uint32_t k, m = (uint32_t)((b - a) / h);
        if ((float)m * h < b - a) {
            m++;
        }
        for (k = 0; k < m; k++) {
            if (l->n + 1 < MAX_LINES) {
                l->v[l->n++] = a + (((b - a) * (float)k) / (float)m);
            }
        }
    }
    l->v[l->n++] = base[n - 1];
}

/* One ring vertex, undisplaced, and its outward direction. The ring runs
 * clockwise seen from +z: up the left wall from the bottom corner, over
 * the vault, down the right wall to its bottom corner, back along the
 * bottom. */
static void ring_point(int k, float hw, float roof, float *x, float *y, float *nx, float *ny)
{
    if (k < NWALL) {
        *x = -hw;
        *y = GR__CAVE_WALL_BOTTOM - ((GR__CAVE_WALL_BOTTOM * (float)k) / (float)NWALL);
        *nx = -1.0f;
        *ny = 0.0f;
    } else if (k < NWALL + ARCH_N) {
        /* The vault by the rational parametrisation of the circle, as in
         * cave.c: t = 0 at a springline, 1 at the crown. */
        int j = k - NWALL;
        float q = 1.0f - ((2.0f * (float)j) / (float)(ARCH_N - 1));
        float t = 1.0f - gr_absr(q);
        float den = 1.0f + (t * t);
        float c = (1.0f - (t * t)) / den;
        float s = (2.0f * t) / den;
        float ex, ey, len;
        *x = (q > 0.0f) ? -(hw * c) : (hw * c);
        *y = roof * s;
        ex = *x / (hw * hw);
        ey = *y / (roof * roof);
        len = gr_sqrtf((ex * ex) + (ey * ey));
        *nx = ex / len;
        *ny = ey / len;
    } else if (k < (2 * NWALL) + ARCH_N) {
        int j = k - (NWALL + ARCH_N); /* 0 just below the springline */
        *x = hw;
        *y = (GR__CAVE_WALL_BOTTOM * (float)(j + 1)) / (float)NWALL;
        *nx = 1.0f;
        *ny = 0.0f;
        if (j + 1 == NWALL) {
            *y = GR__CAVE_WALL_BOTTOM; /* the right bottom corner */
        }
    } else {
        int j = k - ((2 * NWALL) + ARCH_N); /* 0 next to the right corner */
        *x = hw - ((2.0f * hw * (float)(j + 1)) / (float)(NBOT + 1));
        *y = GR__CAVE_WALL_BOTTOM;
        *nx = 0.0f;
        *ny = -1.0f;
    }
}

static void build_tube(builder *b)
{
    uint32_t first = b->m.nv, centre;
    int s, k;
    b->mouth_first = first;
    for (s = 0; s < TUBE_STATIONS; s++) {
        float z = GR__CAVE_TUBE_FRONT_Z
                  - (((float)s * (GR__CAVE_TUBE_FRONT_Z - GR__CAVE_TUBE_BACK_Z))
                     / (float)(TUBE_STATIONS - 1));
        float f = gr_clampr(-z / GR__CAVE_LENGTH, 0.0f, 1.0f);
        float hw = gr__cave_profile(gr__cave_knot_halfw, f);
        float roof = gr__cave_profile(gr__cave_knot_roof, f);
        float xc = gr__cave_profile(gr__cave_knot_xc, f);
        float amp = rough_amp(f), fine = rough_fine(f);
        for (k = 0; k < TUBE_RING; k++) {
            float x, y, nx, ny, d, dz;
            gr_vec3 p;
            ring_point(k, hw, roof, &x, &y, &nx, &ny);
            p = gr_v3(xc + x, y, z);
            d = amp * rock_noise(p, NOISE_SEED, fine);
            /* The mouth ring keeps z = 0 exactly: the inner face shares
             * it. Elsewhere the z jitter stays well under the ring
             * spacing, so rings never cross. */
            dz = (s == 0) ? 0.0f : (0.25f * amp * rock_noise(p, NOISE_SEED + 1u, fine));
            p = gr_v3(p.x + (d * nx), p.y + (d * ny), p.z + dz);
            if (s == 0) {
                b->mouth[k] = p;
            }
            gr__cave_add_vert(&b->m, p);
        }
    }
    {
        float roof = gr__cave_profile(gr__cave_knot_roof, 1.0f);
        gr_vec3 p = gr_v3(gr__cave_profile(gr__cave_knot_xc, 1.0f),
                          0.5f * (GR__CAVE_WALL_BOTTOM + roof), GR__CAVE_TUBE_BACK_Z - 2.5f);
        float d = 0.9f * rock_noise(p, NOISE_SEED, 1.0f);
        centre = gr__cave_add_vert(&b->m, gr_v3(p.x, p.y, p.z + d));
    }
    for (s = 0; s + 1 < TUBE_STATIONS; s++) {
        for (k = 0; k < TUBE_RING; k++) {
            int k1 = (k + 1 == TUBE_RING) ? 0 : k + 1;
            uint32_t a = first + (uint32_t)(s * TUBE_RING + k);
            uint32_t a1 = first + (uint32_t)(s * TUBE_RING + k1);
            uint32_t c = first + (uint32_t)((s + 1) * TUBE_RING + k);
            uint32_t c1 = first + (uint32_t)((s + 1) * TUBE_RING + k1);
            gr__cave_add_quad(&b->m, a, c, c1, a1);
        }
    }
    for (k = 0; k < TUBE_RING; k++) {
        int k1 = (k + 1 == TUBE_RING) ? 0 : k + 1;
        uint32_t last = first + (uint32_t)((TUBE_STATIONS - 1) * TUBE_RING);
        gr__cave_add_tri(&b->m, centre, last + (uint32_t)k1, last + (uint32_t)k);
    }
}

/* The cliff's relief (m, 0 to 0.5), as cave.c's but from the four-octave
 * noise: 0 within 1 m of the openings and on the outline. */
static float cliff_relief(float x, float y)
{
    float ax = gr_absr(x);
    float d = gr_maxr(gr_maxr(ax - 2.25f, 0.0f), gr_maxr(gr_maxr(-6.3f - y, y - 1.0f), 0.0f));
    float w = gr__cave_smooth01((d - 1.0f) / 4.0f) * gr__cave_smooth01((60.0f - ax) / 15.0f)
              * gr__cave_smooth01((GR__CAVE_CLIFF_TOP - y) / 5.0f)
              * gr__cave_smooth01((y - GR__CAVE_WALL_BOTTOM) / 10.0f);
    float n = gr_clampr(
        (rock_noise(gr_v3(x, y, GR__CAVE_SLAB_OUT_Z), NOISE_SEED + 2u, 1.0f) + 1.4f) / 2.8f, 0.0f,
        1.0f);
    return 0.5f * w * n;
}

/* A grid in the plane z = const over xs x ys, hole cells (and the vertices
 * strictly inside the holes, which no cell uses) left out, facing +z
 * (front = 1) or -z (front = 0); with rough, each vertex recedes by
 * cliff_relief. Row by row: rows j - 1 and j are kept, as vertex indices
 * (UINT32_MAX: left out), and the cells between them emitted. The caller
 * gets the grid's outline in b->row_lo and the rest. */
static void build_grid(builder *b, const lines *xs, const lines *ys, float z, int front, int rough)
{
    uint32_t row[2][MAX_LINES];
    uint32_t nx = xs->n, ny = ys->n;
    uint32_t i, j;
    for (j = 0; j < ny; j++) {
        uint32_t *cur = row[j & 1u], *prev = row[(j + 1u) & 1u];
        for (i = 0; i < nx; i++) {
            float dz = rough ? cliff_relief(xs->v[i], ys->v[j]) : 0.0f;
            cur[i] = gr__cave_in_hole(xs->v[i], ys->v[j])
                         ? UINT32_MAX
                         : gr__cave_add_vert(&b->m, gr_v3(xs->v[i], ys->v[j], z - dz));
            if (j == 0) {
                b->row_lo[i] = cur[i];
            }
            if (j + 1 == ny) {
                b->row_hi[i] = cur[i];
            }
        }
        b->col_lo[j] = cur[0];
        b->col_hi[j] = cur[nx - 1];
        if (j == 0) {
            continue;
        }
        for (i = 0; i + 1 < nx; i++) {
            uint32_t v00 = prev[i], v10 = prev[i + 1], v01 = cur[i], v11 = cur[i + 1];
            if (gr__cave_in_hole(0.5f * (xs->v[i] + xs->v[i + 1]),
                                 0.5f * (ys->v[j - 1] + ys->v[j]))) {
                continue;
            }
            /* (x, y) -> (x+1, y) -> (x+1, y+1) is counter-clockwise seen
             * from +z. */
            if (front) {
                gr__cave_add_quad(&b->m, v00, v10, v11, v01);
            } else {
                gr__cave_add_quad(&b->m, v00, v01, v11, v10);
            }
        }
    }
}

#define MAX_RECT_LOOP (4 * MAX_LINES)

/* The slab's inner face: the fine grid round the openings, zipped to the
 * mouth ring (cave.c's build_inner_face, with loops of any length). */
static void build_inner_face(builder *b)
{
    uint32_t nx = b->ix.n, ny = b->iy.n;
    uint32_t rect[MAX_RECT_LOOP];
    float ar[MAX_RECT_LOOP];
    float cx = 0.5f * (b->ix.v[0] + b->ix.v[nx - 1]);
    float cy = 0.5f * (b->iy.v[0] + b->iy.v[ny - 1]);
    uint32_t i, j, n = 0, n_rect;

    build_grid(b, &b->ix, &b->iy, GR__CAVE_SLAB_IN_Z, 0, 0);
    /* The outline counter-clockwise from +z: the bottom row left to
     * right, the right column up, the top row right to left, the left
     * column down; with each vertex's grid position for its angle. */
    for (i = 0; i + 1 < nx; i++) {
        ar[n] = gr__cave_pseudo_angle(b->ix.v[i] - cx, b->iy.v[0] - cy);
        rect[n++] = b->row_lo[i];
    }
    for (j = 0; j + 1 < ny; j++) {
        ar[n] = gr__cave_pseudo_angle(b->ix.v[nx - 1] - cx, b->iy.v[j] - cy);
        rect[n++] = b->col_hi[j];
    }
    for (i = nx - 1; i > 0; i--) {
        ar[n] = gr__cave_pseudo_angle(b->ix.v[i] - cx, b->iy.v[ny - 1] - cy);
        rect[n++] = b->row_hi[i];
    }
    for (j = ny - 1; j > 0; j--) {
        ar[n] = gr__cave_pseudo_angle(b->ix.v[0] - cx, b->iy.v[j] - cy);
        rect[n++] = b->col_lo[j];
    }
    n_rect = n;
    gr__cave_zip(&b->m, rect, ar, n_rect, b->mouth_first, b->mouth, TUBE_RING, cx, cy);
}

static void build(builder *b)
{
    /* The inner face is fine everywhere; the cliff is fine only inside the
     * openings' box, whose lines (and so the tunnels' rims) both share. */
    make_lines(&b->ix, gr__cave_inner_x, GR__CAVE_N_INNER_X, OPEN_X0, OPEN_X1, H_FINE);
    make_lines(&b->iy, gr__cave_inner_y, GR__CAVE_N_INNER_Y, OPEN_Y0, OPEN_Y1, H_FINE);
    make_lines(&b->ox, gr__cave_outer_x, GR__CAVE_N_OUTER_X, OPEN_X0, OPEN_X1, H_CLIFF);
    make_lines(&b->oy, gr__cave_outer_y, GR__CAVE_N_OUTER_Y, OPEN_Y0, OPEN_Y1, H_CLIFF);
    build_tube(b);
    build_inner_face(b);
    build_grid(b, &b->ox, &b->oy, GR__CAVE_SLAB_OUT_Z, 1, 1);
    gr__cave_build_tunnel(&b->m, b->ix.v, b->ix.n, b->iy.v, b->iy.n, gr__cave_holes[0]);
    gr__cave_build_tunnel(&b->m, b->ix.v, b->ix.n, b->iy.v, b->iy.n, gr__cave_holes[1]);
    gr__cave_build_plateau(&b->m, b->ox.v, b->ox.n, b->oy.v, b->oy.n);
}

static void builder_init(builder *b, gr_vec3 *verts, uint32_t *idx)
{
    b->m.verts = verts;
    b->m.idx = idx;
    b->m.nv = 0;
    b->m.nt = 0;
    b->mouth_first = 0;
}

void gr_cave_rough_counts(uint32_t *n_verts, uint32_t *n_tris)
{
    builder b;
    builder_init(&b, NULL, NULL);
    build(&b);
    if (n_verts != NULL) {
        *n_verts = b.m.nv;
    }
    if (n_tris != NULL) {
        *n_tris = b.m.nt;
    }
}

void gr_cave_rough_build(gr_vec3 *verts, uint32_t *idx, gr_mesh *mesh)
{
    builder b;
    builder_init(&b, verts, idx);
    build(&b);
    if (mesh != NULL) {
        mesh->verts = verts;
        mesh->idx = idx;
        mesh->n_verts = b.m.nv;
        mesh->n_tris = b.m.nt;
    }
}
