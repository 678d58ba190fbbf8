/*
 * cave_rough.c - a rough-rock sea cave of about 130 k triangles, generated
 * in code: the benchmark mesh "like a scanned grotto" (issue 3, item 5).
 *
 * The layout is the built-in cave's (cave.c, docs/cave.md): a chamber
 * along -z from z = 0 to z = -56 with vertical walls down to y = -40 and a
 * half-ellipse vault, the entrance slab between z = 0 and z = 2.5 pierced
 * by the entrance hole (x in [-1, 1], y in [-0.3, 1]) and the submerged
 * opening (x in [-2.25, 2.25], y in [-6.3, -1.8]), each lined with a
 * tunnel, and the cliff top at y = 25 back to z = -70. What differs is the
 * tessellation and the rock:
 *   - the chamber is TUBE_STATIONS rings of TUBE_RING vertices (about
 *     0.35 m apart on the walls and 0.38 m between rings), displaced along
 *     the cross-section normal (and a little along z) by four octaves of
 *     hash-based value noise (features of 6, 2.5, 1.1 and 0.45 m), damped
 *     near the mouth;
 *   - the slab's inner face is a 0.5 m grid round the openings, zipped to
 *     the fine mouth ring as in cave.c (greedy pseudo-angle zipper);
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
#include "grotto/geom.h"

/* The chamber's ring: NWALL vertices up each wall (from the bottom corner
 * to just below the water line), ARCH_N over the vault (springline to
 * springline), NBOT along the bottom between the corners. */
#define NWALL 110
#define ARCH_N 120
#define NBOT 60
#define TUBE_RING (2 * NWALL + ARCH_N + NBOT)
#define TUBE_STATIONS 150
#define TUBE_FRONT_Z 0.0f
#define TUBE_BACK_Z (-56.0f)
#define CAVE_LENGTH 56.0f
#define WALL_BOTTOM (-40.0f)
#define SLAB_IN_Z 0.0f
#define SLAB_OUT_Z 2.5f
#define CLIFF_TOP 25.0f
#define PLATEAU_BACK_Z (-70.0f)
#define NOISE_SEED 0x726f756768636176ULL /* "roughcav" */

/* Grid spacings, m: the inner face and the openings' lines, the cliff. */
#define H_FINE 0.5f
#define H_CLIFF 1.25f
#define MAX_LINES 160 /* per axis, for any face; checked by the counts */

/* Base lines of the faces (as cave.c); the hole edges are among them. */
static const float inner_x[] = {-3.5f, -2.25f, -1.0f, 1.0f, 2.25f, 3.5f};
static const float inner_y[] = {-7.5f, -6.3f, -1.8f, -0.3f, 1.0f, 2.0f};
static const float outer_x[] = {-60.0f, -15.0f, -9.0f, -5.0f, -2.25f, -1.0f,
                                1.0f,   2.25f,  5.0f,  9.0f, 15.0f,  60.0f};
static const float outer_y[] = {-40.0f, -6.3f, -1.8f, -0.3f, 1.0f, 3.5f, 6.5f, 10.0f, 14.5f, 25.0f};
#define N_INNER_X (sizeof inner_x / sizeof inner_x[0])
#define N_INNER_Y (sizeof inner_y / sizeof inner_y[0])
#define N_OUTER_X (sizeof outer_x / sizeof outer_x[0])
#define N_OUTER_Y (sizeof outer_y / sizeof outer_y[0])

static const float holes[2][4] = {
    {-1.0f, 1.0f, -0.3f, 1.0f},    /* the entrance */
    {-2.25f, 2.25f, -6.3f, -1.8f}, /* the submerged opening */
};
/* The box round both openings: intervals inside it get H_FINE on every
 * face, so the tunnels' rims match both faces. */
#define OPEN_X0 (-2.25f)
#define OPEN_X1 2.25f
#define OPEN_Y0 (-6.3f)
#define OPEN_Y1 1.0f

/* Profiles along the cave, as cave.c. */
#define N_KNOTS 6
static const float knot_f[N_KNOTS] = {0.0f, 0.15f, 0.45f, 0.7f, 0.9f, 1.0f};
static const float knot_halfw[N_KNOTS] = {7.5f, 9.5f, 13.0f, 12.0f, 8.5f, 6.0f};
static const float knot_roof[N_KNOTS] = {6.0f, 8.0f, 13.0f, 12.0f, 9.0f, 7.0f};
static const float knot_xc[N_KNOTS] = {0.0f, 0.5f, 1.5f, -1.5f, -1.0f, 0.0f};

