/*
 * bvh.c - binned-SAH BVH build, collapsed to a 4-wide tree, and its
 * stack-based traversal, with results identical to the exhaustive loops
 * of mesh.c.
 *
 * Build: a binary tree first (in scratch memory), top down with an
 * explicit stack. Each node's triangles are binned by centroid into
 * cfg->bins bins per axis, and the node is cut at the bin boundary where
 * the surface-area heuristic is lowest (Wald 2007, "On fast construction
 * of SAH-based bounding volume hierarchies"; MacDonald and Booth 1990 for
 * the SAH). Cost constants: traversal C_T = 1, triangle C_I = 1, so a cut
 * pays when A_L n_L + A_R n_R + A < A n (half areas). O(n log n): every
 * level of the tree touches each triangle a constant number of times (a
 * bounds pass, a binning pass, a partition pass). Then the binary tree is
 * collapsed into 4-wide nodes (see collapse), in O(n): top down, each
 * node opening the biggest inner boxes below it until it has 4 children
 * (greedy_items; about 8% faster queries than the bottom-up collapse);
 * should that need more nodes than gr_bvh_build_size reserved (possible
 * in principle, e.g. a complete tree of minimal leaves; test_bvh builds
 * one), bottom up instead, which always fits.
 *
 * Tunables and invariants:
 *  - A node with at most cfg->max_leaf_tris (M) triangles is a leaf.
 *  - Every cut leaves at least K = M / 2 + 1 triangles on each side, so
 *    every leaf of a tree of n >= K triangles holds at least K, the
 *    binary tree has at most L = floor(n / K) leaves, and gr_bvh_build_size
 *    can reserve the nodes without seeing the geometry. A node of n < 2K
 *    (too few to cut that way) is a leaf of at most M + 1 triangles.
 *  - A larger node becomes a leaf only when the SAH says so and it holds
 *    at most 2M triangles (SAH_LEAF_CAP). So a leaf holds at most 2M
 *    triangles (geom.h says so of max_leaf_tris).
 *  - When no bin boundary gives K on both sides (clustered or equal
 *    centroids), or below depth SAH_DEPTH, the node is cut at the object
 *    median along the widest centroid axis (a stable sort by centroid,
 *    then by triangle index). Each median halves the node, so the depth
 *    is at most SAH_DEPTH + 28 < MAX_DEPTH = 64 for n <= 2^28, and the
 *    build never recurses. The 4-wide tree is no deeper.
 *  - The bottom-up collapse gives every 4-wide node but the root at
 *    least 3 children, so there are at most L / 2 of them: what
 *    gr_bvh_build_size reserves.
 *
 * Layout (all in the caller's tree memory, 16-byte aligned):
 *   [gr_bvh header, 64 bytes][4-wide nodes, 128 bytes each, depth first
 *   from the root, node 0: per child its box (the 4 children's boxes as
 *   structure of arrays, so the box test is one 4-lane loop that gcc and
 *   clang vectorise) and its reference (inner node index, or a leaf's
 *   first triangle), and per ray octant the order of the children along
 *   the octant's diagonal (set_order)][triangles, 40 bytes each, in leaf
 *   order: the nine vertex coordinates as in the mesh and the original
 *   triangle index, whose top bit marks a leaf's last triangle, so a leaf
 *   needs no count].
 *   With the default M = 6 (K = 4) that is at most
 *   64 + 128 n / 8 + 15 + 40 n bytes, 56 bytes per triangle (the 112-byte
 *   nodes without orders and M = 4 took 58.7; the binary layout before
 *   them 61.4). M = 6 rather than 4: about 5% faster queries on both
 *   caves, as the SIMD leaf test takes 4 triangles a pass (docs/bench.md).
 *
 * Traversal: one loop per dominant axis of the ray (bvh_trav.h, included
 * three times), so the triangle test's vertex loads have fixed offsets. At
 * an inner node the four child boxes are tested at once (box4). Both
 * queries take the hit children in the node's stored order for the ray's
 * octant (no per-ray sort): closest hit near to far, visiting the nearest
 * next and pushing the others on a fixed stack with their entry
 * distances, and popping only boxes that start no later than the best hit
 * so far; any hit far to near, or in slot order on a segment that ends
 * inside the scene box (bvh_trav.h says why; each order has its own copy
 * of the loop), stopping at the first hit. With GR_SIMD the per-ray setup
 * is vector code, the same loops test the boxes with SSE and up to four
 * triangles of a leaf in one pass, and the closest hit prefetches the
 * children it pushes (bvh_simd.h); the visiting order, and so every
 * result, is the portable loops'.
 * Why 4-wide: the traversal's cost is its chain of dependent,
 * unpredictable steps (load a node, test, branch on which
 * child), not its arithmetic; a 4-wide tree has half the depth of the
 * binary one, and its four box tests are independent work for the vector
 * unit. (Measured on the built-in and the rough cave, single rays: about
 * 1.2x the binary tree with child boxes in the parent, which was itself
 * barely faster than the first 32-byte-node layout.)
 * Triangles are tested with gr__tri_test (geom_int.h), the same
 * arithmetic as the exhaustive loops, so the BVH gives exactly their t,
 * u, v and triangle provided the box test never culls a box holding a
 * triangle the triangle test would hit. The box test is made conservative
 * for that (see box4): gr__tri_test accepts a hit only when its point
 * lies in the triangle's box grown by 2^-18 of the vertices' distance
 * from the origin (which also rejects the far-off false hits that
 * rounding gives nearly degenerate triangles), and every node box is
 * grown by 2^-16 of the origin's distance to the scene (plus |o|, so
 * o +- margin is not lost to rounding): a 4x safety factor over that, and
 * far above the few ulps of rounding in the slab test, while still only
 * about 15 um per metre of scene, which costs no measurable culling.
 * Ties in t go to the lower original triangle index whatever the visiting
 * order: a candidate at the best t replaces it when its index is lower,
 * and a box is culled only when it starts strictly beyond the best t.
 * The batch calls share the per-direction (or per-origin) setup.
 *
 * Determinism: the build uses float +, -, *, / and comparisons only, in a
 * fixed order; equal SAH costs go to the lower axis, then the lower bin
 * (strict '<' in the sweep); partitions are stable; nothing depends on
 * threads. Every byte of the tree memory up to tree_bytes is written
 * (padding and unused node memory are zeroed; unused child slots hold the
 * empty box and CHILD_NONE), so the same mesh and cfg
 * give the same bytes on every machine.
 */
#include "geom_int.h"

/* GR_SIMD=1 (make SIMD=1): the traversal loops test boxes and up to four
 * triangles at a time with SSE intrinsics (bvh_simd.h), with the same
 * results; 0, the default and the always-tested baseline, the portable
 * C99 loops. */
#ifndef GR_SIMD
#define GR_SIMD 0
#endif

#define BVH_MAGIC 0x48565267u /* "gRVH" */
#define HEADER_BYTES 64u
#define MAX_DEPTH 64     /* the build's trees stay below this depth */
#define SAH_DEPTH 32     /* below this depth every cut is an object median */
#define MAX_TRIS (1u << 28)
#define NO_NODE 0xffffffffu

/* The binary node of the build (in scratch memory only): its box and,
 * for an inner node, the right child (the left one is this + 1). */
typedef struct bnode {
    gr_real b[6];   /* box: lo x, y, z, then hi x, y, z (m) */
    uint32_t first; /* leaf: first triangle; inner: right child (left = this + 1) */
    uint32_t count; /* leaf: triangles (> 0); inner: 0 */
} bnode;
GR_STATIC_ASSERT(sizeof(bnode) == 32, bvh_bnode_is_32_bytes);

