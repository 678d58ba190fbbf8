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

/* ---- the BVH ------------------------------------------------------------ */

/* A bounding volume hierarchy over a mesh's triangles (geom/bvh.c):
 * binned surface-area-heuristic build, collapsed to compact 4-wide nodes
 * (at most 56 bytes per triangle with the defaults), triangle data copied
 * in, so the mesh may be freed after the build. It lives inside memory the
 * caller provides; nothing here allocates.
 * Queries give exactly the results of the exhaustive loops above (the same
 * ray-triangle arithmetic; on a tie in t the lower triangle index wins), so
 * the exhaustive loops serve as the test oracle.
 * Threads: a built BVH is read-only; queries may run concurrently. */
typedef struct gr_bvh gr_bvh;

typedef struct gr_bvh_config {
    int bins;          /* SAH bins per axis, 4..64; default 16 */
    /* 1..16; default 6. Not a strict maximum: a node of at most this many
     * triangles is always a leaf, but the SAH may keep a node of up to
     * twice as many as a leaf when that is cheaper than cutting it, so
     * leaves hold at most 2 * max_leaf_tris triangles (and, in a tree of
     * at least max_leaf_tris / 2 + 1 triangles, at least that many). */
    int max_leaf_tris;
} gr_bvh_config;

/* The documented defaults. */
GR_API gr_bvh_config gr_bvh_config_default(void);

/* Bytes for a BVH over n_tris triangles (*tree_bytes: the built tree and
 * its triangle data, kept while the BVH is used; *scratch_bytes: temporary
 * memory for the build only, free afterwards). Depends on n_tris and cfg
 * only, never on the geometry. cfg NULL: defaults. Returns GR_OK, or
 * GR_ERANGE when the sizes overflow size_t or n_tris exceeds 2^28. */
GR_API gr_status gr_bvh_build_size(uint32_t n_tris, const gr_bvh_config *cfg, size_t *tree_bytes,
                                   size_t *scratch_bytes, gr_error *err);

/* Builds the BVH of mesh into tree[0 .. tree_size), using
 * scratch[0 .. scratch_size) as temporary memory (both sized by
 * gr_bvh_build_size; tree must be aligned to 16 bytes, scratch to 8).
 * Deterministic: the same mesh and cfg give the same bytes on every
 * machine. An empty mesh gives a BVH that hits nothing. Returns GR_OK, or
 * GR_EINVAL (err says which) for a NULL or misaligned argument, a config
 * out of range, memory too short, or a mesh gr_mesh_validate rejects;
 * *out is NULL on failure. */
GR_API gr_status gr_bvh_build(const gr_mesh *mesh, const gr_bvh_config *cfg, void *tree,
                              size_t tree_size, void *scratch, size_t scratch_size, gr_bvh **out,
                              gr_error *err);

/* Closest hit, as gr_mesh_intersect: returns 1 and fills *hit, or 0. */
GR_API int gr_bvh_intersect(const gr_bvh *bvh, const gr_ray *ray, gr_hit *hit);

/* Any hit in [tmin, tmax], as gr_mesh_occluded: returns 1 or 0. */
GR_API int gr_bvh_occluded(const gr_bvh *bvh, const gr_ray *ray);

/* Batch any-hit for the precompute's shape of work: n rays, ray i from
 * orgs[i] along the one direction dir over [tmin, tmax[i]]; out[i] = 1 if
 * occluded, else 0. Same results as n calls of gr_bvh_occluded. */
GR_API void gr_bvh_occluded_dir(const gr_bvh *bvh, gr_vec3 dir, const gr_vec3 *orgs,
                                gr_real tmin, const gr_real *tmax, uint32_t n, uint8_t *out);

/* Batch any-hit for n rays from one origin org, ray i along dirs[i] over
 * [tmin, tmax]; out[i] as above. */
GR_API void gr_bvh_occluded_org(const gr_bvh *bvh, gr_vec3 org, const gr_vec3 *dirs,
                                gr_real tmin, gr_real tmax, uint32_t n, uint8_t *out);

/* Statistics for benchmarks and tests. */
typedef struct gr_bvh_stats {
    uint32_t n_nodes, n_leaves, n_tris, max_depth;
    size_t tree_bytes; /* as gr_bvh_build_size reported */
    double sah_cost;   /* SAH cost of the tree (traversal 1, triangle 1) */
} gr_bvh_stats;
GR_API void gr_bvh_get_stats(const gr_bvh *bvh, gr_bvh_stats *st);

/* ---- the built-in cave -------------------------------------------------- */

/* Sizes of the built-in Blue-Grotto-like cave (see gr_cave_builtin_build).
 * Depend on nothing else: the cave's shape is fixed. */
GR_API void gr_cave_builtin_counts(uint32_t *n_verts, uint32_t *n_tris);

/* Writes the built-in cave into verts[0 .. n_verts) and idx[0 .. 3 n_tris)
 * (sized by gr_cave_builtin_counts) and sets *mesh to point at them.
 * To scale, in metres, water at y = 0 (see docs/scene.md, "The built-in
 * scene"). Deterministic: the same bytes everywhere. Cannot fail. */
GR_API void gr_cave_builtin_build(gr_vec3 *verts, uint32_t *idx, gr_mesh *mesh);

/* Sizes of the rough-rock cave (see gr_cave_rough_build): about 130 k
 * triangles. Fixed, like the built-in cave's. */
GR_API void gr_cave_rough_counts(uint32_t *n_verts, uint32_t *n_tris);

/* Writes the rough-rock cave, a benchmark mesh "like a scanned grotto"
 * (geom/cave_rough.c, docs/bench.md): the built-in cave's layout (chamber
 * along -z, the entrance slab with its two openings, the cliff top), finely
 * tessellated and displaced by four octaves of value noise, into
 * verts[0 .. n_verts) and idx[0 .. 3 n_tris) (sized by
 * gr_cave_rough_counts), and sets *mesh to point at them (mesh may be
 * NULL). Closed except for the two openings. Deterministic: the same bytes
 * everywhere. Cannot fail. */
GR_API void gr_cave_rough_build(gr_vec3 *verts, uint32_t *idx, gr_mesh *mesh);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_GEOM_H */
