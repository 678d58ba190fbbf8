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
 * Shared code: the layout tables, the mesh builder's primitives, the
 * profiles, the value noise, the tunnels, the cliff top and the zipper
 * are the same for cave_rough.c and live once in cave_common.c (declared
 * in cave_int.h); this file keeps what is its own (ring, noise octaves,
 * grids, relief).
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
#include "cave_int.h"

#define TUBE_STATIONS 24
#define TUBE_RING 20
#define NOISE_SEED 0x6772746f63617665ULL /* "grtocave" */

/* The layout tables (grid lines, openings, profile knots) are shared with
 * cave_rough.c: gr__cave_* in cave_int.h, defined in cave_common.c. */
/* Vertices on the inner rectangle's boundary. */
#define N_RECT_LOOP (2 * (GR__CAVE_N_INNER_X + GR__CAVE_N_INNER_Y) - 4)

/* Heights of the wall vertices below the water line, bottom to top. */
static const float wall_y[3] = {-26.0f, -12.0f, -4.0f};
#define ARCH_N (TUBE_RING - 8) /* vault vertices, springline to springline */

typedef struct builder {
    gr__cave_mesh m; /* the mesh so far (cave_int.h) */
    /* The tube's mouth ring (station 0), kept even when only counting, so
     * the inner face can be zipped to it: its first index and positions. */
    uint32_t mouth_first;
    gr_vec3 mouth[TUBE_RING];
} builder;

/* Rock roughness at p, about [-1, 1]: features of about 5 m plus a finer
 * octave of about 2 m. */
static float rock_noise(gr_vec3 p, uint64_t seed)
{
    float n1 = gr__cave_value_noise(gr_v3_scale(p, 1.0f / 5.0f), seed);
    float n2 = gr__cave_value_noise(gr_v3_scale(p, 1.0f / 2.2f), seed ^ 0x5bd1e995ULL);
    return (0.7f * n1) + (0.45f * n2);
}

/* Roughness amplitude in metres at f: 0.35 at the mouth (the tube stays
 * well inside the slab's inner face there), 0.9 from f = 0.12 on. */
static float rough_amp(float f) { return 0.35f + (0.55f * gr__cave_smooth01(f / 0.12f)); }

/* One ring vertex, undisplaced: position in the cross-section (x relative
 * to the axis, y) and the outward direction (nx, ny) along which roughness
 * moves it. */
static void ring_point(int k, float hw, float roof, float *x, float *y, float *nx, float *ny)
{
    if (k == 0 || k == TUBE_RING - 1) {
        *x = (k == 0) ? -hw : hw;
        *y = GR__CAVE_WALL_BOTTOM;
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
            gr__cave_add_vert(&b->m, p);
        }
    }
    /* The back cap: a fan from a point 2.5 m behind the last ring. */
    {
        float roof = gr__cave_profile(gr__cave_knot_roof, 1.0f);
        gr_vec3 p = gr_v3(gr__cave_profile(gr__cave_knot_xc, 1.0f),
                          0.5f * (GR__CAVE_WALL_BOTTOM + roof), GR__CAVE_TUBE_BACK_Z - 2.5f);
        float d = 0.9f * rock_noise(p, NOISE_SEED);
        centre = gr__cave_add_vert(&b->m, gr_v3(p.x, p.y, p.z + d));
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
            gr__cave_add_quad(&b->m, a, c, c1, a1);
        }
    }
    /* The cap faces +z, into the chamber: the reverse of the ring order. */
    for (k = 0; k < TUBE_RING; k++) {
        int k1 = (k + 1 == TUBE_RING) ? 0 : k + 1;
        uint32_t last = first + (uint32_t)((TUBE_STATIONS - 1) * TUBE_RING);
        gr__cave_add_tri(&b->m, centre, last + (uint32_t)k1, last + (uint32_t)k);
    }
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
    float w = gr__cave_smooth01((d - 1.0f) / 4.0f) * gr__cave_smooth01((60.0f - ax) / 15.0f)
              * gr__cave_smooth01((GR__CAVE_CLIFF_TOP - y) / 5.0f)
              * gr__cave_smooth01((y - GR__CAVE_WALL_BOTTOM) / 10.0f);
    /* rock_noise is within about [-1.15, 1.15]: map it to [0, 1]. */
    float n = gr_clampr(
        (rock_noise(gr_v3(x, y, GR__CAVE_SLAB_OUT_Z), NOISE_SEED + 2u) + 1.15f) / 2.3f, 0.0f, 1.0f);
    return 0.4f * w * n;
}

/* A grid in the plane z = const over xs x ys, hole cells left out, facing
 * +z (front = 1) or -z (front = 0); with rough, each vertex recedes by
 * cliff_relief toward -z. */
