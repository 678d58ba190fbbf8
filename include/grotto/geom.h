/*
 * grotto/geom.h - triangle meshes, rays, the exhaustive ray-triangle loop
 * (the test oracle for the BVH of a later issue), and the built-in cave.
 *
 * Memory: nothing here allocates. A gr_mesh points at arrays its creator
 * owns; the built-in cave is written into arrays the caller sized with
 * gr_cave_builtin_counts().
 * Threads: meshes are read-only during queries; queries may run
 * concurrently.
 */
#ifndef GROTTO_GEOM_H
#define GROTTO_GEOM_H

#include "grotto/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An indexed triangle mesh. Triangle i is (idx[3i], idx[3i+1], idx[3i+2]),
 * each index < n_verts. Winding does not matter: queries are double-sided. */
typedef struct gr_mesh {
    const gr_vec3 *verts;   /* m, n_verts of them */
    const uint32_t *idx;    /* 3 * n_tris vertex indices */
    uint32_t n_verts;
    uint32_t n_tris;
} gr_mesh;

typedef struct gr_ray {
    gr_vec3 org;        /* m */
    gr_vec3 dir;        /* need not be unit; t is in units of |dir| */
    gr_real tmin, tmax; /* the segment is [tmin, tmax] */
} gr_ray;

typedef struct gr_hit {
    gr_real t;     /* ray parameter of the closest hit */
    gr_real u, v;  /* barycentrics of vertices 1 and 2 of the triangle */
    uint32_t prim; /* triangle index in the mesh */
} gr_hit;

/* Watertight ray-triangle test (Woop, Benthin, Wald 2013, JCGT 2(1)):
 * double-sided; returns 1 and fills *hit when the ray meets the triangle
 * at t in [ray->tmin, ray->tmax]. A degenerate triangle, or a NaN or zero
 * direction, hits nothing. hit->prim is left alone. */
GR_API int gr_ray_triangle(const gr_ray *ray, gr_vec3 a, gr_vec3 b, gr_vec3 c,
                           gr_hit *hit);

/* Closest hit over every triangle (the exhaustive loop, O(n_tris)). On a
 * tie in t the lower triangle index wins. Returns 1 and fills *hit, or 0. */
GR_API int gr_mesh_intersect(const gr_mesh *mesh, const gr_ray *ray, gr_hit *hit);

/* Any hit in [tmin, tmax] (occlusion), exhaustive. Returns 1 or 0. */
GR_API int gr_mesh_occluded(const gr_mesh *mesh, const gr_ray *ray);

/* Checks indices < n_verts and finite vertices. GR_OK, or GR_EINVAL naming
 * the first bad triangle or vertex. */
GR_API gr_status gr_mesh_validate(const gr_mesh *mesh, gr_error *err);

/* Area-weighted vertex normals into normals[0 .. n_verts) (unit; a vertex
 * on no triangle gets (0, 1, 0)). Normals point to the side the triangles'
 * winding makes front (counter-clockwise); the built-in cave winds its
 * faces so that this is the inside of the cave. */
GR_API void gr_mesh_vertex_normals(const gr_mesh *mesh, gr_vec3 *normals);

/* ---- the built-in cave -------------------------------------------------- */

/* Sizes of the built-in Blue-Grotto-like cave (see gr_cave_builtin_build).
 * Depend on nothing else: the cave's shape is fixed. */
GR_API void gr_cave_builtin_counts(uint32_t *n_verts, uint32_t *n_tris);

/* Writes the built-in cave into verts[0 .. n_verts) and idx[0 .. 3 n_tris)
 * (sized by gr_cave_builtin_counts) and sets *mesh to point at them.
 * To scale, in metres, water at y = 0 (see docs/scene.md, "The built-in
 * scene"). Deterministic: the same bytes everywhere. Cannot fail. */
GR_API void gr_cave_builtin_build(gr_vec3 *verts, uint32_t *idx, gr_mesh *mesh);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_GEOM_H */
