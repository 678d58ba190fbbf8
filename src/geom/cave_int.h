/*
 * cave_int.h - helpers shared by the two generated caves, cave.c (the
 * built-in cave) and cave_rough.c (the 134 k-triangle rough cave); not
 * public. Both caves have the same layout (docs/cave.md) and are built by
 * the same counting-or-storing mesh builder, so the layout tables, the
 * builder's primitives, the profiles, the value noise and the pieces
 * whose logic is the same for both tessellations (tunnel walls, cliff top,
 * inner-face zipper) live once, here and in cave_common.c; what differs
 * (ring shape, noise octaves, grids, relief) stays in each file.
 *
 * Determinism: everything here uses only float +, -, *, /, gr_floorf and
 * integer hashing in a fixed order; with -ffp-contract=off a call (or an
 * inlined copy) gives the same bits as the code it replaced, which the
 * pinned checksums of tests/geom/test_cave*.c check.
 */
#ifndef GROTTO_CAVE_INT_H
#define GROTTO_CAVE_INT_H

#include "grotto/geom.h"

#ifndef GR_INTERNAL
#define GR_INTERNAL
#endif

/* The common layout, metres (y up, water at y = 0). */
#define GR__CAVE_TUBE_FRONT_Z 0.0f    /* the mouth ring lies in the slab's inner face */
#define GR__CAVE_TUBE_BACK_Z (-56.0f) /* the back wall of the chamber */
#define GR__CAVE_LENGTH 56.0f         /* f = -z / GR__CAVE_LENGTH runs 0..1 */
#define GR__CAVE_WALL_BOTTOM (-40.0f) /* below any sea floor */
#define GR__CAVE_SLAB_IN_Z 0.0f
#define GR__CAVE_SLAB_OUT_Z 2.5f
#define GR__CAVE_CLIFF_TOP 25.0f
#define GR__CAVE_PLATEAU_BACK_Z (-70.0f)

/* The slab's base grid lines (cave_common.c has the values and why). The
 * hole edges are among them. Counts are fixed here so that both files can
 * size arrays by them. */
#define GR__CAVE_N_INNER_X 6u
#define GR__CAVE_N_INNER_Y 6u
#define GR__CAVE_N_OUTER_X 12u
#define GR__CAVE_N_OUTER_Y 10u
GR_INTERNAL extern const float gr__cave_inner_x[GR__CAVE_N_INNER_X];
GR_INTERNAL extern const float gr__cave_inner_y[GR__CAVE_N_INNER_Y];
GR_INTERNAL extern const float gr__cave_outer_x[GR__CAVE_N_OUTER_X];
GR_INTERNAL extern const float gr__cave_outer_y[GR__CAVE_N_OUTER_Y];

/* The two openings: x0, x1, y0, y1 (the entrance, the submerged one). */
GR_INTERNAL extern const float gr__cave_holes[2][4];

/* Profiles along the cave at f = -z / 56 (0 = entrance, 1 = back):
 * half-width, vault height above the water, sideways offset of the axis. */
#define GR__CAVE_N_KNOTS 6
GR_INTERNAL extern const float gr__cave_knot_f[GR__CAVE_N_KNOTS];
GR_INTERNAL extern const float gr__cave_knot_halfw[GR__CAVE_N_KNOTS];
GR_INTERNAL extern const float gr__cave_knot_roof[GR__CAVE_N_KNOTS];
GR_INTERNAL extern const float gr__cave_knot_xc[GR__CAVE_N_KNOTS];

/* The mesh being built: each file's builder embeds one as its first
 * member. With verts (idx) NULL only the vertices (triangles) are counted,
 * so counting and building run the same code. */
typedef struct gr__cave_mesh {
    gr_vec3 *verts; /* NULL: count only */
    uint32_t *idx;
    uint32_t nv, nt;
} gr__cave_mesh;

/* The builder's primitives are static inline: called per vertex and per
 * triangle, and too small for a call to pay. */