/* Subdivided grid lines of one face axis. */
typedef struct lines {
    float v[MAX_LINES];
    uint32_t n;
} lines;

typedef struct builder {
    gr_vec3 *verts; /* NULL: count only */
    uint32_t *idx;
    uint32_t nv, nt;
    uint32_t mouth_first;
    gr_vec3 mouth[TUBE_RING];
    lines ix, iy, ox, oy; /* the inner face's and the cliff's lines */
    /* The last grid's outline, as vertex indices: its bottom and top rows
     * (by column) and its left and right columns (by row). */
    uint32_t row_lo[MAX_LINES], row_hi[MAX_LINES], col_lo[MAX_LINES], col_hi[MAX_LINES];
} builder;

static uint32_t add_vert(builder *b, gr_vec3 p)
{
    if (b->verts != NULL) {
        b->verts[b->nv] = p;
    }
    return b->nv++;
}

static void add_tri(builder *b, uint32_t i0, uint32_t i1, uint32_t i2)
{
    if (b->idx != NULL) {
        b->idx[(3 * (size_t)b->nt) + 0] = i0;
        b->idx[(3 * (size_t)b->nt) + 1] = i1;
        b->idx[(3 * (size_t)b->nt) + 2] = i2;
    }
    b->nt++;
}

static void add_quad(builder *b, uint32_t i0, uint32_t i1, uint32_t i2, uint32_t i3)
{
    add_tri(b, i0, i1, i2);
    add_tri(b, i0, i2, i3);
}

static float smooth01(float t)
{
    t = gr_clampr(t, 0.0f, 1.0f);
    return t * t * (3.0f - (2.0f * t));
}

static float profile(const float *knots, float f)
{
    int i;
    for (i = 0; i + 2 < N_KNOTS; i++) {
        if (f < knot_f[i + 1]) {
            break;
        }
    }
    return knots[i] + ((knots[i + 1] - knots[i])
                       * smooth01((f - knot_f[i]) / (knot_f[i + 1] - knot_f[i])));
}

static float lattice(int32_t x, int32_t y, int32_t z, uint64_t seed)
{
    uint64_t h = seed;
    h += (uint64_t)(uint32_t)x * 0x9e3779b97f4a7c15ULL;
    h += (uint64_t)(uint32_t)y * 0xc2b2ae3d27d4eb4fULL;
    h += (uint64_t)(uint32_t)z * 0x165667b19e3779f9ULL;
    return (gr_hash_unit(gr_hash64(h)) * 2.0f) - 1.0f;
}

static float lerp(float a, float b, float t) { return a + ((b - a) * t); }

/* Value noise in [-1, 1] (cave.c's): coordinates stay within a few
 * hundred lattice cells, so the float-to-int conversions are exact. */
static float value_noise(gr_vec3 p, uint64_t seed)
{
    float fx = gr_floorf(p.x), fy = gr_floorf(p.y), fz = gr_floorf(p.z);
    int32_t ix = (int32_t)fx, iy = (int32_t)fy, iz = (int32_t)fz;
    float tx = smooth01(p.x - fx), ty = smooth01(p.y - fy), tz = smooth01(p.z - fz);
    float c00 = lerp(lattice(ix, iy, iz, seed), lattice(ix + 1, iy, iz, seed), tx);
    float c10 = lerp(lattice(ix, iy + 1, iz, seed), lattice(ix + 1, iy + 1, iz, seed), tx);
    float c01 = lerp(lattice(ix, iy, iz + 1, seed), lattice(ix + 1, iy, iz + 1, seed), tx);
    float c11 = lerp(lattice(ix, iy + 1, iz + 1, seed), lattice(ix + 1, iy + 1, iz + 1, seed), tx);
    return lerp(lerp(c00, c10, ty), lerp(c01, c11, ty), tz);
}

/* Four octaves, about [-1.4, 1.4]. The finer octaves fall off faster than
 * 1/f so the surface slope stays moderate at the 0.35 m tessellation (no
 * folds); fine weighs the two finest (0 at the mouth, 1 inside). */
