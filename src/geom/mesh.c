/*
 * mesh.c - the watertight ray/triangle test and the exhaustive mesh loops
 * (closest hit, any hit), mesh validation and vertex normals.
 *
 * Algorithm: Woop, Benthin and Wald, "Watertight Ray/Triangle
 * Intersection", JCGT 2(1), 2013. Per ray: pick the axis kz where |dir| is
 * largest, take the other two in cyclic order (kx, ky), and build a shear
 * that maps the ray to the +z axis through the origin. Per triangle:
 * translate the vertices by -org, shear them, and evaluate the three 2-D
 * edge functions U, V, W (scaled barycentrics of vertices 0, 1, 2) in
 * float; the signs decide the hit, T / (U + V + W) is the distance.
 *
 * Why it is watertight: a vertex's sheared (x, y) depends only on the
 * vertex and the ray, never on the triangle, so a shared edge's edge
 * function is the same expression in both triangles with its operands
 * swapped: exactly the negation. IEEE rounding is monotonic, so a computed
 * edge value has the sign of the exact value on the sheared points or is 0.
 *
 * The zero case (our one departure from the paper): the paper re-evaluates
 * a zero edge value in double precision to recover its exact sign. Double
 * is not allowed on grotto's hot path (embedded targets without a double
 * FPU), so instead a zero edge value counts as inside, whatever the sign of
 * the other two (the paper's double-sided test already does this for
 * values that stay zero in double). Rounding can then only turn an exact
 * "outside" into 0 = "inside", never an "inside" into "outside": a ray
 * through a shared edge or a shared vertex of a closed mesh hits at least
 * one of the triangles there (possibly two; the closest-hit loop takes the
 * lower index on the tie). The cost is that a ray within about one ulp of a
 * silhouette edge may count as a hit.
 *
 * Conventions: double-sided; hit iff the computed t = T / det lies in
 * [tmin, tmax] inclusive; det == 0 (a degenerate triangle, or one seen
 * exactly edge-on) is no hit; a zero, infinite or NaN direction, or a
 * non-finite origin, hits nothing. Self-intersection is not handled here:
 * callers that start a ray on a surface offset its origin or use tmin > 0.
 *
 * Determinism: only float +, -, *, / (the build uses -ffp-contract=off, so
 * no fused multiply-add), and every loop runs in index order, so a query
 * returns the same bits on every platform and thread count.
 */
#include "geom_int.h"

/* The per-ray setup and the per-triangle test live in geom_int.h, shared
 * with the BVH (bvh.c) so that both give the same bits. */

/* The vertices of a triangle permuted for kz = 0 (y, z, x), 1 (z, x, y) or
 * 2 (x, y, z). */
#define PERM0(p) (p).y, (p).z, (p).x
#define PERM1(p) (p).z, (p).x, (p).y
#define PERM2(p) (p).x, (p).y, (p).z

int gr_ray_triangle(const gr_ray *ray, gr_vec3 a, gr_vec3 b, gr_vec3 c, gr_hit *hit)
{
    gr__ray_setup rs;
    gr_real t = GR_R(0.0), u = GR_R(0.0), v = GR_R(0.0);
    int h;
    if (ray == NULL || !gr__setup_ray(ray, &rs)) {
        return 0;
    }
    if (rs.kz == 0) {
        h = gr__tri_test(&rs, PERM0(a), PERM0(b), PERM0(c), rs.tmax, &t, &u, &v);
    } else if (rs.kz == 1) {
        h = gr__tri_test(&rs, PERM1(a), PERM1(b), PERM1(c), rs.tmax, &t, &u, &v);
    } else {
        h = gr__tri_test(&rs, PERM2(a), PERM2(b), PERM2(c), rs.tmax, &t, &u, &v);
    }
    if (h && hit != NULL) {
        hit->t = t;
        hit->u = u;
        hit->v = v;
    }
    return h;
}