static GR_INLINE uint32_t gr__cave_add_vert(gr__cave_mesh *m, gr_vec3 p)
{
    if (m->verts != NULL) {
        m->verts[m->nv] = p;
    }
    return m->nv++;
}

static GR_INLINE void gr__cave_add_tri(gr__cave_mesh *m, uint32_t i0, uint32_t i1, uint32_t i2)
{
    if (m->idx != NULL) {
        m->idx[(3 * (size_t)m->nt) + 0] = i0;
        m->idx[(3 * (size_t)m->nt) + 1] = i1;
        m->idx[(3 * (size_t)m->nt) + 2] = i2;
    }
    m->nt++;
}

/* A quad i0 i1 i2 i3, counter-clockwise from its front. */
static GR_INLINE void gr__cave_add_quad(gr__cave_mesh *m, uint32_t i0, uint32_t i1, uint32_t i2,
                                        uint32_t i3)
{
    gr__cave_add_tri(m, i0, i1, i2);
    gr__cave_add_tri(m, i0, i2, i3);
}

/* Smoothstep of t clamped to [0, 1]. */
static GR_INLINE float gr__cave_smooth01(float t)
{
    t = gr_clampr(t, 0.0f, 1.0f);
    return t * t * (3.0f - (2.0f * t));
}

/* The profile knots (one of gr__cave_knot_*) at f: a smoothstep between
 * knots, so C1 with flat tangents at the knots. */
GR_INTERNAL float gr__cave_profile(const float *knots, float f);

/* Smooth value noise in [-1, 1]: hash lattice values (splitmix64 finaliser
 * gr_hash64) blended trilinearly with smoothstep weights (cf. Perlin
 * 1985). Coordinates must stay within a few hundred lattice cells, so the
 * float-to-int conversions are exact. */
GR_INTERNAL float gr__cave_value_noise(gr_vec3 p, uint64_t seed);

/* 1 when (x, y) is strictly inside one of the openings. */
GR_INTERNAL int gr__cave_in_hole(float x, float y);

/* A pseudo-angle of (dx, dy) in [0, 4): 0 straight down, increasing
 * counter-clockwise seen from +z. */
GR_INTERNAL float gr__cave_pseudo_angle(float dx, float dy);

/* The zipper between the inner face's outline and the tube's mouth ring
 * (greedy pseudo-angle contour stitching, see cave.c): rect[0..n_rect) is
 * the outline counter-clockwise from +z with its pseudo-angles ar round
 * (cx, cy); the ring is the n_ring vertices from mouth_first at positions
 * mouth[], clockwise from +z. Emits n_rect + n_ring triangles facing -z. */
GR_INTERNAL void gr__cave_zip(gr__cave_mesh *m, const uint32_t *rect, const float *ar,
                              uint32_t n_rect, uint32_t mouth_first, const gr_vec3 *mouth,
                              uint32_t n_ring, float cx, float cy);

/* The four walls of a hole (x0, x1, y0, y1), swept from the slab's inner
 * face to its outer one and cut at the grid lines xs[0..nx), ys[0..ny)
 * that fall inside the hole, so their edges match the faces' edges. */
GR_INTERNAL void gr__cave_build_tunnel(gr__cave_mesh *m, const float *xs, uint32_t nx,
                                       const float *ys, uint32_t ny, const float *hole);

/* The cliff top at y = 25 from the cliff face back to z = -70, cut at the
 * cliff's x lines xs[0..nx) so its front edge matches the cliff's top
 * edge; faces +y. Then the massif's sides (x = xs[0], xs[nx-1]) and back
 * (z = -70) down to the wall bottom, on the cliff's lines xs and
 * ys[0..ny), facing out. */
GR_INTERNAL void gr__cave_build_plateau(gr__cave_mesh *m, const float *xs, uint32_t nx,
                                        const float *ys, uint32_t ny);

#endif /* GROTTO_CAVE_INT_H */