static void build_grid(builder *b, const float *xs, size_t nx, const float *ys, size_t ny, float z,
                       int front, int rough)
{
    uint32_t first = b->m.nv;
    size_t i, j;
    for (j = 0; j < ny; j++) {
        for (i = 0; i < nx; i++) {
            float dz = rough ? cliff_relief(xs[i], ys[j]) : 0.0f;
            gr__cave_add_vert(&b->m, gr_v3(xs[i], ys[j], z - dz));
        }
    }
    for (j = 0; j + 1 < ny; j++) {
        for (i = 0; i + 1 < nx; i++) {
            uint32_t v00 = first + (uint32_t)(j * nx + i), v10 = v00 + 1u;
            uint32_t v01 = v00 + (uint32_t)nx, v11 = v01 + 1u;
            if (gr__cave_in_hole(0.5f * (xs[i] + xs[i + 1]), 0.5f * (ys[j] + ys[j + 1]))) {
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

/* The slab's inner face (z = 0, facing -z, into the chamber): the grid
 * over the rectangle of the inner grid lines with the hole cells left out,
 * and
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
    uint32_t first = b->m.nv;
    uint32_t rect[N_RECT_LOOP];
    float ar[N_RECT_LOOP];
    float cx = 0.5f * (gr__cave_inner_x[0] + gr__cave_inner_x[GR__CAVE_N_INNER_X - 1]);
    float cy = 0.5f * (gr__cave_inner_y[0] + gr__cave_inner_y[GR__CAVE_N_INNER_Y - 1]);
    size_t i, j, n = 0;

    build_grid(b, gr__cave_inner_x, GR__CAVE_N_INNER_X, gr__cave_inner_y, GR__CAVE_N_INNER_Y,
               GR__CAVE_SLAB_IN_Z, 0, 0);
    /* The rectangle's boundary counter-clockwise from +z: the bottom row
     * left to right, the right column up, the top row right to left, the
     * left column down. */
    for (i = 0; i + 1 < GR__CAVE_N_INNER_X; i++) {
        rect[n++] = first + (uint32_t)i;
    }
    for (j = 0; j + 1 < GR__CAVE_N_INNER_Y; j++) {
        rect[n++] = first + (uint32_t)((j * GR__CAVE_N_INNER_X) + (GR__CAVE_N_INNER_X - 1));
    }
    for (i = GR__CAVE_N_INNER_X - 1; i > 0; i--) {
        rect[n++] = first + (uint32_t)(((GR__CAVE_N_INNER_Y - 1) * GR__CAVE_N_INNER_X) + i);
    }
    for (j = GR__CAVE_N_INNER_Y - 1; j > 0; j--) {
        rect[n++] = first + (uint32_t)(j * GR__CAVE_N_INNER_X);
    }
    for (i = 0; i < N_RECT_LOOP; i++) {
        uint32_t v = rect[i] - first;
        ar[i] = gr__cave_pseudo_angle(gr__cave_inner_x[v % GR__CAVE_N_INNER_X] - cx,
                                      gr__cave_inner_y[v / GR__CAVE_N_INNER_X] - cy);
    }
    /* The zipper proper (cave_common.c, shared with cave_rough.c). */
    gr__cave_zip(&b->m, rect, ar, (uint32_t)N_RECT_LOOP, b->mouth_first, b->mouth, TUBE_RING, cx,
                 cy);
}

static void build(builder *b)
{
    build_tube(b);
    build_inner_face(b);
    build_grid(b, gr__cave_outer_x, GR__CAVE_N_OUTER_X, gr__cave_outer_y, GR__CAVE_N_OUTER_Y,
               GR__CAVE_SLAB_OUT_Z, 1, 1);
    gr__cave_build_tunnel(&b->m, gr__cave_inner_x, GR__CAVE_N_INNER_X, gr__cave_inner_y,
                          GR__CAVE_N_INNER_Y, gr__cave_holes[0]);
    gr__cave_build_tunnel(&b->m, gr__cave_inner_x, GR__CAVE_N_INNER_X, gr__cave_inner_y,
                          GR__CAVE_N_INNER_Y, gr__cave_holes[1]);
    gr__cave_build_plateau(&b->m, gr__cave_outer_x, GR__CAVE_N_OUTER_X, gr__cave_outer_y,
                           GR__CAVE_N_OUTER_Y);
}

void gr_cave_builtin_counts(uint32_t *n_verts, uint32_t *n_tris)
{
    builder b;
    b.m.verts = NULL;
    b.m.idx = NULL;
    b.m.nv = 0;
    b.m.nt = 0;
    b.mouth_first = 0;
    build(&b);
    if (n_verts != NULL) {
        *n_verts = b.m.nv;
    }
    if (n_tris != NULL) {
        *n_tris = b.m.nt;
    }
}

void gr_cave_builtin_build(gr_vec3 *verts, uint32_t *idx, gr_mesh *mesh)
{
    builder b;
    b.m.verts = verts;
    b.m.idx = idx;
    b.m.nv = 0;
    b.m.nt = 0;
    b.mouth_first = 0;
    build(&b);
    if (mesh != NULL) {
        mesh->verts = verts;
        mesh->idx = idx;
        mesh->n_verts = b.m.nv;
        mesh->n_tris = b.m.nt;
    }
}