/* The exhaustive loops, one copy per permutation so that the inner loop
 * has no per-component branching. A triangle with an index >= n_verts is
 * skipped rather than read out of bounds (gr_mesh_validate reports it).
 * Closest hit: a later triangle at the same t does not replace an earlier
 * one, so ties go to the lower index. */
#define DEFINE_LOOPS(K, PERM)                                                                           \
    static int closest_##K(const gr__ray_setup *rs, const gr_mesh *m, gr_hit *hit)                      \
    {                                                                                                   \
        const gr_vec3 *vs = m->verts;                                                                   \
        const uint32_t *ix = m->idx;                                                                    \
        uint32_t i, n = m->n_tris, nv = m->n_verts, best_i = 0;                                         \
        gr_real best_t = rs->tmax, best_u = GR_R(0.0), best_v = GR_R(0.0);                              \
        int found = 0;                                                                                  \
        for (i = 0; i < n; i++, ix += 3) {                                                              \
            uint32_t i0 = ix[0], i1 = ix[1], i2 = ix[2];                                                \
            gr_real t, u, v;                                                                            \
            if (i0 >= nv || i1 >= nv || i2 >= nv) {                                                     \
                continue;                                                                               \
            }                                                                                           \
            if (gr__tri_test(rs, PERM(vs[i0]), PERM(vs[i1]), PERM(vs[i2]), best_t, &t, &u, &v)          \
                && (!found || t < best_t)) {                                                            \
                found = 1;                                                                              \
                best_t = t;                                                                             \
                best_u = u;                                                                             \
                best_v = v;                                                                             \
                best_i = i;                                                                             \
            }                                                                                           \
        }                                                                                               \
        if (found && hit != NULL) {                                                                     \
            hit->t = best_t;                                                                            \
            hit->u = best_u;                                                                            \
            hit->v = best_v;                                                                            \
            hit->prim = best_i;                                                                         \
        }                                                                                               \
        return found;                                                                                   \
    }                                                                                                   \
    static int anyhit_##K(const gr__ray_setup *rs, const gr_mesh *m)                                    \
    {                                                                                                   \
        const gr_vec3 *vs = m->verts;                                                                   \
        const uint32_t *ix = m->idx;                                                                    \
        uint32_t i, n = m->n_tris, nv = m->n_verts;                                                     \
        for (i = 0; i < n; i++, ix += 3) {                                                              \
            uint32_t i0 = ix[0], i1 = ix[1], i2 = ix[2];                                                \
            gr_real t, u, v;                                                                            \
            if (i0 >= nv || i1 >= nv || i2 >= nv) {                                                     \
                continue;                                                                               \
            }                                                                                           \
            if (gr__tri_test(rs, PERM(vs[i0]), PERM(vs[i1]), PERM(vs[i2]), rs->tmax, &t, &u, &v)) {     \
                return 1;                                                                               \
            }                                                                                           \
        }                                                                                               \
        return 0;                                                                                       \
    }

DEFINE_LOOPS(0, PERM0)
DEFINE_LOOPS(1, PERM1)
DEFINE_LOOPS(2, PERM2)

static int mesh_usable(const gr_mesh *mesh)
{
    return mesh != NULL && mesh->n_tris > 0 && mesh->verts != NULL && mesh->idx != NULL;
}

int gr_mesh_intersect(const gr_mesh *mesh, const gr_ray *ray, gr_hit *hit)
{
    gr__ray_setup rs;
    if (!mesh_usable(mesh) || ray == NULL || !gr__setup_ray(ray, &rs)) {
        return 0;
    }
    if (rs.kz == 0) {
        return closest_0(&rs, mesh, hit);
    }
    if (rs.kz == 1) {
        return closest_1(&rs, mesh, hit);
    }
    return closest_2(&rs, mesh, hit);
}

