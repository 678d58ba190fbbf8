/*
 * cave.c - the built-in Blue-Grotto-like sea cave, generated in code.
 *
 * The shape (metres, y up, water at y = 0; docs/cave.md has the table):
 *   - a chamber: a closed, rough tube along -z from z = 0 (its mouth ring
 *     lies in the entrance slab's inner face and is that face's outer
 *     edge) to z = -56, capped at the back with a shallow dome. Each of its
 *     TUBE_STATIONS cross-sections is a ring of TUBE_RING vertices: vertical
 *     walls from y = -40 (below any sea floor a scene sets; the floor is a
 *     separate plane) up to the water line, a half-ellipse vault above it,
 *     and a bottom edge at y = -40 that closes the ring. Half-width, vault
 *     height and a sideways meander vary smoothly along the cave;
 *   - the entrance slab between z = 0 (the inner face, exactly the
 *     tube's mouth: a grid over x in [-3.5, 3.5], y in [-7.5, 2] zipped to
 *     the mouth ring) and z = 2.5 (the cliff, x in [-60, 60],
 *     y in [-40, 25], receding by up to 0.4 m of smooth relief away from
 *     the openings and its outline), pierced by the entrance hole
 *     (x in [-1, 1], y in [-0.3, 1]) and, below a rock band, the submerged
 *     opening (x in [-2.25, 2.25], y in [-6.3, -1.8]); each opening is
 *     lined with a tunnel of four walls;
 *   - a flat cliff top at y = 25 from the cliff face back to z = -70.
 *
 * Algorithm: the faces of the slab are grids whose lines fall on the hole
 * edges, with the hole cells left out; tunnel walls and the cliff top are
 * cut at the same grid lines, so every edge on a boundary between two
 * surfaces is shared with identical endpoints (no T-junctions, which the
 * watertight test of mesh.c needs to be crack-free). The inner face's
 * grid is joined to the tube's mouth ring by a zipper over the ring's own
 * vertices (build_inner_face). Rock roughness: each
 * tube vertex moves along its cross-section normal (and a little along z)
 * by two octaves of hash-based 3-D value noise (lattice values from the
 * splitmix64 finaliser gr_hash64, smoothstep-blended, cf. Perlin 1985),
 * damped near the entrance.
 *
 * Invariants: gr_cave_builtin_counts() returns exactly what
 * gr_cave_builtin_build() writes (both run the same code; counting just
 * skips the stores). Every index < n_verts. Winding: every triangle is
 * counter-clockwise seen from open space (the inside of the tube, the sea
 * in front of the cliff, the sky above the cliff top, the inside of a
 * tunnel), so gr_mesh_vertex_normals points out of the rock. Surfaces meet
 * at creases with their own vertices (a slab face and a tunnel wall do not
 * share vertices), so normals stay flat there; the tube shares its ring
 * vertices, so its normals are smooth, and its mouth ring is shared with
 * the inner face, so normals there lean into the chamber.
 *
 * Determinism: only float +, -, *, /, the correctly rounded gr_sqrtf and
 * the exact gr_floorf, integer hashing, and no trigonometry (the vault
 * uses the rational parametrisation of the circle), evaluated in a fixed
 * order; with -ffp-contract=off and FLT_EVAL_METHOD 0 (SSE, NEON, VFP,
 * RISC-V F) the vertex bytes are the same everywhere
 * (tests/geom/test_cave.c pins a checksum).
 */
#include "grotto/geom.h"

#define TUBE_STATIONS 24
#define TUBE_RING 20
#define TUBE_FRONT_Z 0.0f    /* the mouth ring lies in the slab's inner face */
#define TUBE_BACK_Z (-56.0f) /* the back wall of the chamber */
#define CAVE_LENGTH 56.0f    /* f = -z / CAVE_LENGTH runs 0..1 */
#define WALL_BOTTOM (-40.0f) /* below any sea floor */
#define SLAB_IN_Z 0.0f
#define SLAB_OUT_Z 2.5f
#define CLIFF_TOP 25.0f
#define PLATEAU_BACK_Z (-70.0f)
#define NOISE_SEED 0x6772746f63617665ULL /* "grtocave" */

