/*
 * grid.c - the water-surface triangle grid (the paper's 256 x 256
 * vertices) and the rectangle of water a camera sees.
 *
 * Algorithm: an n x n lattice of rest points over a rectangle, each
 * displaced with gr_waves_sample; two triangles per cell, wound
 * counter-clockwise seen from above. The extent is the bounding box of
 * where the frustum's border rays (corners and edge midpoints) meet the
 * plane y = 0, clipped to a horizontal distance from the camera.
 *
 * Invariants: the last row and column sit exactly on x1 and z1, so two
 * grids over adjacent rectangles share their edge vertices bit for bit;
 * within a grid, cells share vertices by index: no cracks. The spectral
 * patch is periodic, so a grid spanning many patches tiles seamlessly.
 *
 * Determinism: each vertex is a pure function of its rest position and
 * the wave state; the order of evaluation does not matter.
 */
#include "water_int.h"

void gr_water_grid_counts(int n, size_t *n_verts, size_t *n_tris)
{
    size_t v = 0, t = 0;
    if (n >= 2 && n <= 4096) {
        v = (size_t)n * (size_t)n;
        t = 2u * (size_t)(n - 1) * (size_t)(n - 1);
    }
    if (n_verts != NULL) {
        *n_verts = v;
    }
    if (n_tris != NULL) {
        *n_tris = t;
    }
}

/* The rest coordinate of lattice line i of n over [a, b]. */
static gr_real lattice(gr_real a, gr_real b, int i, int n)
{
    if (i == n - 1) {
        return b;
    }
    return a + (((b - a) * (gr_real)i) / (gr_real)(n - 1));
}

/* The checks shared by the builders. */
static gr_status check_grid(const gr_waves *w, int n, gr_real x0, gr_real z0, gr_real x1, gr_real z1,
                            gr_error *err)
{
    if (w == NULL) {
        return gr_error_set(err, GR_EINVAL, "water grid: no waves");
    }
    if (n < 2 || n > 4096) {
        return gr_error_set(err, GR_EINVAL, "water grid of %d x %d vertices: out of [2, 4096]", n,
                            n);
    }
    if (!(x0 < x1) || !(z0 < z1)) {
        return gr_error_set(err, GR_EINVAL, "water grid: empty rectangle (need x0 < x1, z0 < z1)");
    }
    return GR_OK;
}

/* Rows [j0, j1) of the lattice, row j at pos[(j - base) n]: base 0 for
 * the whole grid's arrays, j0 for a strip's. */
