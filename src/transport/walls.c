/*
 * walls.c - the floor and volume fields read with the rock as a wall.
 *
 * The fields live at grid nodes and are interpolated between them. Where
 * a wall runs through a cell, plain (bi/tri)linear weights let a node on
 * the far side of the wall (the open sea behind a cave's side wall) lend
 * its light to a point inside, and a node inside the rock (whose rays all
 * end in it: no light) lend its darkness: tests/scenes/t-entrance read
 * the floor's sky light 1.5-4x too bright along the walls' feet at 32 x 32
 * floor nodes (docs/limits.md). So, once per mesh and grid:
 *  - every node is marked in the water or in the rock (wall_node);
 *  - every cell whose corners are not all in the water and in sight of
 *    each other (straight clear segments) is cut into sub-cells (4 x 4 on
 *    the floor, 4 x 4 x 2 in the volume), and each sub-cell keeps which
 *    corners its centre sees along a clear segment (a bit a corner; only
 *    corners in the water). A clean cell's sub-cells see every corner.
 * A read takes the sub-cell p falls in and renormalises the linear
 * weights over the corners it sees. A sub-cell that sees none, or whose
 * centre is in the rock (a wall thinner than the sub-cell: its centre
 * cannot tell the sides apart), has mask 0, and the read traces from p
 * itself to the corners in the water; if it sees none either, the
 * corners in the water count, and failing those the plain weights (the
 * integer frame, src/fixed/, the same with its own rays). Clean cells read exactly as before (the same bits), and
 * the weights still sum to one, so a uniform field stays uniform.
 * The masks depend on the mesh and the grids only, cost a few rays a cell
 * (the cut cells' sub-cells most), and are not cached: they are rebuilt
 * in the renderer's prepare step ("walls"). render.interpolation = linear
 * keeps the plain weights (and skips the step).
 * Every item writes only its own node's bytes: the same bits for any
 * thread split.
 */
#include "transport_int.h"