static float rock_noise(gr_vec3 p, uint64_t seed, float fine)
{
    float n1 = value_noise(gr_v3_scale(p, 1.0f / 6.0f), seed);
    float n2 = value_noise(gr_v3_scale(p, 1.0f / 2.5f), seed ^ 0x5bd1e995ULL);
    float n3 = value_noise(gr_v3_scale(p, 1.0f / 1.1f), seed ^ 0x27d4eb2f165667c5ULL);
    float n4 = value_noise(gr_v3_scale(p, 1.0f / 0.45f), seed ^ 0x85ebca77c2b2ae63ULL);
    return (0.7f * n1) + (0.45f * n2) + (fine * ((0.18f * n3) + (0.07f * n4)));
}

/* Roughness amplitude (m) and the fine octaves' weight at f: small at the
 * mouth, whose ring must stay star-shaped round the inner face's centre
 * for the zipper, full from f = 0.12 on. */
static float rough_amp(float f) { return 0.3f + (0.7f * smooth01(f / 0.12f)); }
static float rough_fine(float f) { return smooth01(f / 0.12f); }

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
        *y = WALL_BOTTOM - ((WALL_BOTTOM * (float)k) / (float)NWALL);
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
        *y = (WALL_BOTTOM * (float)(j + 1)) / (float)NWALL;
        *nx = 1.0f;
        *ny = 0.0f;
        if (j + 1 == NWALL) {
            *y = WALL_BOTTOM; /* the right bottom corner */
        }
    } else {
        int j = k - ((2 * NWALL) + ARCH_N); /* 0 next to the right corner */
        *x = hw - ((2.0f * hw * (float)(j + 1)) / (float)(NBOT + 1));
        *y = WALL_BOTTOM;
        *nx = 0.0f;
        *ny = -1.0f;
    }
}

static void build_tube(builder *b)
{
    uint32_t first = b->nv, centre;
    int s, k;
    b->mouth_first = first;
    for (s = 0; s < TUBE_STATIONS; s++) {
        float z = TUBE_FRONT_Z
                  - (((float)s * (TUBE_FRONT_Z - TUBE_BACK_Z)) / (float)(TUBE_STATIONS - 1));
        float f = gr_clampr(-z / CAVE_LENGTH, 0.0f, 1.0f);
        float hw = profile(knot_halfw, f);
        float roof = profile(knot_roof, f);
        float xc = profile(knot_xc, f);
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
            add_vert(b, p);
        }
    }
    {
        float roof = profile(knot_roof, 1.0f);
        gr_vec3 p = gr_v3(profile(knot_xc, 1.0f), 0.5f * (WALL_BOTTOM + roof), TUBE_BACK_Z - 2.5f);
        float d = 0.9f * rock_noise(p, NOISE_SEED, 1.0f);
        centre = add_vert(b, gr_v3(p.x, p.y, p.z + d));
    }
    for (s = 0; s + 1 < TUBE_STATIONS; s++) {
        for (k = 0; k < TUBE_RING; k++) {
            int k1 = (k + 1 == TUBE_RING) ? 0 : k + 1;
            uint32_t a = first + (uint32_t)(s * TUBE_RING + k);
            uint32_t a1 = first + (uint32_t)(s * TUBE_RING + k1);
            uint32_t c = first + (uint32_t)((s + 1) * TUBE_RING + k);
            uint32_t c1 = first + (uint32_t)((s + 1) * TUBE_RING + k1);
            add_quad(b, a, c, c1, a1);
        }
    }
    for (k = 0; k < TUBE_RING; k++) {
        int k1 = (k + 1 == TUBE_RING) ? 0 : k + 1;
        uint32_t last = first + (uint32_t)((TUBE_STATIONS - 1) * TUBE_RING);
        add_tri(b, centre, last + (uint32_t)k1, last + (uint32_t)k);
    }
}

/* Strictly inside an opening: a cell whose centre is, is left out, and
 * so is a grid vertex, which no cell then uses. */
static int in_hole(float x, float y)
{
    int h;
    for (h = 0; h < 2; h++) {
        if (x > holes[h][0] && x < holes[h][1] && y > holes[h][2] && y < holes[h][3]) {
            return 1;
        }
    }
    return 0;
}

/* The cliff's relief (m, 0 to 0.5), as cave.c's but from the four-octave
 * noise: 0 within 1 m of the openings and on the outline. */