/* The node of the tree: four children (a 4-wide BVH, collapsed from the
 * binary one), their boxes side by side in structure-of-arrays order so
 * that the box test of a traversal step is one loop over 4 lanes, which
 * compilers vectorise: coordinate of axis a, side s (0 lo, 1 hi), child c
 * at b[8 a + 4 s + c]. child[c]: an inner child's node index, or
 * CHILD_LEAF | its first triangle (the leaf's last triangle carries
 * TRI_LAST), or CHILD_NONE for an unused slot. An unused slot's box is
 * empty (lo FLT_MAX, hi -FLT_MAX), which no ray enters; should rounding at
 * the limits of the float range (an origin at +-FLT_MAX, a NaN slab value
 * ignored) ever let one in, CHILD_NONE is the first leaf, and testing
 * more triangles than needed never changes a result. */
typedef struct node {
    gr_real b[24];
    uint32_t child[4];
    uint8_t order[8]; /* per ray octant: the slots near to far, 2 bits each */
    uint32_t spare[2];
} node;
GR_STATIC_ASSERT(sizeof(node) == 128, bvh_node_is_128_bytes);

#define CHILD_LEAF 0x80000000u
#define CHILD_NONE (CHILD_LEAF | 0u)
#define TRI_LAST 0x80000000u /* in tri.prim: the last triangle of its leaf */

/* A triangle as stored in the tree: the exact vertex floats (the test must
 * see the same bits as the exhaustive loop) and its index in the mesh. */
typedef struct tri {
    gr_real v[9];  /* a.x a.y a.z b.x b.y b.z c.x c.y c.z */
    uint32_t prim; /* triangle index in the mesh, | TRI_LAST on a leaf's last */
} tri;
GR_STATIC_ASSERT(sizeof(tri) == 40, bvh_tri_is_40_bytes);

/* The header at the start of the tree memory. Offsets, not pointers, so
 * the bytes do not depend on where the memory is. */
struct gr_bvh {
    uint32_t magic;
    uint32_t n_tris;
    uint32_t n_nodes;   /* used; 0 for an empty mesh */
    uint32_t n_leaves;
    uint32_t max_depth; /* of the deepest leaf; the root is depth 0 */
    uint32_t bins, max_leaf_tris;
    uint32_t tri_offset; /* bytes from the header to the triangles, / 16 */
    uint64_t tree_bytes;
    gr_real root_lo[3], root_hi[3]; /* the scene box, copied for the setup */
};
GR_STATIC_ASSERT(sizeof(struct gr_bvh) == HEADER_BYTES, bvh_header_is_64_bytes);

static const node *bvh_nodes(const gr_bvh *b)
{
    return (const node *)(const void *)((const unsigned char *)b + HEADER_BYTES);
}

static const tri *bvh_tris(const gr_bvh *b)
{
    return (const tri *)(const void *)((const unsigned char *)b + (16u * (size_t)b->tri_offset));
}

/* ---- configuration and sizes ------------------------------------------- */

gr_bvh_config gr_bvh_config_default(void)
{
    gr_bvh_config c;
    c.bins = 16;
    c.max_leaf_tris = 6;
    return c;
}

static gr_status check_config(const gr_bvh_config *cfg, gr_error *err)
{
    if (cfg->bins < 4 || cfg->bins > 64) {
        return gr_error_set(err, GR_EINVAL, "bvh config: bins %d outside 4..64", cfg->bins);
    }
    if (cfg->max_leaf_tris < 1 || cfg->max_leaf_tris > 16) {
        return gr_error_set(err, GR_EINVAL, "bvh config: max_leaf_tris %d outside 1..16",
                            cfg->max_leaf_tris);
    }
    return GR_OK;
}

/* The fewest triangles a cut leaves on either side (see the file comment). */
static uint32_t min_side(const gr_bvh_config *cfg) { return (uint32_t)cfg->max_leaf_tris / 2u + 1u; }

/* The most nodes a binary tree over n triangles can have. */
static uint32_t max_nodes(uint32_t n, const gr_bvh_config *cfg)
{
    uint32_t l;
    if (n == 0) {
        return 0;
    }
    l = n / min_side(cfg);
    return (l < 1u) ? 1u : ((2u * l) - 1u);
}

/* The most 4-wide nodes: every node but the root has at least 3 children
 * (see collapse), so N - 1 + L >= 3 (N - 1) + 2, N <= L / 2. */
static uint32_t max_inner(uint32_t n, const gr_bvh_config *cfg)
{
    return (max_nodes(n, cfg) + 1u) / 4u;
}

/* Per binary node, for the collapse: the items (binary nodes, each a leaf
 * or the root of a 4-wide node) its subtree hangs from, and its 4-wide
 * node index once it is one. */
typedef struct citems {
    uint32_t item[4];
    uint32_t n;     /* 1 .. 4 */
    uint32_t wide;  /* NO_NODE, or its index in the tree */
} citems;

/* Build scratch: per triangle its box and centroid, and two index arrays;
 * then the bins; then the binary tree (bnode) and, per binary node, its
 * index in the tree (the inner ones). */
typedef struct prim_info {
    gr_real lo[3], hi[3], c[3];
} prim_info;

typedef struct bin {
    gr_real lo[3], hi[3];
    uint32_t n;
} bin;

/* Per axis and bin: the box and count of everything right of the bin. */
typedef struct suffix {
    gr_real area;
    uint32_t n;
} suffix;

static size_t bins_bytes(int bins)
{
    return (3u * (size_t)bins * sizeof(bin)) + ((size_t)bins * sizeof(suffix));
}

