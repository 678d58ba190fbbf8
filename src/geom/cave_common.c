/*
 * cave_common.c - the code and tables shared by the two generated caves,
 * cave.c (the built-in cave) and cave_rough.c (the rough benchmark cave);
 * cave_int.h declares them and says what each does. Kept in one place
 * because the caves must agree on the layout (the rough cave is the
 * built-in one, finer), and the shared pieces had been copied verbatim.
 *
 * Determinism: only float +, -, *, /, gr_floorf and integer hashing, in a
 * fixed order (see cave.c); the meshes' checksums are pinned by
 * tests/geom/test_cave.c and tests/geom/test_cave_rough.c.
 */
#include "cave_int.h"

/* The slab grids. The lines at +-2.25, +-1 (x) and -6.3, -1.8, -0.3, 1
 * (y) are the hole edges and must appear in both faces. The inner grid
 * covers only a rectangle around the openings, well inside the mouth ring;
 * a zipper joins its boundary to the ring (gr__cave_zip). */
const float gr__cave_inner_x[GR__CAVE_N_INNER_X] = {-3.5f, -2.25f, -1.0f, 1.0f, 2.25f, 3.5f};
const float gr__cave_inner_y[GR__CAVE_N_INNER_Y] = {-7.5f, -6.3f, -1.8f, -0.3f, 1.0f, 2.0f};
/* The cliff's lines are denser above the water and near the entrance,
 * where its relief is seen from the sea; below the water nothing sees it. */
const float gr__cave_outer_x[GR__CAVE_N_OUTER_X] = {-60.0f, -15.0f, -9.0f, -5.0f, -2.25f, -1.0f,
                                                    1.0f,   2.25f,  5.0f,  9.0f, 15.0f,  60.0f};
const float gr__cave_outer_y[GR__CAVE_N_OUTER_Y] = {-40.0f, -6.3f, -1.8f, -0.3f, 1.0f,
                                                    3.5f,   6.5f,  10.0f, 14.5f, 25.0f};

const float gr__cave_holes[2][4] = {
    {-1.0f, 1.0f, -0.3f, 1.0f},    /* the entrance, 2 m x 1.3 m, 1 m above water */
    {-2.25f, 2.25f, -6.3f, -1.8f}, /* the submerged opening, 4.5 m x 4.5 m */
};

const float gr__cave_knot_f[GR__CAVE_N_KNOTS] = {0.0f, 0.15f, 0.45f, 0.7f, 0.9f, 1.0f};
const float gr__cave_knot_halfw[GR__CAVE_N_KNOTS] = {7.5f, 9.5f, 13.0f, 12.0f, 8.5f, 6.0f};
const float gr__cave_knot_roof[GR__CAVE_N_KNOTS] = {6.0f, 8.0f, 13.0f, 12.0f, 9.0f, 7.0f};
const float gr__cave_knot_xc[GR__CAVE_N_KNOTS] = {0.0f, 0.5f, 1.5f, -1.5f, -1.0f, 0.0f};