static float cliff_relief(float x, float y)
{
    float ax = gr_absr(x);
    float d = gr_maxr(gr_maxr(ax - 2.25f, 0.0f), gr_maxr(gr_maxr(-6.3f - y, y - 1.0f), 0.0f));
    float w = smooth01((d - 1.0f) / 4.0f) * smooth01((60.0f - ax) / 15.0f)
              * smooth01((CLIFF_TOP - y) / 5.0f) * smooth01((y - WALL_BOTTOM) / 10.0f);
    float n = gr_clampr((rock_noise(gr_v3(x, y, SLAB_OUT_Z), NOISE_SEED + 2u, 1.0f) + 1.4f) / 2.8f,
                        0.0f, 1.0f);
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
            cur[i] = in_hole(xs->v[i], ys->v[j]) ? UINT32_MAX
                                                 : add_vert(b, gr_v3(xs->v[i], ys->v[j], z - dz));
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
            if (in_hole(0.5f * (xs->v[i] + xs->v[i + 1]), 0.5f * (ys->v[j - 1] + ys->v[j]))) {
                continue;
            }
            /* (x, y) -> (x+1, y) -> (x+1, y+1) is counter-clockwise seen
             * from +z. */
            if (front) {
                add_quad(b, v00, v10, v11, v01);
            } else {
                add_quad(b, v00, v01, v11, v10);
            }
        }
    }
}

/* cave.c's pseudo-angle: monotonic in the angle, from +, -, / and |.|. */
static float pseudo_angle(float dx, float dy)
{
    float p = dx / (gr_absr(dx) + gr_absr(dy));
    if (dy > 0.0f) {
        return 2.0f - p;
    }
    return (dx >= 0.0f) ? p : 4.0f + p;
}

#define MAX_RECT_LOOP (4 * MAX_LINES)

/* The slab's inner face: the fine grid round the openings, zipped to the
 * mouth ring (cave.c's build_inner_face, with loops of any length). */
static void build_inner_face(builder *b)
{
    uint32_t nx = b->ix.n, ny = b->iy.n;
    uint32_t rect[MAX_RECT_LOOP], ring[TUBE_RING];
    float ar[MAX_RECT_LOOP], ao[TUBE_RING];
    float cx = 0.5f * (b->ix.v[0] + b->ix.v[nx - 1]);
    float cy = 0.5f * (b->iy.v[0] + b->iy.v[ny - 1]);
    uint32_t i, j, n = 0, r0 = 0, o0 = 0, n_rect;

    build_grid(b, &b->ix, &b->iy, SLAB_IN_Z, 0, 0);
    /* The outline counter-clockwise from +z: the bottom row left to
     * right, the right column up, the top row right to left, the left
     * column down; with each vertex's grid position for its angle. */
    for (i = 0; i + 1 < nx; i++) {
        ar[n] = pseudo_angle(b->ix.v[i] - cx, b->iy.v[0] - cy);
        rect[n++] = b->row_lo[i];
    }
    for (j = 0; j + 1 < ny; j++) {
        ar[n] = pseudo_angle(b->ix.v[nx - 1] - cx, b->iy.v[j] - cy);
        rect[n++] = b->col_hi[j];
    }
    for (i = nx - 1; i > 0; i--) {
        ar[n] = pseudo_angle(b->ix.v[i] - cx, b->iy.v[ny - 1] - cy);
        rect[n++] = b->row_hi[i];
    }
    for (j = ny - 1; j > 0; j--) {
        ar[n] = pseudo_angle(b->ix.v[0] - cx, b->iy.v[j] - cy);
        rect[n++] = b->col_lo[j];
    }
    n_rect = n;
    for (i = 0; i < TUBE_RING; i++) {
        uint32_t k = TUBE_RING - 1 - i;
        ring[i] = b->mouth_first + k;
        ao[i] = pseudo_angle(b->mouth[k].x - cx, b->mouth[k].y - cy);
    }
    for (i = 1; i < n_rect; i++) {
        r0 = (ar[i] < ar[r0]) ? i : r0;
    }
    for (i = 1; i < TUBE_RING; i++) {
        o0 = (ao[i] < ao[o0]) ? i : o0;
    }
    i = 0;
    j = 0;
    while (i < n_rect || j < TUBE_RING) {
        uint32_t ri = (r0 + i) % n_rect, ri1 = (r0 + i + 1) % n_rect;
        uint32_t oj = (o0 + j) % TUBE_RING, oj1 = (o0 + j + 1) % TUBE_RING;
        float next_r = ar[ri1] + ((i + 1 == n_rect) ? 4.0f : 0.0f);
        float next_o = ao[oj1] + ((j + 1 == TUBE_RING) ? 4.0f : 0.0f);
        if (j == TUBE_RING || (i < n_rect && next_r <= next_o)) {
            add_tri(b, rect[ri], rect[ri1], ring[oj]);
            i++;
        } else {
            add_tri(b, rect[ri], ring[oj1], ring[oj]);
            j++;
        }
    }
}