/* The slab grids. The lines at +-2.25, +-1 (x) and -6.3, -1.8, -0.3, 1
 * (y) are the hole edges and must appear in both faces. The inner grid
 * covers only a rectangle around the openings, well inside the mouth ring;
 * a zipper joins its boundary to the ring (build_inner_face). */
static const float inner_x[] = {-3.5f, -2.25f, -1.0f, 1.0f, 2.25f, 3.5f};
static const float inner_y[] = {-7.5f, -6.3f, -1.8f, -0.3f, 1.0f, 2.0f};
/* The cliff's lines are denser above the water and near the entrance,
 * where its relief (cliff_relief) is seen from the sea; below the water
 * nothing sees it. */
static const float outer_x[] = {-60.0f, -15.0f, -9.0f, -5.0f, -2.25f, -1.0f,
                                1.0f,   2.25f,  5.0f,  9.0f, 15.0f,  60.0f};
static const float outer_y[] = {-40.0f, -6.3f, -1.8f, -0.3f, 1.0f, 3.5f, 6.5f, 10.0f, 14.5f, 25.0f};
#define N_INNER_X (sizeof inner_x / sizeof inner_x[0])
#define N_INNER_Y (sizeof inner_y / sizeof inner_y[0])
#define N_OUTER_X (sizeof outer_x / sizeof outer_x[0])
#define N_OUTER_Y (sizeof outer_y / sizeof outer_y[0])
/* Vertices on the inner rectangle's boundary. */
#define N_RECT_LOOP (2 * (N_INNER_X + N_INNER_Y) - 4)

/* The two openings: x0, x1, y0, y1. */
static const float holes[2][4] = {
    {-1.0f, 1.0f, -0.3f, 1.0f},    /* the entrance, 2 m x 1.3 m, 1 m above water */
    {-2.25f, 2.25f, -6.3f, -1.8f}, /* the submerged opening, 4.5 m x 4.5 m */
};

/* Profiles along the cave, at f = -z / 56 (0 = entrance, 1 = back):
 * half-width, vault height above the water, and the sideways offset of the
 * tube's axis. Between knots the value follows a smoothstep, so the
 * profile is C1 with flat tangents at the knots. */
#define N_KNOTS 6
static const float knot_f[N_KNOTS] = {0.0f, 0.15f, 0.45f, 0.7f, 0.9f, 1.0f};
static const float knot_halfw[N_KNOTS] = {7.5f, 9.5f, 13.0f, 12.0f, 8.5f, 6.0f};
static const float knot_roof[N_KNOTS] = {6.0f, 8.0f, 13.0f, 12.0f, 9.0f, 7.0f};
static const float knot_xc[N_KNOTS] = {0.0f, 0.5f, 1.5f, -1.5f, -1.0f, 0.0f};

/* Heights of the wall vertices below the water line, bottom to top. */
static const float wall_y[3] = {-26.0f, -12.0f, -4.0f};
#define ARCH_N (TUBE_RING - 8) /* vault vertices, springline to springline */