gr_status gr_bvh_build_size(uint32_t n_tris, const gr_bvh_config *cfg, size_t *tree_bytes,
                            size_t *scratch_bytes, gr_error *err)
{
    gr_bvh_config c = (cfg != NULL) ? *cfg : gr_bvh_config_default();
    gr_status s;
    size_t nodes, inner, per_tri_tree, per_tri_scratch, per_node_scratch;
    if (tree_bytes != NULL) {
        *tree_bytes = 0;
    }
    if (scratch_bytes != NULL) {
        *scratch_bytes = 0;
    }
    s = check_config(&c, err);
    if (s != GR_OK) {
        return s;
    }
    if (n_tris > MAX_TRIS) {
        return gr_error_set(err, GR_ERANGE, "bvh: %u triangles, more than 2^28", (unsigned)n_tris);
    }
    nodes = max_nodes(n_tris, &c);
    inner = max_inner(n_tris, &c);
    per_tri_tree = sizeof(tri);
    per_tri_scratch = sizeof(prim_info) + (2u * sizeof(uint32_t));
    per_node_scratch = sizeof(bnode) + sizeof(citems);
    /* Overflow checks (only a 32-bit size_t can fail them; nodes < 2 n). */
    if (inner > (SIZE_MAX - HEADER_BYTES - 16u) / sizeof(node) / 2u
        || n_tris > (SIZE_MAX / 2u) / (per_tri_scratch + (2u * per_node_scratch))) {
        return gr_error_set(err, GR_ERANGE, "bvh: sizes for %u triangles overflow size_t",
                            (unsigned)n_tris);
    }
    {
        size_t t = HEADER_BYTES + (inner * sizeof(node));
        t = (t + 15u) & ~(size_t)15u;
        if ((size_t)n_tris > (SIZE_MAX - t) / per_tri_tree) {
            return gr_error_set(err, GR_ERANGE, "bvh: sizes for %u triangles overflow size_t",
                                (unsigned)n_tris);
        }
        t += (size_t)n_tris * per_tri_tree;
        if (tree_bytes != NULL) {
            *tree_bytes = t;
        }
        if (scratch_bytes != NULL) {
            *scratch_bytes = ((size_t)n_tris * per_tri_scratch) + bins_bytes(c.bins)
                             + (nodes * per_node_scratch) + 8u;
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

/* ---- build ----------------------------------------------------------------- */

static GR_INLINE gr_real half_area(const gr_real *lo, const gr_real *hi)
{
    gr_real dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return (dx * dy) + (dy * dz) + (dz * dx);
}

/* The bin of centroid coordinate c on an axis with lowest centroid cmin and
 * bins / extent scale. The same expression decides binning and partition,
 * so they agree exactly; a NaN or huge value lands in the last bin. */
static GR_INLINE int bin_of(gr_real c, gr_real cmin, gr_real scale, int n_bins)
{
    gr_real f = (c - cmin) * scale;
    return (f < (gr_real)n_bins) ? (int)f : (n_bins - 1);
}

typedef struct task {
    uint32_t begin, end; /* range of the index array */
    uint32_t parent;     /* NO_NODE for the root */
    uint32_t depth;
    int is_right;
} task;

typedef struct builder {
    const prim_info *pi;
    uint32_t *idx, *tmp;
    bin *bins;       /* 3 * n_bins */
    suffix *suf;     /* n_bins */
    bnode *nodes;
    int n_bins;
    uint32_t k, m, leaf_cap;
    uint32_t n_nodes, n_leaves, max_depth;
} builder;

/* Is triangle a before b along axis (centroid, then index)? */
static GR_INLINE int before(const prim_info *pi, int axis, uint32_t a, uint32_t b)
{
    gr_real ca = pi[a].c[axis], cb = pi[b].c[axis];
    return ca < cb || (ca == cb && a < b);
}

/* Sorts idx[0 .. n) by (centroid along axis, index): bottom-up merge
 * sort through tmp (stable, O(n log n), no recursion). */
static void sort_range(const prim_info *pi, int axis, uint32_t *idx, uint32_t *tmp, uint32_t n)
{
    uint32_t w, i;
    uint32_t *src = idx, *dst = tmp;
    for (w = 1; w < n; w *= 2u) {
        for (i = 0; i < n; i += 2u * w) {
            uint32_t lo = i, mid = (i + w < n) ? i + w : n;
            uint32_t hi = (mid + w < n) ? mid + w : n;
            uint32_t a = lo, b = mid, o = lo;
            while (a < mid && b < hi) {
                dst[o++] = before(pi, axis, src[b], src[a]) ? src[b++] : src[a++];
            }
            while (a < mid) {
                dst[o++] = src[a++];
            }
            while (b < hi) {
                dst[o++] = src[b++];
            }
        }
        {
            uint32_t *s = src;
            src = dst;
            dst = s;
        }
    }
    if (src != idx) {
        for (i = 0; i < n; i++) {
            idx[i] = src[i];
        }
    }
}

/* Chooses the cut of idx[begin .. end). Returns the number of triangles
 * that go left (they are moved to the front, stably), or 0 for a leaf. */
static uint32_t split_node(builder *bd, const task *tk, const gr_real *lo, const gr_real *hi,
                           const gr_real *clo, const gr_real *chi)
{
    const prim_info *pi = bd->pi;
    uint32_t *idx = bd->idx + tk->begin;
    uint32_t n = tk->end - tk->begin, i;
    int axis, b, nb = bd->n_bins, best_axis = -1, best_bin = 0, wide = 0;
    gr_real best_cost = GR_R(0.0), scale[3], wide_ext = GR_R(-1.0);

    if (n <= bd->m || n < 2u * bd->k) {
        return 0;
    }
    for (axis = 0; axis < 3; axis++) {
        gr_real ext = chi[axis] - clo[axis];
        scale[axis] = (ext > GR_R(0.0)) ? ((gr_real)nb / ext) : GR_R(0.0);
        if (ext > wide_ext) {
            wide_ext = ext;
            wide = axis;
        }
    }
    if (tk->depth < SAH_DEPTH && wide_ext > GR_R(0.0)) {
        bin *bins = bd->bins;
        suffix *suf = bd->suf;
        for (b = 0; b < 3 * nb; b++) {
            int c;
            for (c = 0; c < 3; c++) {
                bins[b].lo[c] = FLT_MAX;
                bins[b].hi[c] = -FLT_MAX;
            }
            bins[b].n = 0;
        }
        for (i = 0; i < n; i++) {
            const prim_info *p = &pi[idx[i]];
            for (axis = 0; axis < 3; axis++) {
                bin *bb;
                int c;
                if (scale[axis] == GR_R(0.0)) {
                    continue;
                }
                bb = &bins[(axis * nb) + bin_of(p->c[axis], clo[axis], scale[axis], nb)];
                bb->n++;
                for (c = 0; c < 3; c++) {
                    bb->lo[c] = gr_minr(bb->lo[c], p->lo[c]);
                    bb->hi[c] = gr_maxr(bb->hi[c], p->hi[c]);
                }
            }
        }
        for (axis = 0; axis < 3; axis++) {
            const bin *ab = bins + (axis * nb);
            gr_real slo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, shi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
            gr_real llo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, lhi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
            uint32_t sn = 0, ln = 0;
            int c;
            if (scale[axis] == GR_R(0.0)) {
                continue;
            }
            /* suf[b]: everything in bins b .. nb - 1. */
            for (b = nb - 1; b > 0; b--) {
                for (c = 0; c < 3; c++) {
                    slo[c] = gr_minr(slo[c], ab[b].lo[c]);
                    shi[c] = gr_maxr(shi[c], ab[b].hi[c]);
                }
                sn += ab[b].n;
                suf[b].n = sn;
                suf[b].area = (sn > 0) ? half_area(slo, shi) : GR_R(0.0);
            }
            /* Cut after bin b. Strict '<' keeps the lowest axis, then the
             * lowest bin, on equal costs. */
            for (b = 0; b < nb - 1; b++) {
                gr_real cost;
                for (c = 0; c < 3; c++) {
                    llo[c] = gr_minr(llo[c], ab[b].lo[c]);
                    lhi[c] = gr_maxr(lhi[c], ab[b].hi[c]);
                }
                ln += ab[b].n;
                if (ln < bd->k || suf[b + 1].n < bd->k) {
                    continue;
                }
                cost = (half_area(llo, lhi) * (gr_real)ln)
                       + (suf[b + 1].area * (gr_real)suf[b + 1].n);
                if (best_axis < 0 || cost < best_cost) {
                    best_axis = axis;
                    best_bin = b;
                    best_cost = cost;
                }
            }
        }
    }
    if (best_axis >= 0) {
        gr_real a = half_area(lo, hi);
        uint32_t nl = 0, nr = 0;
        /* Leaf cost A n against cut cost A C_T + A_L n_L + A_R n_R. */
        if (n <= bd->leaf_cap && a * (gr_real)n <= a + best_cost) {
            return 0;
        }
        for (i = 0; i < n; i++) {
            uint32_t t = idx[i];
            if (bin_of(pi[t].c[best_axis], clo[best_axis], scale[best_axis], nb) <= best_bin) {
                idx[nl++] = t;
            } else {
                bd->tmp[nr++] = t;
            }
        }
        for (i = 0; i < nr; i++) {
            idx[nl + i] = bd->tmp[i];
        }
        return nl;
    }
    /* The object median along the widest centroid axis (all centroids
     * equal: the current order, which is deterministic too). */
    if (wide_ext > GR_R(0.0)) {
        sort_range(pi, wide, idx, bd->tmp, n);
    }
    return n / 2u;
}

/* Builds the nodes of idx[0 .. n) with an explicit stack; returns the node
 * count. */
static void build_nodes(builder *bd, uint32_t n)
{
    task stack[MAX_DEPTH + 2];
    int sp = 0;
    stack[0].begin = 0;
    stack[0].end = n;
    stack[0].parent = NO_NODE;
    stack[0].depth = 0;
    stack[0].is_right = 0;
    sp = 1;
    while (sp > 0) {
        task tk = stack[--sp];
        gr_real lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
        gr_real clo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, chi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
        uint32_t i, id = bd->n_nodes++, nl;
        bnode *nd = &bd->nodes[id];
        int c;
        for (i = tk.begin; i < tk.end; i++) {
            const prim_info *p = &bd->pi[bd->idx[i]];
            for (c = 0; c < 3; c++) {
                lo[c] = gr_minr(lo[c], p->lo[c]);
                hi[c] = gr_maxr(hi[c], p->hi[c]);
                clo[c] = gr_minr(clo[c], p->c[c]);
                chi[c] = gr_maxr(chi[c], p->c[c]);
            }
        }
        for (c = 0; c < 3; c++) {
            nd->b[c] = lo[c];
            nd->b[3 + c] = hi[c];
        }
        if (tk.is_right) {
            bd->nodes[tk.parent].first = id;
        }
        nl = split_node(bd, &tk, lo, hi, clo, chi);
        if (nl == 0) {
            nd->first = tk.begin;
            nd->count = tk.end - tk.begin;
            bd->n_leaves++;
            if (tk.depth > bd->max_depth) {
                bd->max_depth = tk.depth;
            }
            continue;
        }
        if (sp + 2 > MAX_DEPTH + 2) {
            /* NEVER: the depth bound keeps sp <= MAX_DEPTH (see the file
             * comment); a leaf keeps the tree valid if it were broken. */
            nd->first = tk.begin;
            nd->count = tk.end - tk.begin;
            bd->n_leaves++;
            continue;
        }
        nd->first = 0; /* patched when the right child is made */
        nd->count = 0;
        /* Right first, so the left child is made next (id + 1). */
        stack[sp].begin = tk.begin + nl;
        stack[sp].end = tk.end;
        stack[sp].parent = id;
        stack[sp].depth = tk.depth + 1u;
        stack[sp].is_right = 1;
        sp++;
        stack[sp].begin = tk.begin;
        stack[sp].end = tk.begin + nl;
        stack[sp].parent = id;
        stack[sp].depth = tk.depth + 1u;
        stack[sp].is_right = 0;
        sp++;
    }
}

/* The children of a 4-wide node at binary inner node r, top down (the
 * SAH view: open the biggest boxes first): start from r's two children
 * and, while there are fewer than 4, replace the inner one of largest
 * area by its two children (equal areas: the first in slot order). */
static void greedy_items(const builder *bd, uint32_t r, citems *g)
{
    g->item[0] = r + 1u;
    g->item[1] = bd->nodes[r].first;
    g->n = 2;
    g->wide = NO_NODE;
    while (g->n < 4u) {
        uint32_t k, best = 4u;
        gr_real best_a = GR_R(0.0);
        for (k = 0; k < g->n; k++) {
            const bnode *bn = &bd->nodes[g->item[k]];
            gr_real a;
            if (bn->count != 0) {
                continue;
            }
            a = half_area(bn->b, bn->b + 3);
            if (best == 4u || a > best_a) {
                best = k;
                best_a = a;
            }
        }
        if (best == 4u) {
            break; /* all leaves */
        }
        {
            uint32_t x = g->item[best];
            g->item[best] = x + 1u;
            g->item[g->n++] = bd->nodes[x].first;
        }
    }
}

/* The visiting order of a node's children for each of the 8 ray
 * octants (bit a of the octant: the direction's component a is negative):
 * the n used slots by the projection of their box centres on the
 * octant's diagonal (+-1, +-1, +-1), smallest first (equal: lower slot
 * first), then the unused slots. Packed 2 bits a slot, first in the low
 * bits. The closest hit visits hit children in this order, near to far
 * without sorting them by their entry distances per ray; any-hit on a ray
 * that leaves the scene box visits them in the reverse order. */
static void set_order(node *nd, uint32_t n)
{
    int oct;
    for (oct = 0; oct < 8; oct++) {
        gr_real key[4];
        int slot[4], k, j, code = 0;
        for (k = 0; k < 4; k++) {
            gr_real c = GR_R(0.0);
            int ax;
            for (ax = 0; ax < 3; ax++) {
                gr_real m = nd->b[(8 * ax) + k] + nd->b[(8 * ax) + 4 + k];
                c = ((oct >> ax) & 1) ? (c - m) : (c + m);
            }
            key[k] = c;
            slot[k] = k;
        }
        /* Insertion sort of the used slots (stable). */
        for (k = 1; k < (int)n; k++) {
            gr_real x = key[k];
            int sx = slot[k];
            for (j = k; j > 0 && key[j - 1] > x; j--) {
                key[j] = key[j - 1];
                slot[j] = slot[j - 1];
            }
            key[j] = x;
            slot[j] = sx;
        }
        for (k = 0; k < 4; k++) {
            code |= slot[k] << (2 * k);
        }
        nd->order[oct] = (uint8_t)code;
    }
}

/* Collapses the binary tree bd->nodes[0 .. bd->n_nodes) (at least one
 * inner node) into 4-wide nodes out[], using ci (one per binary node).
 * greedy: each node's children from greedy_items; returns 0 if that
 * needs more than cap nodes (out is then partly written). Otherwise
 * bottom up (children before parents: reverse depth-first order), each
 * binary node gets the list of items below it: a leaf is its own item;
 * an inner node joins its children's lists while they fit in 4, and
 * otherwise wraps the larger list (and the other too, if still more than
 * 4) into a 4-wide node, which becomes one item. A wrapped list has at
 * least 3 items (it is the larger of two that sum past 4), which bounds
 * the node count (max_inner). The root's list is the root node. Then the
 * wide nodes are numbered depth first from the root, so a traversal runs
 * forward through memory. Returns the number of wide nodes (never 0). */
static uint32_t collapse(const builder *bd, node *out, citems *ci, uint32_t cap, int greedy)
{
    uint32_t i, n_wide = 0, stack[MAX_DEPTH * 3 + 4];
    int sp = 0;
    for (i = bd->n_nodes; i-- > 0 && !greedy;) {
        const bnode *bn = &bd->nodes[i];
        citems *c = &ci[i];
        c->wide = NO_NODE;
        if (bn->count != 0) {
            c->item[0] = i;
            c->n = 1;
        } else {
            citems *a = &ci[i + 1u], *b = &ci[bn->first];
            uint32_t ia = i + 1u, ib = bn->first, k;
            uint32_t na = a->n, nb = b->n;
            int wrap_a = 0, wrap_b = 0;
            if (na + nb > 4u) {
                if (na >= nb) {
                    wrap_a = 1;
                    wrap_b = (1u + nb > 4u);
                } else {
                    wrap_b = 1;
                    wrap_a = (na + 1u > 4u);
                }
            }
            c->n = 0;
            if (wrap_a) {
                a->wide = 0; /* numbered below */
                c->item[c->n++] = ia;
            } else {
                for (k = 0; k < na; k++) {
                    c->item[c->n++] = a->item[k];
                }
            }
            if (wrap_b) {
                b->wide = 0;
                c->item[c->n++] = ib;
            } else {
                for (k = 0; k < nb; k++) {
                    c->item[c->n++] = b->item[k];
                }
            }
        }
    }
    /* Number and write the wide nodes, depth first from the root. */
    ci[0].wide = n_wide++;
    stack[sp++] = 0;
    while (sp > 0) {
        uint32_t bi = stack[--sp], k;
        citems g;
        const citems *c = &ci[bi];
        node *nd = &out[c->wide];
        int slot;
        if (greedy) {
            greedy_items(bd, bi, &g);
            c = &g;
        }
        for (slot = 0; slot < 4; slot++) {
            int ax;
            for (ax = 0; ax < 3; ax++) {
                nd->b[(8 * ax) + slot] = FLT_MAX;
                nd->b[(8 * ax) + 4 + slot] = -FLT_MAX;
            }
            nd->child[slot] = CHILD_NONE;
        }
        for (k = 0; k < c->n; k++) {
            uint32_t it = c->item[k];
            const bnode *bn = &bd->nodes[it];
            int ax;
            for (ax = 0; ax < 3; ax++) {
                nd->b[(8 * ax) + k] = bn->b[ax];
                nd->b[(8 * ax) + 4 + k] = bn->b[3 + ax];
            }
            if (bn->count != 0) {
                nd->child[k] = CHILD_LEAF | bn->first;
            } else {
                if (n_wide >= cap) {
                    return 0; /* greedy only: more nodes than reserved */
                }
                ci[it].wide = n_wide++;
                nd->child[k] = ci[it].wide;
            }
        }
        set_order(nd, c->n);
        /* Push the inner children last to first, so the first is written
         * next (depth first, children in slot order). */
        for (k = c->n; k-- > 0;) {
            uint32_t it = c->item[k];
            if (bd->nodes[it].count == 0) {
                stack[sp++] = it;
            }
        }
    }
    return n_wide;
}

gr_status gr_bvh_build(const gr_mesh *mesh, const gr_bvh_config *cfg, void *tree,
                       size_t tree_size, void *scratch, size_t scratch_size, gr_bvh **out,
                       gr_error *err)
{
    gr_bvh_config c = (cfg != NULL) ? *cfg : gr_bvh_config_default();
    size_t need_tree = 0, need_scratch = 0, i, inner_cap;
    gr_status s;
    gr_bvh *h;
    builder bd;
    uint32_t n, t;
    unsigned char *base = (unsigned char *)tree, *sb = (unsigned char *)scratch;

    if (out != NULL) {
        *out = NULL;
    }
    if (out == NULL || mesh == NULL || tree == NULL || scratch == NULL) {
        return gr_error_set(err, GR_EINVAL, "bvh build: NULL %s",
                            (out == NULL) ? "out" : (mesh == NULL) ? "mesh"
                                                  : (tree == NULL) ? "tree memory"
                                                                   : "scratch memory");
    }
    if (((uintptr_t)tree % 16u) != 0 || ((uintptr_t)scratch % 8u) != 0) {
        return gr_error_set(err, GR_EINVAL, "bvh build: %s memory is misaligned",
                            ((uintptr_t)tree % 16u) != 0 ? "tree (needs 16 bytes)"
                                                          : "scratch (needs 8 bytes)");
    }
    s = check_config(&c, err);
    if (s != GR_OK) {
        return s;
    }
    s = gr_mesh_validate(mesh, err);
    if (s != GR_OK) {
        return s;
    }
    n = mesh->n_tris;
    s = gr_bvh_build_size(n, &c, &need_tree, &need_scratch, err);
    if (s != GR_OK) {
        return gr_error_set(err, GR_EINVAL, "bvh build: %u triangles are too many", (unsigned)n);
    }
    if (tree_size < need_tree || scratch_size < need_scratch) {
        return gr_error_set(err, GR_EINVAL, "bvh build: %s memory too short (%zu bytes, need %zu)",
                            (tree_size < need_tree) ? "tree" : "scratch",
                            (tree_size < need_tree) ? tree_size : scratch_size,
                            (tree_size < need_tree) ? need_tree : need_scratch);
    }
    for (i = 0; i < need_tree; i++) {
        base[i] = 0; /* every byte defined: determinism of the bytes */
    }
    inner_cap = max_inner(n, &c);
    h = (gr_bvh *)tree;
    h->magic = BVH_MAGIC;
    h->n_tris = n;
    h->bins = (uint32_t)c.bins;
    h->max_leaf_tris = (uint32_t)c.max_leaf_tris;
    h->tri_offset = (uint32_t)(((HEADER_BYTES + (inner_cap * sizeof(node))) + 15u) / 16u);
    h->tree_bytes = (uint64_t)need_tree;

    if (n > 0) {
        prim_info *pi = (prim_info *)(void *)sb;
        tri *tris;
        bd.pi = pi;
        bd.idx = (uint32_t *)(void *)(sb + ((size_t)n * sizeof(prim_info)));
        bd.tmp = bd.idx + n;
        bd.bins = (bin *)(void *)(sb + ((size_t)n * (sizeof(prim_info) + 8u)));
        bd.suf = (suffix *)(void *)(bd.bins + (3 * c.bins));
        bd.nodes = (bnode *)(void *)((unsigned char *)bd.suf + ((size_t)c.bins * sizeof(suffix)));
        bd.n_bins = c.bins;
        bd.k = min_side(&c);
        bd.m = (uint32_t)c.max_leaf_tris;
        bd.leaf_cap = 2u * (uint32_t)c.max_leaf_tris;
        bd.n_nodes = 0;
        bd.n_leaves = 0;
        bd.max_depth = 0;
        for (t = 0; t < n; t++) {
            const uint32_t *ix = mesh->idx + (3 * (size_t)t);
            gr_vec3 a = mesh->verts[ix[0]], b = mesh->verts[ix[1]], cc = mesh->verts[ix[2]];
            prim_info *p = &pi[t];
            p->lo[0] = gr_minr(a.x, gr_minr(b.x, cc.x));
            p->lo[1] = gr_minr(a.y, gr_minr(b.y, cc.y));
            p->lo[2] = gr_minr(a.z, gr_minr(b.z, cc.z));
            p->hi[0] = gr_maxr(a.x, gr_maxr(b.x, cc.x));
            p->hi[1] = gr_maxr(a.y, gr_maxr(b.y, cc.y));
            p->hi[2] = gr_maxr(a.z, gr_maxr(b.z, cc.z));
            p->c[0] = (p->lo[0] * GR_R(0.5)) + (p->hi[0] * GR_R(0.5));
            p->c[1] = (p->lo[1] * GR_R(0.5)) + (p->hi[1] * GR_R(0.5));
            p->c[2] = (p->lo[2] * GR_R(0.5)) + (p->hi[2] * GR_R(0.5));
            bd.idx[t] = t;
        }
        build_nodes(&bd, n);
        h->n_nodes = bd.n_nodes;
        h->n_leaves = bd.n_leaves;
        h->max_depth = bd.max_depth;
        for (t = 0; t < 3; t++) {
            h->root_lo[t] = bd.nodes[0].b[t];
            h->root_hi[t] = bd.nodes[0].b[3 + t];
        }
        if (bd.n_leaves > 1u) {
            node *wn = (node *)(void *)(base + HEADER_BYTES);
            citems *ci = (citems *)(void *)(bd.nodes + max_nodes(n, &c));
            if (collapse(&bd, wn, ci, (uint32_t)inner_cap, 1) == 0) {
                /* The greedy collapse needs more nodes than reserved (not
                 * seen on real meshes): the bottom-up one, which fits. */
                for (i = HEADER_BYTES; i < HEADER_BYTES + (inner_cap * sizeof(node)); i++) {
                    base[i] = 0;
                }
                (void)collapse(&bd, wn, ci, (uint32_t)inner_cap, 0);
            }
        }
        /* The triangles in leaf order. */
        tris = (tri *)(void *)(base + (16u * (size_t)h->tri_offset));
        for (t = 0; t < n; t++) {
            uint32_t p = bd.idx[t];
            const uint32_t *ix = mesh->idx + (3 * (size_t)p);
            int k;
            for (k = 0; k < 3; k++) {
                gr_vec3 v = mesh->verts[ix[k]];
                tris[t].v[(3 * k) + 0] = v.x;
                tris[t].v[(3 * k) + 1] = v.y;
                tris[t].v[(3 * k) + 2] = v.z;
            }
            tris[t].prim = p;
        }
        /* Mark each leaf's last triangle. */
        for (t = 0; t < bd.n_nodes; t++) {
            if (bd.nodes[t].count != 0) {
                tris[bd.nodes[t].first + bd.nodes[t].count - 1u].prim |= TRI_LAST;
            }
        }
    }
    *out = h;
    gr_error_clear(err);
    return GR_OK;
}

/* ---- traversal ------------------------------------------------------------ */

/* Everything a traversal needs per ray: the triangle-test setup, the
 * permutation, and the box-test setup. rs's origin (ox, oy, oz) is left
 * unset by the setup: rs_origin fills it from org, with constant indices
 * in the traversal loops, one per kz (bvh_trav.h), which spares the setup
 * a second branch on kz. */
typedef struct bvh_ray {
    gr__ray_setup rs;
    int kx, ky, kz;      /* world axes of the sheared x, y, z */
    /* The float triples have a fourth slot, unused, so that the SIMD
     * build's setup stores them as whole vectors. */
    gr_real org[4];      /* the origin, world axes */
    gr_real inv[4];      /* 1 / dir (+-inf for a zero component) */
    int near_off[3];     /* index into node.b of the planes entered first */
    int far_off[3];      /* ... and of the plane left last */
    gr_real o_near[4];   /* origin shifted so the near plane moves out by the margin */
    gr_real o_far[4];    /* the same for the far plane */
    int brute;           /* 1: no box culling (see setup_box_dir) */
    int octant;          /* bit a: dir component a < 0 (node.order) */
    gr_real t_exit;      /* where the ray leaves the scene box (any-hit's order) */
} bvh_ray;

/* The SIMD build's setup, box and triangle tests (GR_SIMD, above). */
#if GR_SIMD
#include "bvh_simd.h"
#endif

#if !GR_SIMD
/* 1 when x is finite and its inverse is not (a nonzero component below
 * 2^-128, see setup_box_dir). */
static GR__HOT_INLINE int inv_overflows(gr_real x, gr_real inv)
{
    return (x != GR_R(0.0)) & !gr__finite(inv);
}
#endif

/* The direction part of the box setup. Returns 0 when the ray hits
 * nothing. Written out per axis, without loops or kx = (kz + 1) % 3: this
 * runs once per ray (the profile put the setup at about a sixth of an air
 * segment's any-hit; this form was 1.02-1.04x the looped one,
 * docs/bench.md). The SIMD build has its own, simd_setup_dir, with the
 * same results. */
static GR__HOT_INLINE int setup_box_dir(bvh_ray *br, gr_vec3 d)
{
#if GR_SIMD
    return simd_setup_dir(br, d);
#else
    gr_real i0, i1, i2;
    if (!gr__setup_dir(d, &br->rs)) {
        return 0;
    }
    /* 1 / d[kz] is the shear's sz already (the same division). */
    br->kz = br->rs.kz;
    if (br->kz == 0) {
        br->kx = 1;
        br->ky = 2;
        i0 = br->rs.sz;
        i1 = GR_R(1.0) / br->rs.dx;
        i2 = GR_R(1.0) / br->rs.dy;
    } else if (br->kz == 1) {
        br->kx = 2;
        br->ky = 0;
        i0 = GR_R(1.0) / br->rs.dy;
        i1 = br->rs.sz;
        i2 = GR_R(1.0) / br->rs.dx;
    } else {
        br->kx = 0;
        br->ky = 1;
        i0 = GR_R(1.0) / br->rs.dx;
        i1 = GR_R(1.0) / br->rs.dy;
        i2 = br->rs.sz;
    }
    br->inv[0] = i0;
    br->inv[1] = i1;
    br->inv[2] = i2;
    /* 1 / -0 is -inf: the sign test then picks the hi plane, which is
     * right for either choice on a zero component. */
    br->near_off[0] = (i0 >= GR_R(0.0)) ? 0 : 4;
    br->far_off[0] = (i0 >= GR_R(0.0)) ? 4 : 0;
    br->near_off[1] = (i1 >= GR_R(0.0)) ? 8 : 12;
    br->far_off[1] = (i1 >= GR_R(0.0)) ? 12 : 8;
    br->near_off[2] = (i2 >= GR_R(0.0)) ? 16 : 20;
    br->far_off[2] = (i2 >= GR_R(0.0)) ? 20 : 16;
    br->octant = (i0 < GR_R(0.0)) | ((i1 < GR_R(0.0)) << 1) | ((i2 < GR_R(0.0)) << 2);
    /* A nonzero component so tiny (< 2^-128) that its inverse overflows
     * would make the slab test wrong (the ray does cross that slab, at a
     * huge t); such a ray is tested against every triangle instead. */
    br->brute = inv_overflows(d.x, i0) | inv_overflows(d.y, i1) | inv_overflows(d.z, i2);
    return 1;
#endif
}

#if !GR_SIMD
/* One axis of the origin's box setup: the shifted origins of the near and
 * far planes, and where the ray leaves the scene box's slab. */
#define SETUP_ORG_AXIS(a, lo, hi, o)                                                               \
    do {                                                                                           \
        gr_real t_;                                                                                \
        if (br->near_off[a] == 8 * (a)) {                                                          \
            br->o_near[a] = (o) + m; /* (lo - m) - o = lo - (o + m) */                             \
            br->o_far[a] = (o) - m;                                                                \
            t_ = ((hi) - (o)) * br->inv[a];                                                        \
        } else {                                                                                   \
            br->o_near[a] = (o) - m; /* (hi + m) - o = hi - (o - m) */                             \
            br->o_far[a] = (o) + m;                                                                \
            t_ = ((lo) - (o)) * br->inv[a];                                                        \
        }                                                                                          \
        t_exit = (t_ < t_exit) ? t_ : t_exit;                                                      \
    } while (0)
#endif

/* The origin part: the margin (see the file comment): 2^-16 of the
 * farthest scene corner's distance from the origin plus |o|. Returns 0
 * when the origin is not finite. The SIMD build's: simd_setup_org. */
static GR__HOT_INLINE int setup_box_org(bvh_ray *br, const gr_bvh *bvh, gr_vec3 o)
{
#if GR_SIMD
    return simd_setup_org(br, bvh, o);
#else
    const gr_real *lo = bvh->root_lo, *hi = bvh->root_hi;
    gr_real r, om, m, t_exit = FLT_MAX;
    /* Finite, all three at once: x - x is NaN for an infinite or NaN x. */
    if (!(((o.x - o.x) + (o.y - o.y)) + (o.z - o.z) == GR_R(0.0))) {
        return 0;
    }
    br->org[0] = o.x;
    br->org[1] = o.y;
    br->org[2] = o.z;
    /* Maxima of non-negative numbers, so the grouping changes nothing. */
    r = gr_maxr(gr_maxr(gr_maxr(gr_absr(lo[0] - o.x), gr_absr(hi[0] - o.x)),
                        gr_maxr(gr_absr(lo[1] - o.y), gr_absr(hi[1] - o.y))),
                gr_maxr(gr_absr(lo[2] - o.z), gr_absr(hi[2] - o.z)));
    om = gr_maxr(gr_maxr(gr_absr(o.x), gr_absr(o.y)), gr_absr(o.z));
    m = ((r + om) * GR_R(1.52587890625e-5)) + (FLT_MIN * GR_R(1024.0));
    /* t_exit: where the ray leaves the scene box (for the any-hit's
     * visiting order only, so no margin: a slab value that is NaN,
     * 0 * inf, is ignored, and a ray that never leaves keeps FLT_MAX). */
    SETUP_ORG_AXIS(0, lo[0], hi[0], o.x);
    SETUP_ORG_AXIS(1, lo[1], hi[1], o.y);
    SETUP_ORG_AXIS(2, lo[2], hi[2], o.z);
    br->t_exit = t_exit;
    return 1;
#endif
}

/* rs with its origin permuted to (kx, ky, kz): the traversal loops pass
 * their constants, the brute-force path the ray's own axes. */
static GR__HOT_INLINE gr__ray_setup rs_origin(const bvh_ray *br, int kx, int ky, int kz)
{
    gr__ray_setup rs = br->rs;
    rs.ox = br->org[kx];
    rs.oy = br->org[ky];
    rs.oz = br->org[kz];
    return rs;
}

#if !GR_SIMD
/* The conservative box test: the slab test (Kay and Kajiya 1986) on the
 * box grown by the margin, so that it accepts every box holding a triangle
 * the triangle test hits with t in [tmin, tmax] (gr__tri_test puts the
 * hit point within 2^-18 of the box; the margin is 4 times that, beyond
 * the rounding of this test). NaN slab values (0 * inf: a zero direction
 * component with the origin exactly on a grown plane) are ignored, which
 * only accepts more; tmin and tmax are not NaN here.
 * box4 tests the four children of a node at once (the boxes are side by
 * side in the node, so each lane reads adjacent floats); bit c of the
 * result says child c is hit, and tn[c] is its entry t (for ordering and
 * for culling once tmax shrinks). An unused slot's empty box is never hit
 * (its near plane is beyond its far plane on every axis). */
static GR__HOT_INLINE int box4(const bvh_ray *br, const node *nd, gr_real tmin, gr_real tmax,
                          gr_real *tn)
{
    const gr_real *b = nd->b;
    const gr_real *n0 = b + br->near_off[0], *f0 = b + br->far_off[0];
    const gr_real *n1 = b + br->near_off[1], *f1 = b + br->far_off[1];
    const gr_real *n2 = b + br->near_off[2], *f2 = b + br->far_off[2];
    gr_real on0 = br->o_near[0], on1 = br->o_near[1], on2 = br->o_near[2];
    gr_real of0 = br->o_far[0], of1 = br->o_far[1], of2 = br->o_far[2];
    gr_real i0 = br->inv[0], i1 = br->inv[1], i2 = br->inv[2];
    int c, h[4];
    for (c = 0; c < 4; c++) {
        gr_real a0 = (n0[c] - on0) * i0;
        gr_real b0 = (f0[c] - of0) * i0;
        gr_real a1 = (n1[c] - on1) * i1;
        gr_real b1 = (f1[c] - of1) * i1;
        gr_real a2 = (n2[c] - on2) * i2;
        gr_real b2 = (f2[c] - of2) * i2;
        /* (x > t) ? x : t keeps t when x is NaN (one maxss on x86). As a
         * tree of depth 2 rather than a chain of 3, for the latency. u (w)
         * drops a2 (b2) when a1 (b1) is NaN, which only accepts more. */
        gr_real t0 = (a0 > tmin) ? a0 : tmin;
        gr_real t1 = (b0 < tmax) ? b0 : tmax;
        gr_real u = (a2 > a1) ? a2 : a1;
        gr_real w = (b2 < b1) ? b2 : b1;
        t0 = (u > t0) ? u : t0;
        t1 = (w < t1) ? w : t1;
        tn[c] = t0;
        h[c] = t0 <= t1;
    }
    /* The mask from the lanes' flags (not |= in the loop, which keeps
     * compilers from vectorising it). */
    return h[0] | (h[1] << 1) | (h[2] << 2) | (h[3] << 3);
}
#endif

/* Each 4-wide node visited pushes at most 3 children; the wide tree is no
 * deeper than the binary one (< MAX_DEPTH). */
#define STACK_SIZE (3 * MAX_DEPTH)

/* The triangle test on a stored triangle, permuted for the ray (the
 * brute-force path only; the traversal uses the kz-specialised copies). */
static GR_INLINE int test_tri(const bvh_ray *br, const gr__ray_setup *rs, const tri *tr,
                              gr_real tmax, gr_real *t, gr_real *u, gr_real *v)
{
    const gr_real *p = tr->v;
    int kx = br->kx, ky = br->ky, kz = br->kz;
    return gr__tri_test(rs, p[kx], p[ky], p[kz], p[3 + kx], p[3 + ky], p[3 + kz], p[6 + kx],
                        p[6 + ky], p[6 + kz], tmax, t, u, v);
}

/* Closest hit over every triangle of the tree (the brute-force path). */
static int closest_all(const gr_bvh *bvh, const bvh_ray *br, gr_hit *hit)
{
    const tri *tris = bvh_tris(bvh);
    gr__ray_setup rs = rs_origin(br, br->kx, br->ky, br->kz);
    uint32_t i, best_p = 0;
    gr_real best_t = br->rs.tmax, best_u = GR_R(0.0), best_v = GR_R(0.0);
    int found = 0;
    for (i = 0; i < bvh->n_tris; i++) {
        gr_real t, u, v;
        if (test_tri(br, &rs, &tris[i], best_t, &t, &u, &v)
            && (!found || t < best_t || (tris[i].prim & ~TRI_LAST) < best_p)) {
            found = 1;
            best_t = t;
            best_u = u;
            best_v = v;
            best_p = tris[i].prim & ~TRI_LAST;
        }
    }
    if (found && hit != NULL) {
        hit->t = best_t;
        hit->u = best_u;
        hit->v = best_v;
        hit->prim = best_p;
    }
    return found;
}

/* The SIMD build's box and triangle tests are in bvh_simd.h (included
 * above, with bvh_ray). */
#if !GR_SIMD
/* The portable loops have no prefetch (C99 has none); bvh_simd.h's says
 * what it is for. */
static GR__HOT_INLINE void prefetch_ref(const node *nodes, const tri *tris, uint32_t ref)
{
    (void)nodes;
    (void)tris;
    (void)ref;
}
#endif

/* The traversal loops, one copy per dominant axis (bvh_trav.h says why). */
#define TRAV_KZ 0
#include "bvh_trav.h"
#undef TRAV_KZ
#define TRAV_KZ 1
#include "bvh_trav.h"
#undef TRAV_KZ
#define TRAV_KZ 2
#include "bvh_trav.h"
#undef TRAV_KZ

/* The root reference: node 0, or the one leaf. */
static uint32_t root_ref(const gr_bvh *bvh) { return (bvh->n_leaves == 1u) ? CHILD_LEAF : 0u; }

static int closest(const gr_bvh *bvh, const bvh_ray *br, gr_hit *hit)
{
    uint32_t root;
    if (bvh->n_nodes == 0 || !(br->rs.tmin <= br->rs.tmax)) {
        return 0;
    }
    if (br->brute) {
        return closest_all(bvh, br, hit);
    }
    /* No test of the scene box first: the root node tests its children's
     * boxes, which is as cheap and culls at least as much. */
    root = root_ref(bvh);
    if (br->kz == 0) {
        return closest_k0(bvh, br, root, hit);
    }
    return (br->kz == 1) ? closest_k1(bvh, br, root, hit) : closest_k2(bvh, br, root, hit);
}

static int anyhit(const gr_bvh *bvh, const bvh_ray *br)
{
    uint32_t root;
    if (bvh->n_nodes == 0 || !(br->rs.tmin <= br->rs.tmax)) {
        return 0;
    }
    if (br->brute) {
        const tri *tris = bvh_tris(bvh);
        gr__ray_setup rs = rs_origin(br, br->kx, br->ky, br->kz);
        uint32_t i;
        for (i = 0; i < bvh->n_tris; i++) {
            gr_real t, u, v;
            if (test_tri(br, &rs, &tris[i], rs.tmax, &t, &u, &v)) {
                return 1;
            }
        }
        return 0;
    }
    /* No test of the scene box first: the root node tests its children's
     * boxes, which is as cheap and culls at least as much. */
    root = root_ref(bvh);
    if (br->kz == 0) {
        return anyhit_k0(bvh, br, root);
    }
    return (br->kz == 1) ? anyhit_k1(bvh, br, root) : anyhit_k2(bvh, br, root);
}

static int bvh_usable(const gr_bvh *bvh) { return bvh != NULL && bvh->magic == BVH_MAGIC; }

int gr_bvh_intersect(const gr_bvh *bvh, const gr_ray *ray, gr_hit *hit)
{
    bvh_ray br;
    if (!bvh_usable(bvh) || ray == NULL || !setup_box_dir(&br, ray->dir)
        || !setup_box_org(&br, bvh, ray->org)) {
        return 0;
    }
    br.rs.tmin = ray->tmin;
    br.rs.tmax = ray->tmax;
    return closest(bvh, &br, hit);
}

int gr_bvh_occluded(const gr_bvh *bvh, const gr_ray *ray)
{
    bvh_ray br;
    if (!bvh_usable(bvh) || ray == NULL || !setup_box_dir(&br, ray->dir)
        || !setup_box_org(&br, bvh, ray->org)) {
        return 0;
    }
    br.rs.tmin = ray->tmin;
    br.rs.tmax = ray->tmax;
    return anyhit(bvh, &br);
}

void gr_bvh_occluded_dir(const gr_bvh *bvh, gr_vec3 dir, const gr_vec3 *orgs, gr_real tmin,
                         const gr_real *tmax, uint32_t n, uint8_t *out)
{
    bvh_ray br;
    uint32_t i;
    int dir_ok;
    if (out == NULL) {
        return;
    }
    if (!bvh_usable(bvh) || orgs == NULL || tmax == NULL) {
        for (i = 0; i < n; i++) {
            out[i] = 0;
        }
        return;
    }
    /* The shear, the inverse direction and the plane choice once. */
    dir_ok = setup_box_dir(&br, dir);
    br.rs.tmin = tmin;
    for (i = 0; i < n; i++) {
        br.rs.tmax = tmax[i];
        out[i] = (uint8_t)((dir_ok && setup_box_org(&br, bvh, orgs[i])) ? anyhit(bvh, &br) : 0);
    }
}

void gr_bvh_occluded_org(const gr_bvh *bvh, gr_vec3 org, const gr_vec3 *dirs, gr_real tmin,
                         gr_real tmax, uint32_t n, uint8_t *out)
{
    bvh_ray br;
    uint32_t i;
    if (out == NULL) {
        return;
    }
    if (!bvh_usable(bvh) || dirs == NULL) {
        for (i = 0; i < n; i++) {
            out[i] = 0;
        }
        return;
    }
    br.rs.tmin = tmin;
    br.rs.tmax = tmax;
    for (i = 0; i < n; i++) {
        out[i] = (uint8_t)((setup_box_dir(&br, dirs[i]) && setup_box_org(&br, bvh, org))
                               ? anyhit(bvh, &br)
                               : 0);
    }
}

void gr_bvh_get_stats(const gr_bvh *bvh, gr_bvh_stats *st)
{
    const node *nodes;
    uint32_t i;
    double root_area, sum = 0.0;
    if (st == NULL) {
        return;
    }
    st->n_nodes = 0;
    st->n_leaves = 0;
    st->n_tris = 0;
    st->max_depth = 0;
    st->tree_bytes = 0;
    st->sah_cost = 0.0;
    if (!bvh_usable(bvh)) {
        return;
    }
    st->n_nodes = bvh->n_nodes;
    st->n_leaves = bvh->n_leaves;
    st->n_tris = bvh->n_tris;
    st->max_depth = bvh->max_depth;
    st->tree_bytes = (size_t)bvh->tree_bytes;
    if (bvh->n_nodes == 0) {
        return;
    }
    nodes = bvh_nodes(bvh);
    root_area = (double)half_area(bvh->root_lo, bvh->root_hi);
    if (bvh->n_leaves == 1u) {
        sum = root_area * (double)bvh->n_tris;
    } else {
        /* The root's area, then every child box from its parent's node
         * (a wide node costs its area once, as the binary nodes it
         * replaces did not: the figure is the wide tree's). */
        const tri *tris = bvh_tris(bvh);
        uint32_t n_wide = 0, c;
        sum = root_area;
        /* Wide nodes are numbered densely; count them by their children. */
        for (i = 0; i <= n_wide; i++) {
            for (c = 0; c < 4; c++) {
                uint32_t ch = nodes[i].child[c];
                gr_real lo[3], hi[3];
                double a, cnt = 1.0;
                int k;
                if (nodes[i].b[c] > nodes[i].b[4 + c]) {
                    continue; /* an unused slot: the empty box */
                }
                for (k = 0; k < 3; k++) {
                    lo[k] = nodes[i].b[(8 * k) + c];
                    hi[k] = nodes[i].b[(8 * k) + 4 + c];
                }
                a = (double)half_area(lo, hi);
                if ((ch & CHILD_LEAF) != 0) {
                    const tri *tr = tris + (ch & ~CHILD_LEAF);
                    cnt = 1.0;
                    while ((tr->prim & TRI_LAST) == 0) {
                        tr++;
                        cnt += 1.0;
                    }
                } else if (ch > n_wide) {
                    n_wide = ch;
                }
                sum += a * cnt;
            }
        }
    }
    /* SAH cost relative to the root's area (C_T = C_I = 1); a flat scene
     * (zero root area) reports the plain count of triangles per ray. */
    st->sah_cost = (root_area > 0.0) ? (sum / root_area) : (double)bvh->n_tris;
}