static void tunnel_panel(builder *b, float x0, float y0, float x1, float y1, float nx, float ny)
{
    uint32_t p0 = add_vert(b, gr_v3(x0, y0, SLAB_IN_Z));
    uint32_t p1 = add_vert(b, gr_v3(x1, y1, SLAB_IN_Z));
    uint32_t p2 = add_vert(b, gr_v3(x1, y1, SLAB_OUT_Z));
    uint32_t p3 = add_vert(b, gr_v3(x0, y0, SLAB_OUT_Z));
    float dx = x1 - x0, dy = y1 - y0;
    if ((dy * nx) - (dx * ny) > 0.0f) {
        add_quad(b, p0, p1, p2, p3);
    } else {
        add_quad(b, p0, p3, p2, p1);
    }
}

/* A hole's four walls, cut at the inner face's lines; inside the openings'
 * box those are the cliff's lines too. */
static void build_tunnel(builder *b, const float *hole)
{
    uint32_t i;
    for (i = 0; i + 1 < b->ix.n; i++) {
        if (b->ix.v[i] >= hole[0] && b->ix.v[i + 1] <= hole[1]) {
            tunnel_panel(b, b->ix.v[i], hole[2], b->ix.v[i + 1], hole[2], 0.0f, 1.0f);
            tunnel_panel(b, b->ix.v[i], hole[3], b->ix.v[i + 1], hole[3], 0.0f, -1.0f);
        }
    }
    for (i = 0; i + 1 < b->iy.n; i++) {
        if (b->iy.v[i] >= hole[2] && b->iy.v[i + 1] <= hole[3]) {
            tunnel_panel(b, hole[0], b->iy.v[i], hole[0], b->iy.v[i + 1], 1.0f, 0.0f);
            tunnel_panel(b, hole[1], b->iy.v[i], hole[1], b->iy.v[i + 1], -1.0f, 0.0f);
        }
    }
}

static void build_plateau(builder *b)
{
    uint32_t first = b->nv, i;
    for (i = 0; i < b->ox.n; i++) {
        add_vert(b, gr_v3(b->ox.v[i], CLIFF_TOP, SLAB_OUT_Z));
        add_vert(b, gr_v3(b->ox.v[i], CLIFF_TOP, PLATEAU_BACK_Z));
    }
    for (i = 0; i + 1 < b->ox.n; i++) {
        uint32_t f0 = first + (2 * i), f1 = f0 + 2u;
        add_quad(b, f0, f1, f1 + 1u, f0 + 1u);
    }
}

static void build(builder *b)
{
    /* The inner face is fine everywhere; the cliff is fine only inside the
     * openings' box, whose lines (and so the tunnels' rims) both share. */
    make_lines(&b->ix, inner_x, N_INNER_X, OPEN_X0, OPEN_X1, H_FINE);
    make_lines(&b->iy, inner_y, N_INNER_Y, OPEN_Y0, OPEN_Y1, H_FINE);
    make_lines(&b->ox, outer_x, N_OUTER_X, OPEN_X0, OPEN_X1, H_CLIFF);
    make_lines(&b->oy, outer_y, N_OUTER_Y, OPEN_Y0, OPEN_Y1, H_CLIFF);
    build_tube(b);
    build_inner_face(b);
    build_grid(b, &b->ox, &b->oy, SLAB_OUT_Z, 1, 1);
    build_tunnel(b, holes[0]);
    build_tunnel(b, holes[1]);
    build_plateau(b);
}

static void builder_init(builder *b, gr_vec3 *verts, uint32_t *idx)
{
    b->verts = verts;
    b->idx = idx;
    b->nv = 0;
    b->nt = 0;
    b->mouth_first = 0;
}

void gr_cave_rough_counts(uint32_t *n_verts, uint32_t *n_tris)
{
    builder b;
    builder_init(&b, NULL, NULL);
    build(&b);
    if (n_verts != NULL) {
        *n_verts = b.nv;
    }
    if (n_tris != NULL) {
        *n_tris = b.nt;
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
        mesh->n_verts = b.nv;
        mesh->n_tris = b.nt;
    }
}