typedef struct builder {
    gr_vec3 *verts; /* NULL: count only */
    uint32_t *idx;
    uint32_t nv, nt;
    /* The tube's mouth ring (station 0), kept even when only counting, so
     * the inner face can be zipped to it: its first index and positions. */
    uint32_t mouth_first;
    gr_vec3 mouth[TUBE_RING];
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

/* A quad i0 i1 i2 i3, counter-clockwise from its front. */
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

/* The lattice value at an integer point, in [-1, 1). */
static float lattice(int32_t x, int32_t y, int32_t z, uint64_t seed)
{
    uint64_t h = seed;
    h += (uint64_t)(uint32_t)x * 0x9e3779b97f4a7c15ULL;
    h += (uint64_t)(uint32_t)y * 0xc2b2ae3d27d4eb4fULL;
    h += (uint64_t)(uint32_t)z * 0x165667b19e3779f9ULL;
    return (gr_hash_unit(gr_hash64(h)) * 2.0f) - 1.0f;
}

static float lerp(float a, float b, float t) { return a + ((b - a) * t); }

/* Smooth value noise in [-1, 1]: lattice values blended trilinearly with
 * smoothstep weights. Coordinates stay within a few hundred lattice cells,
 * so the float-to-int conversions are exact. */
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

/* Rock roughness at p, about [-1, 1]: features of about 5 m plus a finer
 * octave of about 2 m. */
static float rock_noise(gr_vec3 p, uint64_t seed)
{
    float n1 = value_noise(gr_v3_scale(p, 1.0f / 5.0f), seed);
    float n2 = value_noise(gr_v3_scale(p, 1.0f / 2.2f), seed ^ 0x5bd1e995ULL);
    return (0.7f * n1) + (0.45f * n2);
}

/* Roughness amplitude in metres at f: 0.35 at the mouth (the tube stays
 * well inside the slab's inner face there), 0.9 from f = 0.12 on. */
static float rough_amp(float f) { return 0.35f + (0.55f * smooth01(f / 0.12f)); }

/* One ring vertex, undisplaced: position in the cross-section (x relative
 * to the axis, y) and the outward direction (nx, ny) along which roughness
 * moves it. */
static void ring_point(int k, float hw, float roof, float *x, float *y, float *nx, float *ny)
{
    if (k == 0 || k == TUBE_RING - 1) {
        *x = (k == 0) ? -hw : hw;
        *y = WALL_BOTTOM;
        *nx = (k == 0) ? -1.0f : 1.0f;
        *ny = 0.0f;
    } else if (k <= 3) {
        *x = -hw;
        *y = wall_y[k - 1];
        *nx = -1.0f;
        *ny = 0.0f;
    } else if (k >= TUBE_RING - 4) {
        *x = hw;
        *y = wall_y[TUBE_RING - 2 - k];
        *nx = 1.0f;
        *ny = 0.0f;
    } else {
        /* The vault, left springline to right springline, by the rational
         * parametrisation cos = (1 - t^2) / (1 + t^2), sin = 2t / (1 + t^2):
         * exact circle points from +, -, *, / alone, t = 0 at a springline
         * and 1 at the crown. */
        int j = k - 4;
        float q = 1.0f - ((2.0f * (float)j) / (float)(ARCH_N - 1));
        float t = 1.0f - gr_absr(q);
        float den = 1.0f + (t * t);
        float c = (1.0f - (t * t)) / den;
        float s = (2.0f * t) / den;
        float ex, ey, len;
        *x = (q > 0.0f) ? -(hw * c) : (hw * c);
        *y = roof * s;
        /* The ellipse's normal, (x / hw^2, y / roof^2), made unit. */
        ex = *x / (hw * hw);
        ey = *y / (roof * roof);
        len = gr_sqrtf((ex * ex) + (ey * ey));
        *nx = ex / len;
        *ny = ey / len;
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
        float amp = rough_amp(f);
        for (k = 0; k < TUBE_RING; k++) {
            float x, y, nx, ny, d, dz;
            gr_vec3 p;
            ring_point(k, hw, roof, &x, &y, &nx, &ny);
            p = gr_v3(xc + x, y, z);
            d = amp * rock_noise(p, NOISE_SEED);
            /* The mouth ring keeps z = 0 exactly: it is the outer edge of
             * the slab's inner face, which shares its vertices. */
            dz = (s == 0) ? 0.0f : (0.4f * amp * rock_noise(p, NOISE_SEED + 1u));
            p = gr_v3(p.x + (d * nx), p.y + (d * ny), p.z + dz);
            if (s == 0) {
                b->mouth[k] = p;
            }
            add_vert(b, p);
        }
    }
    /* The back cap: a fan from a point 2.5 m behind the last ring. */
    {
        float roof = profile(knot_roof, 1.0f);
        gr_vec3 p = gr_v3(profile(knot_xc, 1.0f), 0.5f * (WALL_BOTTOM + roof), TUBE_BACK_Z - 2.5f);
        float d = 0.9f * rock_noise(p, NOISE_SEED);
        centre = add_vert(b, gr_v3(p.x, p.y, p.z + d));
    }
    /* The ring runs clockwise seen from +z (up the left wall, over the
     * vault, down the right wall, back along the bottom) and stations run
     * toward -z, so (s,k) (s+1,k) (s+1,k+1) (s,k+1) is counter-clockwise
     * seen from inside. */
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
    /* The cap faces +z, into the chamber: the reverse of the ring order. */
    for (k = 0; k < TUBE_RING; k++) {
        int k1 = (k + 1 == TUBE_RING) ? 0 : k + 1;
        uint32_t last = first + (uint32_t)((TUBE_STATIONS - 1) * TUBE_RING);
        add_tri(b, centre, last + (uint32_t)k1, last + (uint32_t)k);
    }
}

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

/* The cliff's relief at (x, y): how far (m, 0 to 0.4) the cliff face
 * recedes into the rock from z = 2.5, so that seen from the sea it is not
 * a perfect plane. It is exactly 0 on the openings' rims (the tunnels'
 * outer edges stay shared, uncracked) with a flat margin of 1 m round
 * them, and on the cliff's outline (its top edge is the cliff top's front
 * edge); in between it rises smoothly. Receding keeps the cliff within
 * z <= 2.5 and the slab at least 2.1 m thick. */
static float cliff_relief(float x, float y)
{
    float ax = gr_absr(x);
    /* Chebyshev distance from the box round both openings. */
    float d = gr_maxr(gr_maxr(ax - 2.25f, 0.0f), gr_maxr(gr_maxr(-6.3f - y, y - 1.0f), 0.0f));
    float w = smooth01((d - 1.0f) / 4.0f) * smooth01((60.0f - ax) / 15.0f)
              * smooth01((CLIFF_TOP - y) / 5.0f) * smooth01((y - WALL_BOTTOM) / 10.0f);
    /* rock_noise is within about [-1.15, 1.15]: map it to [0, 1]. */
    float n = gr_clampr((rock_noise(gr_v3(x, y, SLAB_OUT_Z), NOISE_SEED + 2u) + 1.15f) / 2.3f, 0.0f,
                        1.0f);
    return 0.4f * w * n;
}

/* A grid in the plane z = const over xs x ys, hole cells left out, facing
 * +z (front = 1) or -z (front = 0); with rough, each vertex recedes by
 * cliff_relief toward -z. */
static void build_grid(builder *b, const float *xs, size_t nx, const float *ys, size_t ny, float z,
                       int front, int rough)
{
    uint32_t first = b->nv;
    size_t i, j;
    for (j = 0; j < ny; j++) {
        for (i = 0; i < nx; i++) {
            float dz = rough ? cliff_relief(xs[i], ys[j]) : 0.0f;
            add_vert(b, gr_v3(xs[i], ys[j], z - dz));
        }
    }
    for (j = 0; j + 1 < ny; j++) {
        for (i = 0; i + 1 < nx; i++) {
            uint32_t v00 = first + (uint32_t)(j * nx + i), v10 = v00 + 1u;
            uint32_t v01 = v00 + (uint32_t)nx, v11 = v01 + 1u;
            if (in_hole(0.5f * (xs[i] + xs[i + 1]), 0.5f * (ys[j] + ys[j + 1]))) {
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

/* A pseudo-angle of (dx, dy) in [0, 4): 0 straight down, increasing
 * counter-clockwise seen from +z (1 along +x, 2 up, 3 along -x). It is
 * monotonic in the true angle and needs only +, -, / and |.|, so the
 * zipper's choices are the same bits everywhere (atan2 would not be). */
static float pseudo_angle(float dx, float dy)
{
    float p = dx / (gr_absr(dx) + gr_absr(dy));
    if (dy > 0.0f) {
        return 2.0f - p;
    }
    return (dx >= 0.0f) ? p : 4.0f + p;
}

/* The slab's inner face (z = 0, facing -z, into the chamber): the grid
 * over the rectangle inner_x x inner_y with the hole cells left out, and
 * the annulus between that rectangle and the tube's mouth ring. The face
 * ends exactly at the ring, so none of its vertices lies in the rock
 * outside the tube (where sky rays would escape and their irradiance would
 * be interpolated into the visible face as a bright halo), and no edge can
 * crack: the annulus uses the ring's own vertices. Sharing them (rather
 * than copying) also bends the ring's vertex normals into the chamber, so
 * rays cast from a ring vertex start inside the cave, not in the rock.
 * The annulus is a zipper (contour stitching as in Fuchs, Kedem and
 * Uselton 1977, but with a greedy angle rule instead of their optimal
 * search): both loops run counter-clockwise seen from +z, each sorted
 * by pseudo-angle around the rectangle's centre, around which both are
 * star-shaped (the ring is a nearly convex ellipse-and-walls outline with
 * at most ~0.4 m of roughness, far outside the rectangle); each step
 * advances along whichever loop's next vertex comes first, emitting one
 * triangle. */
static void build_inner_face(builder *b)
{
    uint32_t first = b->nv;
    uint32_t rect[N_RECT_LOOP], ring[TUBE_RING];
    float ar[N_RECT_LOOP], ao[TUBE_RING];
    float cx = 0.5f * (inner_x[0] + inner_x[N_INNER_X - 1]);
    float cy = 0.5f * (inner_y[0] + inner_y[N_INNER_Y - 1]);
    size_t i, j, n = 0, r0 = 0, o0 = 0;

    build_grid(b, inner_x, N_INNER_X, inner_y, N_INNER_Y, SLAB_IN_Z, 0, 0);
    /* The rectangle's boundary counter-clockwise from +z: the bottom row
     * left to right, the right column up, the top row right to left, the
     * left column down. */
    for (i = 0; i + 1 < N_INNER_X; i++) {
        rect[n++] = first + (uint32_t)i;
    }
    for (j = 0; j + 1 < N_INNER_Y; j++) {
        rect[n++] = first + (uint32_t)((j * N_INNER_X) + (N_INNER_X - 1));
    }
    for (i = N_INNER_X - 1; i > 0; i--) {
        rect[n++] = first + (uint32_t)(((N_INNER_Y - 1) * N_INNER_X) + i);
    }
    for (j = N_INNER_Y - 1; j > 0; j--) {
        rect[n++] = first + (uint32_t)(j * N_INNER_X);
    }
    for (i = 0; i < N_RECT_LOOP; i++) {
        uint32_t v = rect[i] - first;
        ar[i] = pseudo_angle(inner_x[v % N_INNER_X] - cx, inner_y[v / N_INNER_X] - cy);
    }
    /* The ring runs clockwise from +z (see build_tube): take it
     * backwards. */
    for (i = 0; i < TUBE_RING; i++) {
        size_t k = TUBE_RING - 1 - i;
        ring[i] = b->mouth_first + (uint32_t)k;
        ao[i] = pseudo_angle(b->mouth[k].x - cx, b->mouth[k].y - cy);
    }
    /* Start each loop at its smallest pseudo-angle, just past straight
     * down. */
    for (i = 1; i < N_RECT_LOOP; i++) {
        r0 = (ar[i] < ar[r0]) ? i : r0;
    }
    for (i = 1; i < TUBE_RING; i++) {
        o0 = (ao[i] < ao[o0]) ? i : o0;
    }
    i = 0;
    j = 0;
    while (i < N_RECT_LOOP || j < TUBE_RING) {
        size_t ri = (r0 + i) % N_RECT_LOOP, ri1 = (r0 + i + 1) % N_RECT_LOOP;
        size_t oj = (o0 + j) % TUBE_RING, oj1 = (o0 + j + 1) % TUBE_RING;
        /* The next vertex's angle, one turn on (+4) once it wraps round
         * to the start. */
        float next_r = ar[ri1] + ((i + 1 == N_RECT_LOOP) ? 4.0f : 0.0f);
        float next_o = ao[oj1] + ((j + 1 == TUBE_RING) ? 4.0f : 0.0f);
        /* Both triangles are clockwise seen from +z: they face -z. */
        if (j == TUBE_RING || (i < N_RECT_LOOP && next_r <= next_o)) {
            add_tri(b, rect[ri], rect[ri1], ring[oj]);
            i++;
        } else {
            add_tri(b, rect[ri], ring[oj1], ring[oj]);
            j++;
        }
    }
}

/* One tunnel wall panel: the segment (x0, y0) - (x1, y1) of a hole's rim,
 * swept from the inner face to the outer one, facing (nx, ny). */
static void tunnel_panel(builder *b, float x0, float y0, float x1, float y1, float nx, float ny)
{
    uint32_t p0 = add_vert(b, gr_v3(x0, y0, SLAB_IN_Z));
    uint32_t p1 = add_vert(b, gr_v3(x1, y1, SLAB_IN_Z));
    uint32_t p2 = add_vert(b, gr_v3(x1, y1, SLAB_OUT_Z));
    uint32_t p3 = add_vert(b, gr_v3(x0, y0, SLAB_OUT_Z));
    /* p0 p1 p2 has normal (p1 - p0) x (+z) = (dy, -dx, 0) times the slab
     * thickness; keep it if that agrees with the facing. */
    float dx = x1 - x0, dy = y1 - y0;
    if ((dy * nx) - (dx * ny) > 0.0f) {
        add_quad(b, p0, p1, p2, p3);
    } else {
        add_quad(b, p0, p3, p2, p1);
    }
}

/* The four walls of a hole, each cut at the inner grid's lines (the outer
 * grid has the same lines inside the hole), so its edges match the faces'
 * edges one for one. */
static void build_tunnel(builder *b, const float *hole)
{
    size_t i;
    for (i = 0; i + 1 < N_INNER_X; i++) {
        if (inner_x[i] >= hole[0] && inner_x[i + 1] <= hole[1]) {
            tunnel_panel(b, inner_x[i], hole[2], inner_x[i + 1], hole[2], 0.0f, 1.0f);  /* floor */
            tunnel_panel(b, inner_x[i], hole[3], inner_x[i + 1], hole[3], 0.0f, -1.0f); /* lintel */
        }
    }
    for (i = 0; i + 1 < N_INNER_Y; i++) {
        if (inner_y[i] >= hole[2] && inner_y[i + 1] <= hole[3]) {
            tunnel_panel(b, hole[0], inner_y[i], hole[0], inner_y[i + 1], 1.0f, 0.0f);
            tunnel_panel(b, hole[1], inner_y[i], hole[1], inner_y[i + 1], -1.0f, 0.0f);
        }
    }
}

/* The cliff top at y = 25, cut at the cliff grid's x lines so its front
 * edge matches the cliff's top edge; faces +y. */
static void build_plateau(builder *b)
{
    uint32_t first = b->nv;
    size_t i;
    for (i = 0; i < N_OUTER_X; i++) {
        add_vert(b, gr_v3(outer_x[i], CLIFF_TOP, SLAB_OUT_Z));
        add_vert(b, gr_v3(outer_x[i], CLIFF_TOP, PLATEAU_BACK_Z));
    }
    for (i = 0; i + 1 < N_OUTER_X; i++) {
        uint32_t f0 = first + (uint32_t)(2 * i), f1 = f0 + 2u;
        /* front i, front i+1, back i+1, back i: counter-clockwise from
         * above. */
        add_quad(b, f0, f1, f1 + 1u, f0 + 1u);
    }
}

static void build(builder *b)
{
    build_tube(b);
    build_inner_face(b);
    build_grid(b, outer_x, N_OUTER_X, outer_y, N_OUTER_Y, SLAB_OUT_Z, 1, 1);
    build_tunnel(b, holes[0]);
    build_tunnel(b, holes[1]);
    build_plateau(b);
}

void gr_cave_builtin_counts(uint32_t *n_verts, uint32_t *n_tris)
{
    builder b;
    b.verts = NULL;
    b.idx = NULL;
    b.nv = 0;
    b.nt = 0;
    b.mouth_first = 0;
    build(&b);
    if (n_verts != NULL) {
        *n_verts = b.nv;
    }
    if (n_tris != NULL) {
        *n_tris = b.nt;
    }
}

void gr_cave_builtin_build(gr_vec3 *verts, uint32_t *idx, gr_mesh *mesh)
{
    builder b;
    b.verts = verts;
    b.idx = idx;
    b.nv = 0;
    b.nt = 0;
    b.mouth_first = 0;
    build(&b);
    if (mesh != NULL) {
        mesh->verts = verts;
        mesh->idx = idx;
        mesh->n_verts = b.nv;
        mesh->n_tris = b.nt;
    }
}