float gr__cave_profile(const float *knots, float f)
{
    int i;
    for (i = 0; i + 2 < GR__CAVE_N_KNOTS; i++) {
        if (f < gr__cave_knot_f[i + 1]) {
            break;
        }
    }
    return knots[i]
           + ((knots[i + 1] - knots[i])
              * gr__cave_smooth01((f - gr__cave_knot_f[i])
                                  / (gr__cave_knot_f[i + 1] - gr__cave_knot_f[i])));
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

float gr__cave_value_noise(gr_vec3 p, uint64_t seed)
{
    float fx = gr_floorf(p.x), fy = gr_floorf(p.y), fz = gr_floorf(p.z);
    int32_t ix = (int32_t)fx, iy = (int32_t)fy, iz = (int32_t)fz;
    float tx = gr__cave_smooth01(p.x - fx), ty = gr__cave_smooth01(p.y - fy);
    float tz = gr__cave_smooth01(p.z - fz);
    float c00 = lerp(lattice(ix, iy, iz, seed), lattice(ix + 1, iy, iz, seed), tx);
    float c10 = lerp(lattice(ix, iy + 1, iz, seed), lattice(ix + 1, iy + 1, iz, seed), tx);
    float c01 = lerp(lattice(ix, iy, iz + 1, seed), lattice(ix + 1, iy, iz + 1, seed), tx);
    float c11 = lerp(lattice(ix, iy + 1, iz + 1, seed), lattice(ix + 1, iy + 1, iz + 1, seed), tx);
    return lerp(lerp(c00, c10, ty), lerp(c01, c11, ty), tz);
}

/* Strictly inside: a grid cell whose centre is, is left out (and in
 * cave_rough.c so is a grid vertex, which no cell then uses). */
int gr__cave_in_hole(float x, float y)
{
    int h;
    for (h = 0; h < 2; h++) {
        if (x > gr__cave_holes[h][0] && x < gr__cave_holes[h][1] && y > gr__cave_holes[h][2]
            && y < gr__cave_holes[h][3]) {
            return 1;
        }
    }
    return 0;
}

/* Monotonic in the true angle and needs only +, -, / and |.|, so the
 * zipper's choices are the same bits everywhere (atan2 would not be). */
float gr__cave_pseudo_angle(float dx, float dy)
{
    float p = dx / (gr_absr(dx) + gr_absr(dy));
    if (dy > 0.0f) {
        return 2.0f - p;
    }
    return (dx >= 0.0f) ? p : 4.0f + p;
}

/* The pseudo-angle of the ring's i-th vertex in counter-clockwise order:
 * the ring runs clockwise from +z (see build_tube), so it is taken
 * backwards. Recomputed where needed rather than stored, so the caller
 * needs no array per ring vertex; the same inputs give the same bits. */
static float ring_angle(const gr_vec3 *mouth, uint32_t n_ring, uint32_t i, float cx, float cy)
{
    uint32_t k = n_ring - 1u - i;
    return gr__cave_pseudo_angle(mouth[k].x - cx, mouth[k].y - cy);
}

/* Contour stitching as in Fuchs, Kedem and Uselton 1977, but with a greedy
 * angle rule instead of their optimal search: both loops run
 * counter-clockwise seen from +z, each sorted by pseudo-angle around the
 * rectangle's centre, around which both are star-shaped; each step
 * advances along whichever loop's next vertex comes first, emitting one
 * triangle. */
void gr__cave_zip(gr__cave_mesh *m, const uint32_t *rect, const float *ar, uint32_t n_rect,
                  uint32_t mouth_first, const gr_vec3 *mouth, uint32_t n_ring, float cx, float cy)
{
    uint32_t i, j, r0 = 0, o0 = 0;
    float a0 = ring_angle(mouth, n_ring, 0, cx, cy);
    /* Start each loop at its smallest pseudo-angle, just past straight
     * down. */
    for (i = 1; i < n_rect; i++) {
        r0 = (ar[i] < ar[r0]) ? i : r0;
    }
    for (i = 1; i < n_ring; i++) {
        float a = ring_angle(mouth, n_ring, i, cx, cy);
        if (a < a0) {
            o0 = i;
            a0 = a;
        }
    }
    i = 0;
    j = 0;
    while (i < n_rect || j < n_ring) {
        uint32_t ri = (r0 + i) % n_rect, ri1 = (r0 + i + 1u) % n_rect;
        uint32_t oj = (o0 + j) % n_ring, oj1 = (o0 + j + 1u) % n_ring;
        /* The next vertex's angle, one turn on (+4) once it wraps round
         * to the start. */
        float next_r = ar[ri1] + ((i + 1u == n_rect) ? 4.0f : 0.0f);
        float next_o = ring_angle(mouth, n_ring, oj1, cx, cy) + ((j + 1u == n_ring) ? 4.0f : 0.0f);
        /* The ring's vertex at loop position p is mouth_first + (n_ring - 1 - p). */
        uint32_t v_oj = mouth_first + (n_ring - 1u - oj);
        uint32_t v_oj1 = mouth_first + (n_ring - 1u - oj1);
        /* Both triangles are clockwise seen from +z: they face -z. */
        if (j == n_ring || (i < n_rect && next_r <= next_o)) {
            gr__cave_add_tri(m, rect[ri], rect[ri1], v_oj);
            i++;
        } else {
            gr__cave_add_tri(m, rect[ri], v_oj1, v_oj);
            j++;
        }
    }
}

/* One tunnel wall panel: the segment (x0, y0) - (x1, y1) of a hole's rim,
 * swept from the inner face to the outer one, facing (nx, ny). */
static void tunnel_panel(gr__cave_mesh *m, float x0, float y0, float x1, float y1, float nx,
                         float ny)
{
    uint32_t p0 = gr__cave_add_vert(m, gr_v3(x0, y0, GR__CAVE_SLAB_IN_Z));
    uint32_t p1 = gr__cave_add_vert(m, gr_v3(x1, y1, GR__CAVE_SLAB_IN_Z));
    uint32_t p2 = gr__cave_add_vert(m, gr_v3(x1, y1, GR__CAVE_SLAB_OUT_Z));
    uint32_t p3 = gr__cave_add_vert(m, gr_v3(x0, y0, GR__CAVE_SLAB_OUT_Z));
    /* p0 p1 p2 has normal (p1 - p0) x (+z) = (dy, -dx, 0) times the slab
     * thickness; keep it if that agrees with the facing. */
    float dx = x1 - x0, dy = y1 - y0;
    if ((dy * nx) - (dx * ny) > 0.0f) {
        gr__cave_add_quad(m, p0, p1, p2, p3);
    } else {
        gr__cave_add_quad(m, p0, p3, p2, p1);
    }
}

void gr__cave_build_tunnel(gr__cave_mesh *m, const float *xs, uint32_t nx, const float *ys,
                           uint32_t ny, const float *hole)
{
    uint32_t i;
    for (i = 0; i + 1 < nx; i++) {
        if (xs[i] >= hole[0] && xs[i + 1] <= hole[1]) {
            tunnel_panel(m, xs[i], hole[2], xs[i + 1], hole[2], 0.0f, 1.0f);  /* floor */
            tunnel_panel(m, xs[i], hole[3], xs[i + 1], hole[3], 0.0f, -1.0f); /* lintel */
        }
    }
    for (i = 0; i + 1 < ny; i++) {
        if (ys[i] >= hole[2] && ys[i + 1] <= hole[3]) {
            tunnel_panel(m, hole[0], ys[i], hole[0], ys[i + 1], 1.0f, 0.0f);
            tunnel_panel(m, hole[1], ys[i], hole[1], ys[i + 1], -1.0f, 0.0f);
        }
    }
}

void gr__cave_build_plateau(gr__cave_mesh *m, const float *xs, uint32_t nx, const float *ys,
                            uint32_t ny)
{
    uint32_t first = m->nv, i, j, back = 0, side = 0, k = 0;
    for (i = 0; i < nx; i++) {
        gr__cave_add_vert(m, gr_v3(xs[i], GR__CAVE_CLIFF_TOP, GR__CAVE_SLAB_OUT_Z));
        gr__cave_add_vert(m, gr_v3(xs[i], GR__CAVE_CLIFF_TOP, GR__CAVE_PLATEAU_BACK_Z));
    }
    for (i = 0; i + 1 < nx; i++) {
        uint32_t f0 = first + (2u * i), f1 = f0 + 2u;
        /* front i, front i+1, back i+1, back i: counter-clockwise from
         * above. */
        gr__cave_add_quad(m, f0, f1, f1 + 1u, f0 + 1u);
    }
    /* The massif: the rock round the chamber is solid, so its sides and
     * back are closed, from the cliff top down to the tube's wall bottom.
     * Without them the water beside and behind the chamber would see the
     * sky under the cliff top, which the real headland does not allow,
     * and the transport's grids would carry that light across the
     * chamber's thin walls. The walls are grids on the cliff's lines (xs
     * across the back, ys up every wall), so each edge meets its
     * neighbour's exactly: no T-junctions, no cracks. They have their own
     * vertices, so the cliff top's normals stay vertical. Each faces out. */
    back = m->nv;
    for (j = 0; j < ny; j++) {
        for (i = 0; i < nx; i++) {
            gr__cave_add_vert(m, gr_v3(xs[i], ys[j], GR__CAVE_PLATEAU_BACK_Z));
        }
    }
    for (j = 0; j + 1 < ny; j++) {
        for (i = 0; i + 1 < nx; i++) {
            uint32_t v00 = back + (j * nx) + i, v01 = v00 + nx;
            /* counter-clockwise seen from -z */
            gr__cave_add_quad(m, v00, v01, v01 + 1u, v00 + 1u);
        }
    }
    for (k = 0; k < 2; k++) {
        float x = (k == 0) ? xs[0] : xs[nx - 1u];
        side = m->nv;
        for (j = 0; j < ny; j++) {
            gr__cave_add_vert(m, gr_v3(x, ys[j], GR__CAVE_SLAB_OUT_Z));
            gr__cave_add_vert(m, gr_v3(x, ys[j], GR__CAVE_PLATEAU_BACK_Z));
        }
        for (j = 0; j + 1 < ny; j++) {
            uint32_t f0 = side + (2u * j), f1 = f0 + 2u; /* front j, front j+1 */
            if (k == 0) {
                /* seen from -x: back j, front j, front j+1, back j+1 */
                gr__cave_add_quad(m, f0 + 1u, f0, f1, f1 + 1u);
            } else {
                gr__cave_add_quad(m, f0, f0 + 1u, f1 + 1u, f1);
            }
        }
    }
}