static gr_status grid_rows(const gr_waves *w, int n, gr_real x0, gr_real z0, gr_real x1,
                           gr_real z1, int j0, int j1, int base, gr_vec3 *pos, gr_vec3 *nrm,
                           gr_error *err)
{
    int i = 0, j = 0;
    gr_status st = check_grid(w, n, x0, z0, x1, z1, err);
    if (st != GR_OK) {
        return st;
    }
    if (pos == NULL || nrm == NULL) {
        return gr_error_set(err, GR_EINVAL, "water grid: no output arrays");
    }
    if (j0 < 0 || j1 < j0 || j1 > n) {
        return gr_error_set(err, GR_EINVAL, "water grid: rows [%d, %d) outside [0, %d]", j0, j1, n);
    }
    for (j = j0; j < j1; j++) {
        gr_real z = lattice(z0, z1, j, n);
        for (i = 0; i < n; i++) {
            size_t v = ((size_t)(j - base) * (size_t)n) + (size_t)i;
            gr_waves_sample(w, lattice(x0, x1, i, n), z, &pos[v], &nrm[v]);
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

gr_status gr_water_grid_vertices(const gr_waves *w, int n, gr_real x0, gr_real z0, gr_real x1,
                                 gr_real z1, int j0, int j1, gr_vec3 *pos, gr_vec3 *nrm,
                                 gr_error *err)
{
    return grid_rows(w, n, x0, z0, x1, z1, j0, j1, 0, pos, nrm, err);
}

gr_status gr_water_grid_strip(const gr_waves *w, int n, gr_real x0, gr_real z0, gr_real x1,
                              gr_real z1, int j0, int j1, gr_vec3 *pos, gr_vec3 *nrm,
                              gr_error *err)
{
    return grid_rows(w, n, x0, z0, x1, z1, j0, j1, j0, pos, nrm, err);
}

gr_status gr_water_grid_strip_indices(int n, int rows, uint32_t *idx, gr_error *err)
{
    int i = 0, j = 0;
    size_t t = 0;
    if (idx == NULL) {
        return gr_error_set(err, GR_EINVAL, "water grid: no index array");
    }
    if (n < 2 || n > 4096) {
        return gr_error_set(err, GR_EINVAL, "water grid of %d x %d vertices: out of [2, 4096]", n,
                            n);
    }
    if (rows < 0 || rows > n - 1) {
        return gr_error_set(err, GR_EINVAL, "water grid: a strip of %d rows of cells (0..%d)", rows,
                            n - 1);
    }
    for (j = 0; j < rows; j++) {
        for (i = 0; i + 1 < n; i++) {
            uint32_t v00 = (uint32_t)((j * n) + i), v10 = v00 + 1u;
            uint32_t v01 = v00 + (uint32_t)n, v11 = v01 + 1u;
            /* Seen from above (+y), x right and z toward the viewer's
             * bottom, (v00, v01, v11) turns counter-clockwise: its normal
             * (v01 - v00) x (v11 - v00) = z x (x + z) = +y. */
            idx[t++] = v00;
            idx[t++] = v01;
            idx[t++] = v11;
            idx[t++] = v00;
            idx[t++] = v11;
            idx[t++] = v10;
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

gr_status gr_water_grid_indices(int n, uint32_t *idx, gr_error *err)
{
    if (n < 2 || n > 4096) {
        return gr_error_set(err, GR_EINVAL, "water grid of %d x %d vertices: out of [2, 4096]", n,
                            n);
    }
    return gr_water_grid_strip_indices(n, n - 1, idx, err);
}

gr_status gr_water_grid_build(const gr_waves *w, int n, gr_real x0, gr_real z0, gr_real x1,
                              gr_real z1, gr_vec3 *pos, gr_vec3 *nrm, uint32_t *idx,
                              gr_error *err)
{
    gr_status st;
    if (w == NULL || pos == NULL || nrm == NULL || idx == NULL) {
        return gr_error_set(err, GR_EINVAL, "gr_water_grid_build: no waves or no output arrays");
    }
    st = gr_water_grid_vertices(w, n, x0, z0, x1, z1, 0, n, pos, nrm, err);
    if (st != GR_OK) {
        return st;
    }
    return gr_water_grid_indices(n, idx, err);
}

/* Grows the box by where the ray from the camera along d meets y = 0,
 * clipped to the horizontal distance r. */
static void add_ray(const gr_camera *cam, gr_vec3 d, gr_real r, gr_real box[4])
{
    gr_real h2 = (d.x * d.x) + (d.z * d.z), px = cam->pos.x, pz = cam->pos.z;
    gr_real hl = gr_sqrtf(h2);
    if (!(hl > 0.0f)) {
        return; /* straight down or up: the footprint is the camera's own */
    }
    if (d.y < 0.0f && cam->pos.y > 0.0f) {
        gr_real tt = cam->pos.y / -d.y;  /* ray length to the water */
        gr_real dist = tt * hl;          /* its horizontal reach */
        gr_real s = (dist < r) ? tt : (r / hl);
        px += d.x * s;
        pz += d.z * s;
    } else {
        px += d.x * (r / hl);
        pz += d.z * (r / hl);
    }
    box[0] = gr_minr(box[0], px);
    box[1] = gr_minr(box[1], pz);
    box[2] = gr_maxr(box[2], px);
    box[3] = gr_maxr(box[3], pz);
}

int gr_water_grid_extent(const gr_camera *cam, gr_real max_dist, gr_real *x0, gr_real *z0,
                         gr_real *x1, gr_real *z1)
{
    gr_real box[4];
    int a = 0, b = 0, ok = 1;
    if (cam == NULL) {
        box[0] = -max_dist;
        box[1] = -max_dist;
        box[2] = max_dist;
        box[3] = max_dist;
        ok = 0;
    } else {
        box[0] = cam->pos.x;
        box[1] = cam->pos.z;
        box[2] = cam->pos.x;
        box[3] = cam->pos.z;
        if (!(max_dist > 0.0f)) {
            ok = 0;
        } else {
            gr_real th = cam->tan_half_h, tw = cam->tan_half_h * cam->aspect;
            /* the border of the image, 8 steps per edge: a frustum side
             * meets the plane in a straight line, but the clip to
             * max_dist bends it into an arc, which the extra points
             * follow (the box may miss a sliver of an arc: < 1% of r) */
            for (a = -8; a <= 8; a++) {
                for (b = -8; b <= 8; b++) {
                    gr_vec3 d;
                    if (a != -8 && a != 8 && b != -8 && b != 8) {
                        continue;
                    }
                    d = gr_v3_add(cam->fwd,
                                  gr_v3_add(gr_v3_scale(cam->right, (tw * (gr_real)a) / 8.0f),
                                            gr_v3_scale(cam->up, (th * (gr_real)b) / 8.0f)));
                    add_ray(cam, d, max_dist, box);
                }
            }
            {
                gr_vec3 d = cam->fwd;
                add_ray(cam, d, max_dist, box);
            }
        }
    }
    if (x0 != NULL) {
        *x0 = box[0];
    }
    if (z0 != NULL) {
        *z0 = box[1];
    }
    if (x1 != NULL) {
        *x1 = box[2];
    }
    if (z1 != NULL) {
        *z1 = box[3];
    }
    return ok;
}