int gr_mesh_occluded(const gr_mesh *mesh, const gr_ray *ray)
{
    gr__ray_setup rs;
    if (!mesh_usable(mesh) || ray == NULL || !gr__setup_ray(ray, &rs)) {
        return 0;
    }
    if (rs.kz == 0) {
        return anyhit_0(&rs, mesh);
    }
    if (rs.kz == 1) {
        return anyhit_1(&rs, mesh);
    }
    return anyhit_2(&rs, mesh);
}

gr_status gr_mesh_validate(const gr_mesh *mesh, gr_error *err)
{
    uint32_t i;
    if (mesh == NULL) {
        return gr_error_set(err, GR_EINVAL, "mesh is NULL");
    }
    if (mesh->n_verts > 0 && mesh->verts == NULL) {
        return gr_error_set(err, GR_EINVAL, "mesh has %u vertices but no vertex array",
                            (unsigned)mesh->n_verts);
    }
    if (mesh->n_tris > 0 && mesh->idx == NULL) {
        return gr_error_set(err, GR_EINVAL, "mesh has %u triangles but no index array",
                            (unsigned)mesh->n_tris);
    }
    for (i = 0; i < mesh->n_verts; i++) {
        gr_vec3 p = mesh->verts[i];
        if (!gr__finite(p.x) || !gr__finite(p.y) || !gr__finite(p.z)) {
            return gr_error_set(err, GR_EINVAL, "vertex %u: coordinate is not finite", (unsigned)i);
        }
    }
    for (i = 0; i < mesh->n_tris; i++) {
        int k;
        for (k = 0; k < 3; k++) {
            uint32_t v = mesh->idx[(3 * (size_t)i) + (size_t)k];
            if (v >= mesh->n_verts) {
                return gr_error_set(err, GR_EINVAL,
                                    "triangle %u: vertex index %u out of range (mesh has %u vertices)",
                                    (unsigned)i, (unsigned)v, (unsigned)mesh->n_verts);
            }
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

void gr_mesh_vertex_normals(const gr_mesh *mesh, gr_vec3 *normals)
{
    uint32_t i, nv;
    if (mesh == NULL || normals == NULL) {
        return;
    }
    nv = mesh->n_verts;
    for (i = 0; i < nv; i++) {
        normals[i] = gr_v3(GR_R(0.0), GR_R(0.0), GR_R(0.0));
    }
    if (mesh->verts != NULL && mesh->idx != NULL) {
        for (i = 0; i < mesh->n_tris; i++) {
            const uint32_t *t = mesh->idx + (3 * (size_t)i);
            gr_vec3 a, b, c, n;
            if (t[0] >= nv || t[1] >= nv || t[2] >= nv) {
                continue;
            }
            a = mesh->verts[t[0]];
            b = mesh->verts[t[1]];
            c = mesh->verts[t[2]];
            /* The unnormalised cross product has length twice the area:
             * summing it is the area weighting. */
            n = gr_v3_cross(gr_v3_sub(b, a), gr_v3_sub(c, a));
            normals[t[0]] = gr_v3_add(normals[t[0]], n);
            normals[t[1]] = gr_v3_add(normals[t[1]], n);
            normals[t[2]] = gr_v3_add(normals[t[2]], n);
        }
    }
    for (i = 0; i < nv; i++) {
        gr_vec3 n = normals[i];
        gr_real m = gr_maxr(gr_absr(n.x), gr_maxr(gr_absr(n.y), gr_absr(n.z)));
        /* A vertex on no triangle, or whose triangles cancel, gets up;
         * so does one whose sum is not finite. Dividing by the largest
         * component first keeps the squared length from underflowing
         * (tiny triangles) or overflowing. */
        if (m > GR_R(0.0) && gr__finite(m)) {
            n = gr_v3_scale(n, GR_R(1.0) / m);
            normals[i] = gr_v3_scale(n, GR_R(1.0) / gr_sqrtf(gr_v3_dot(n, n)));
        } else {
            normals[i] = gr_v3(GR_R(0.0), GR_R(1.0), GR_R(0.0));
        }
    }
}