static const gr_real axis_n[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                     {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

int gr__tr_inside_rock(const gr_transport *tr, gr_vec3 p)
{
    int k = 0, back = 0, front = 0;
    if (tr->mesh == NULL || tr->mesh->n_tris == 0) {
        return 0;
    }
    for (k = 0; k < 6; k++) {
        gr_vec3 d = gr_v3(axis_n[k][0], axis_n[k][1], axis_n[k][2]);
        gr_hit h;
        if (gr__tr_closest(tr, p, d, GR_TR_FAR, &h)) {
            int behind = 0;
            (void)gr__tr_tri_normal(tr, h.prim, d, &behind);
            back += behind;
            front += !behind;
        }
    }
    return back > front;
}

/* The segment from a to b is clear of the rock. */
static int clear(const gr_transport *tr, gr_vec3 a, gr_vec3 b)
{
    gr_vec3 d = gr_v3_sub(b, a);
    gr_real len = gr_sqrtf(gr_v3_dot(d, d));
    if (!(len > GR_R(0.0))) {
        return 1;
    }
    return !gr__tr_occluded(tr, a, gr_v3_scale(d, GR_R(1.0) / len), len);
}

/* Point i's position for the wall tests: kept GR_TR_EPS inside the water
 * (off the floor plane and the surface, where a mesh's faces may lie). */
static gr_vec3 test_pos(const gr_transport *tr, uint32_t i, int *is_floor)
{
    gr_vec3 p = gr__tr_item_pos(tr, i, is_floor);
    p.y = gr_clampr(p.y, -tr->depth + GR_TR_EPS, -GR_TR_EPS);
    return p;
}

uint32_t gr_transport_walls_items(const gr_transport *tr)
{
    return (tr->wall_node != NULL && tr->mesh != NULL && tr->mesh->n_tris > 0)
               ? gr_transport_points(tr)
               : 0u;
}

void gr_transport_walls_nodes(gr_transport *tr, uint32_t i0, uint32_t i1)
{
    uint32_t i = 0, n = gr_transport_walls_items(tr);
    for (i = i0; i < i1 && i < n; i++) {
        int is_floor = 0;
        gr_vec3 p = test_pos(tr, i, &is_floor);
        tr->wall_node[i] = (uint8_t)!gr__tr_inside_rock(tr, p);
    }
}

/* The corners of the cell whose lowest node is point i (is_floor: 4, in
 * x then z; else 8, q = dx + 2 dz + 4 dy), their point indices and test
 * positions; 0 if i is on the grid's last row, column or level. */
static int corners(const gr_transport *tr, uint32_t i, uint32_t *idx, gr_vec3 *c, int *is_floor)
{
    uint32_t nf = (uint32_t)(tr->fnx * tr->fnz);
    int q = 0, nq = 0, f = 0;
    if (i < nf) {
        int cx = (int)(i % (uint32_t)tr->fnx), cz = (int)(i / (uint32_t)tr->fnx);
        if (cx > tr->fnx - 2 || cz > tr->fnz - 2) {
            return 0;
        }
        *is_floor = 1;
        nq = 4;
        for (q = 0; q < 4; q++) {
            idx[q] = i + (uint32_t)(q & 1) + ((uint32_t)(q >> 1) * (uint32_t)tr->fnx);
        }
    } else {
        uint32_t v = i - nf, plane = (uint32_t)(tr->vnx * tr->vnz), r = v % plane;
        int cx = (int)(r % (uint32_t)tr->vnx), cz = (int)(r / (uint32_t)tr->vnx);
        int lev = (int)(v / plane);
        if (cx > tr->vnx - 2 || cz > tr->vnz - 2 || lev > tr->vny - 2) {
            return 0;
        }
        *is_floor = 0;
        nq = 8;
        for (q = 0; q < 8; q++) {
            idx[q] = i + (uint32_t)(q & 1) + ((uint32_t)((q >> 1) & 1) * (uint32_t)tr->vnx) +
                     ((uint32_t)(q >> 2) * plane);
        }
    }
    for (q = 0; q < nq; q++) {
        c[q] = test_pos(tr, idx[q], &f);
    }
    return nq;
}

void gr_transport_walls_cells(gr_transport *tr, uint32_t i0, uint32_t i1)
{
    uint32_t i = 0, n = gr_transport_walls_items(tr), nf = (uint32_t)(tr->fnx * tr->fnz);
    for (i = i0; i < i1 && i < n; i++) {
        uint32_t idx[8];
        gr_vec3 c[8];
        int is_floor = 0, nq = corners(tr, i, idx, c, &is_floor), q = 0, b = 0, k = 0;
        int nsub = is_floor ? GR_TR_WALL_FSUB : GR_TR_WALL_VSUB;
        uint8_t all = (uint8_t)((1u << nq) - 1u), valid = 0u, *out = NULL;
        int clean = 1;
        if (nq == 0) {
            continue;
        }
        out = is_floor ? &tr->wall_fsub[(size_t)i * GR_TR_WALL_FSUB]
                       : &tr->wall_vsub[(size_t)(i - nf) * GR_TR_WALL_VSUB];
        for (q = 0; q < nq; q++) {
            if (tr->wall_node[idx[q]]) {
                valid = (uint8_t)(valid | (1u << q));
            }
        }
        clean = (valid == all);
        for (q = 0; q < nq && clean; q++) {
            for (b = q + 1; b < nq && clean; b++) {
                clean = clear(tr, c[q], c[b]);
            }
        }
        for (k = 0; k < nsub; k++) {
            gr_real u = 0, v = 0, w = 0;
            gr_vec3 p;
            uint8_t mask = 0u;
            if (clean) {
                out[k] = all;
                continue;
            }
            /* sub-cell k: x fastest, then z, then depth */
            u = ((gr_real)(k % 4) + GR_R(0.5)) / GR_R(4.0);
            v = ((gr_real)((k / 4) % 4) + GR_R(0.5)) / GR_R(4.0);
            w = ((gr_real)(k / 16) + GR_R(0.5)) / GR_R(2.0);
            p = gr_v3(c[0].x + (u * (c[1].x - c[0].x)), c[0].y,
                      c[0].z + (v * (c[2].z - c[0].z)));
            if (!is_floor) {
                p.y = c[0].y + (w * (c[4].y - c[0].y));
            }
            if (gr__tr_inside_rock(tr, p)) {
                /* a wall thinner than the sub-cell: which side the point
                 * is on is not known here; the read traces (mask 0) */
                out[k] = 0u;
                continue;
            }
            for (q = 0; q < nq; q++) {
                if (((valid >> q) & 1u) && clear(tr, p, c[q])) {
                    mask = (uint8_t)(mask | (1u << q));
                }
            }
            out[k] = mask;
        }
    }
}

/* The mask of the sub-cell at fractions (fx, fz) of a floor cell. */
uint8_t gr__tr_wall_fmask(const gr_transport *tr, int ix, int iz, gr_real fx, gr_real fz)
{
    int sx = (int)(fx * GR_R(4.0)), sz = (int)(fz * GR_R(4.0));
    sx = (sx > 3) ? 3 : sx;
    sz = (sz > 3) ? 3 : sz;
    return tr->wall_fsub[((size_t)((iz * tr->fnx) + ix) * GR_TR_WALL_FSUB) + (size_t)((sz * 4) + sx)];
}

uint8_t gr__tr_wall_vmask(const gr_transport *tr, uint32_t node, gr_real fx, gr_real fz, gr_real fy)
{
    int sx = (int)(fx * GR_R(4.0)), sz = (int)(fz * GR_R(4.0)), sy = (int)(fy * GR_R(2.0));
    sx = (sx > 3) ? 3 : sx;
    sz = (sz > 3) ? 3 : sz;
    sy = (sy > 1) ? 1 : sy;
    return tr->wall_vsub[((size_t)node * GR_TR_WALL_VSUB) + (size_t)((sy * 16) + (sz * 4) + sx)];
}

uint8_t gr__tr_wall_trace(const gr_transport *tr, gr_vec3 p, const uint32_t *idx, int nq)
{
    uint8_t mask = 0u;
    int q = 0, f = 0;
    p.y = gr_clampr(p.y, -tr->depth + GR_TR_EPS, -GR_TR_EPS);
    for (q = 0; q < nq; q++) {
        if (tr->wall_node[idx[q]] && clear(tr, p, test_pos(tr, idx[q], &f))) {
            mask = (uint8_t)(mask | (1u << q));
        }
    }
    return mask;
}

int gr__tr_wall_weights(const gr_transport *tr, const uint32_t *idx, gr_real *w, int nq,
                        uint8_t mask)
{
    gr_real s = GR_R(0.0);
    int q = 0, pass = 0;
    /* pass 0: the corners the sub-cell sees; 1: those in the water */
    for (pass = 0; pass < 2; pass++) {
        s = GR_R(0.0);
        for (q = 0; q < nq; q++) {
            int ok = (pass == 0) ? (int)((mask >> q) & 1u) : (int)tr->wall_node[idx[q]];
            if (ok) {
                s += w[q];
            }
        }
        if (s > GR_R(0.0)) {
            break;
        }
    }
    if (!(s > GR_R(0.0))) {
        return 0; /* nothing in sight: the plain weights */
    }
    for (q = 0; q < nq; q++) {
        int ok = (pass == 0) ? (int)((mask >> q) & 1u) : (int)tr->wall_node[idx[q]];
        w[q] = ok ? (w[q] / s) : GR_R(0.0);
    }
    return 1;
}
