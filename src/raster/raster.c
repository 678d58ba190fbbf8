/*
 * raster.c - the scanline triangle rasterizer: world-space triangles to a
 * G-buffer band (what each pixel sees: world position, normal, depth, id).
 *
 * Algorithm, per frame and then per band of rows [y0, y1):
 *  1. Transform (gr_raster_transform, once per vertex per frame): view space
 *     (x right, y up, z along fwd), an outcode against the near plane and
 *     the guard band, and for inside vertices the screen position
 *     px = cx + kx x / z, py = cy - ky y / z (the inverse of gr_camera_ray)
 *     rounded to 1/256 pixel. Shared vertices of neighbouring triangles thus
 *     get the same fixed-point position, which is what makes shared edges
 *     exact.
 *  2. Per triangle: trivial reject on the outcodes (all outside one plane)
 *     and on the pixel-centre bounding box against the band and the image;
 *     triangles with an outcode are clipped in view space (Sutherland and
 *     Hodgman 1974) against the near plane and the guard-band planes they
 *     cross, and the convex polygon (up to 8 vertices) is drawn as a fan.
 *  3. Coverage: the edge functions of Pineda 1988 ("A Parallel Algorithm
 *     for Polygon Rasterization", SIGGRAPH '88), exact in int64 on the
 *     fixed-point vertices, evaluated at pixel centres (256 i + 128,
 *     256 j + 128). Each row's span [lo, hi] is the exact solution of the
 *     three linear inequalities E_e(i) >= t_e: narrow triangles step the
 *     integer test from the box edges; wider ones start from a float
 *     estimate of the crossing and walk to the answer with the same
 *     integer test (first_in, last_in). Either way the integers alone
 *     decide, so the span is exact and the same everywhere; no float ever
 *     decides coverage, and there is no int64 division.
 *     Fill rule: the top-left rule of Direct3D 10 and OpenGL (a centre
 *     exactly on an edge belongs to the triangle iff the edge is a top edge,
 *     horizontal with the inside below, or a left edge, inside to its
 *     right): t_e = 0 for those edges, 1 for the others. This equals
 *     sampling at the centre displaced by (eps, eps^2), so a tessellation
 *     covers each centre exactly once, at vertices too. Double-sided: a
 *     clockwise screen triangle has two vertices swapped first; the
 *     integer edge function of a reversed edge is the exact negation, so a
 *     shared edge is owned by one side whatever the meshes' winding.
 *  4. Depth (visibility pass): 1/z is affine in the camera's slopes
 *     (sx, sy) = (x/z, y/z): 1/z = (N . d) / (V0 . N) with d = (sx, sy, 1),
 *     N = (V1 - V0) x (V2 - V0) in view space. The z-buffer keeps per pixel
 *     the largest 1/z and, on an exact tie, the smallest 64-bit key
 *     (what << 48 | id << 16 | mesh index): a strict total order, so the
 *     result is independent of the order triangles arrive in.
 *  5. Resolve: each covered pixel's triangle is intersected with the
 *     pixel's camera ray in closed form (Cramer's rule on
 *     V0 + u E1 + v E2 = z d): u = d.(E2 x V0) / d.N, v = d.(V0 x E1) / d.N,
 *     z = V0.N / d.N. These are the perspective-correct barycentrics (the
 *     ratios of affine functions of the screen position, i.e. attribute/w
 *     over 1/w), computed in float from the unrounded vertices, so the
 *     position and normal agree with ray casting to float precision; only
 *     coverage uses the rounded vertices.
 *
 * Invariants: fixed-point coordinates of drawn vertices lie in
 * (-2^26, 2^26) (the guard band is 2^17 px around a centre at most 2^13 px
 * from the origin, and projections are clamped to it); edge deltas are below
 * 2^27, so every edge-function value and product is below 2^56 and int64
 * cannot overflow; span bounds are clamped to the box before they become
 * int. Every pixel written lies in the band and the image.
 *
 * Determinism: coverage is integer arithmetic; the depth plane, the slopes
 * and the resolve are +, -, *, / and sqrt on float, in a fixed order, as
 * functions of (triangle, pixel) only; never of the band, the start row or
 * the traversal order (row values are computed from the row index, not
 * accumulated in float). So any band split, thread count or compiler gives
 * the same bytes (with -ffp-contract=off). No state; thread-safe.
 */
#include "grotto/raster.h"

#define SUB GR_RASTER_SUBPIXEL_BITS
#define ONE (1 << SUB)   /* one pixel in fixed point */
#define HALF (ONE >> 1)  /* a pixel centre's offset */

/* Outcode bits of gr_raster_vertex.clip. */
#define CLIP_NEAR 1u
#define CLIP_LEFT 2u
#define CLIP_RIGHT 4u
#define CLIP_TOP 8u
#define CLIP_BOTTOM 16u
#define CLIP_BAD 0x80u

/* Boxes at most this many pixels wide find their spans by stepping the
 * edge functions from the box edges instead of estimating: cheaper for the
 * small triangles of a fine grid; the result is the same integers. */
#define WALK_MAX 8

/* A shift bias for floor division by 256 without shifting negative values
 * (implementation-defined in C99): a multiple of 256 above every fixed-point
 * coordinate's magnitude. */
#define FLOOR_BIAS (1 << 28)

#define EMPTY_KEY UINT64_MAX

/* The correctly rounded IEEE square root, inline in the per-pixel loop:
 * the same bits as gr_sqrtf (core/math.c uses this builtin when
 * GR_HW_SQRT is 1, and an exact software root with the same result
 * otherwise). */
#if GR_HW_SQRT
#define SQRTF(x) __builtin_sqrtf(x)
#else
#define SQRTF(x) gr_sqrtf(x)
#endif

GR_STATIC_ASSERT(GR_RASTER_MAX_SIZE <= (1 << 14), image_centre_within_2_13);
GR_STATIC_ASSERT(GR_RASTER_GUARD <= (1 << 17), guard_band_within_2_17);

gr_raster_config gr_raster_config_default(void)
{
    gr_raster_config c;
    c.near = GR_R(0.01);
    return c;
}

gr_status gr_raster_frame_init(gr_raster_frame *fr, const gr_camera *cam,
                               const gr_raster_config *cfg, gr_error *err)
{
    gr_raster_config c = (cfg != NULL) ? *cfg : gr_raster_config_default();
    double th, as;
    gr_real g = (gr_real)GR_RASTER_GUARD + GR_R(1.0);

    if (fr == NULL || cam == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no frame or camera given");
    }
    if (!(c.near > GR_R(0.0)) || !gr_isfinitef(c.near)) {
        return gr_error_set(err, GR_EINVAL, "raster: the near plane must be positive and finite");
    }
    if (cam->width < 1 || cam->height < 1 || cam->width > GR_RASTER_MAX_SIZE
        || cam->height > GR_RASTER_MAX_SIZE) {
        return gr_error_set(err, GR_ERANGE, "raster: image %d x %d outside 1..%d a side",
                            cam->width, cam->height, GR_RASTER_MAX_SIZE);
    }
    if (!(cam->tan_half_h > GR_R(0.0)) || !(cam->aspect > GR_R(0.0))
        || !gr_isfinitef(cam->tan_half_h) || !gr_isfinitef(cam->aspect)) {
        return gr_error_set(err, GR_EINVAL, "raster: the camera is not initialised");
    }
    th = (double)cam->tan_half_h;
    as = (double)cam->aspect;
    fr->cam = *cam;
    fr->near = c.near;
    fr->cx = GR_R(0.5) * (gr_real)cam->width;
    fr->cy = GR_R(0.5) * (gr_real)cam->height;
    /* Double here, once per frame, so the focal lengths are the correctly
     * rounded inverses of the camera's slope scales. */
    fr->kx = (gr_real)((double)cam->width / (2.0 * as * th));
    fr->ky = (gr_real)((double)cam->height / (2.0 * th));
    /* One pixel beyond the clip planes: a vertex clipped onto a plane may
     * project a rounding error outside it; the clamp then moves it by less
     * than a pixel, far off screen. */
    fr->xlo = fr->cx - g;
    fr->xhi = fr->cx + g;
    fr->ylo = fr->cy - g;
    fr->yhi = fr->cy + g;
    return GR_OK;
}

/* ---- transform and projection ------------------------------------------ */

/* round(256 p), half away from zero; |p| < 2^18 so the int32 fits. */
static int32_t to_fixed(gr_real p)
{
    gr_real v = p * (gr_real)ONE;
    return (int32_t)((v >= GR_R(0.0)) ? (v + GR_R(0.5)) : (v - GR_R(0.5)));
}

/* The clamp also catches NaN (the negated comparisons), so the conversion
 * is always defined. */
static gr_real clampg(gr_real p, gr_real lo, gr_real hi)
{
    if (!(p >= lo)) {
        return lo;
    }
    if (!(p <= hi)) {
        return hi;
    }
    return p;
}

/* Screen position of a view-space point with z >= near, in fixed point.
 * One rounding path for transformed and clipped vertices alike. */
static void project(const gr_raster_frame *fr, gr_real x, gr_real y, gr_real z, int32_t *fx,
                    int32_t *fy)
{
    gr_real inv = GR_R(1.0) / z;
    gr_real px = fr->cx + ((fr->kx * x) * inv);
    gr_real py = fr->cy - ((fr->ky * y) * inv);
    *fx = to_fixed(clampg(px, fr->xlo, fr->xhi));
    *fy = to_fixed(clampg(py, fr->ylo, fr->yhi));
}

/* Signed distance-like value of a view-space point to clip plane `bit`;
 * >= 0 inside. The guard planes are px = cx -+ G and py = cy -+ G written
 * linearly in view space (multiplied by z), so they are defined for every
 * z and clipping interpolates them exactly linearly. */
static gr_real plane_dist(const gr_raster_frame *fr, uint32_t bit, gr_real x, gr_real y, gr_real z)
{
    const gr_real g = (gr_real)GR_RASTER_GUARD;
    switch (bit) {
    case CLIP_NEAR:
        return z - fr->near;
    case CLIP_LEFT:
        return (fr->kx * x) + (g * z);
    case CLIP_RIGHT:
        return (g * z) - (fr->kx * x);
    case CLIP_TOP:
        return (g * z) - (fr->ky * y);
    default: /* CLIP_BOTTOM */
        return (fr->ky * y) + (g * z);
    }
}

/* The five plane tests, written out (the same expressions as plane_dist,
 * so a vertex and the clipper agree on which side it is). */
static uint32_t outcode(const gr_raster_frame *fr, gr_real x, gr_real y, gr_real z)
{
    const gr_real g = (gr_real)GR_RASTER_GUARD;
    const gr_real gz = g * z, kx = fr->kx * x, ky = fr->ky * y;
    uint32_t c = (z - fr->near < GR_R(0.0)) ? CLIP_NEAR : 0u;
    c |= (kx + gz < GR_R(0.0)) ? CLIP_LEFT : 0u;
    c |= (gz - kx < GR_R(0.0)) ? CLIP_RIGHT : 0u;
    c |= (gz - ky < GR_R(0.0)) ? CLIP_TOP : 0u;
    c |= (ky + gz < GR_R(0.0)) ? CLIP_BOTTOM : 0u;
    return c;
}

void gr_raster_transform(const gr_raster_frame *fr, const gr_vec3 *verts, uint32_t n,
                         gr_raster_vertex *out)
{
    uint32_t k;
    const gr_real lim = GR_RASTER_MAX_COORD;
    if (fr == NULL || verts == NULL || out == NULL) {
        return;
    }
    for (k = 0; k < n; k++) {
        gr_vec3 d = gr_v3_sub(verts[k], fr->cam.pos);
        gr_raster_vertex *o = &out[k];
        o->x = gr_v3_dot(d, fr->cam.right);
        o->y = gr_v3_dot(d, fr->cam.up);
        o->z = gr_v3_dot(d, fr->cam.fwd);
        o->fx = 0;
        o->fy = 0;
        /* Negated tests: NaN fails them. Infinite or huge coordinates would
         * overflow the clip arithmetic, so such vertices drop their
         * triangles. */
        if (!(gr_absr(o->x) <= lim) || !(gr_absr(o->y) <= lim) || !(gr_absr(o->z) <= lim)) {
            o->clip = CLIP_BAD;
            continue;
        }
        o->clip = outcode(fr, o->x, o->y, o->z);
        if (o->clip == 0) {
            project(fr, o->x, o->y, o->z, &o->fx, &o->fy);
        }
    }
}

/* ---- scan conversion ------------------------------------------------------ */

/* One band's target: the scissor and the per-pixel arrays. */
typedef struct band {
    int width;              /* columns [0, width) */
    int y0, y1;             /* rows [y0, y1) */
    const gr_real *sx;      /* per column: the x slope of its centre */
    const gr_real *sy;      /* per band row: the y slope */
    gr_real *zb;            /* per band pixel: 1/z of the nearest so far, 0 empty */
    uint64_t *kb;           /* per band pixel: its key, EMPTY_KEY empty */
    uint32_t *cnt;          /* overdraw mode when not NULL (zb, kb unused) */
} band;

/* 1/z at a pixel = qx sx + (qy sy + qz). */
typedef struct dplane {
    gr_real qx, qy, qz;
} dplane;

/* floor((v - 128) / 256): the last pixel whose centre is <= v. */
static int floor_centre(int32_t v)
{
    return (int)(((uint32_t)(v - HALF + FLOOR_BIAS)) >> SUB) - (FLOOR_BIAS >> SUB);
}

/* The pixel-centre box of a fixed-point triangle, clipped to the band:
 * box[0..3] = first column, last column, first row, last row. 0 when no
 * pixel centre of the band lies in the triangle's bounding box. */
static int centre_box(const band *b, const int32_t *X, const int32_t *Y, int *box)
{
    int32_t xmin = X[0], xmax = X[0], ymin = Y[0], ymax = Y[0];
    int x0, x1, ya, yb;
    if (X[1] < xmin) xmin = X[1];
    if (X[1] > xmax) xmax = X[1];
    if (X[2] < xmin) xmin = X[2];
    if (X[2] > xmax) xmax = X[2];
    if (Y[1] < ymin) ymin = Y[1];
    if (Y[1] > ymax) ymax = Y[1];
    if (Y[2] < ymin) ymin = Y[2];
    if (Y[2] > ymax) ymax = Y[2];
    /* First centre >= min: floor_centre(min - 1) + 1. */
    ya = floor_centre(ymin - 1) + 1;
    yb = floor_centre(ymax);
    if (ya < b->y0) ya = b->y0;
    if (yb > b->y1 - 1) yb = b->y1 - 1;
    if (ya > yb) {
        return 0;
    }
    x0 = floor_centre(xmin - 1) + 1;
    x1 = floor_centre(xmax);
    if (x0 < 0) x0 = 0;
    if (x1 > b->width - 1) x1 = b->width - 1;
    if (x0 > x1) {
        return 0;
    }
    box[0] = x0;
    box[1] = x1;
    box[2] = ya;
    box[3] = yb;
    return 1;
}

/* Along a row E(i) = k + a i is monotone in i. first_in (a > 0) returns the
 * first i in [lo, hi + 1] with E(i) >= t (hi + 1: none), last_in (a < 0) the
 * last i in [lo - 1, hi] (lo - 1: none), both given E(lo) < t resp.
 * E(hi) < t. A float quotient (ra = 1/a) gives a start within a step or two
 * of the answer (|i| < 2^14, so its relative error of a few 2^-24 is far
 * below one); the exact integer test then walks to the answer. The result
 * is the exact solution whatever the estimate: the integer predicate alone
 * decides, so it is the same on every machine. No int64 division, which is
 * slow (or a library call) on small targets. */
static int first_in(int64_t k, int64_t a, int64_t t, gr_real ra, int lo, int hi)
{
    gr_real est = (gr_real)(t - k) * ra;
    int i;
    est = clampg(est, (gr_real)lo, (gr_real)hi + GR_R(1.0));
    i = (int)est;
    while (i <= hi && k + (a * i) < t) {
        i++;
    }
    while (i > lo && k + (a * (i - 1)) >= t) {
        i--;
    }
    return i;
}

static int last_in(int64_t k, int64_t a, int64_t t, gr_real ra, int lo, int hi)
{
    gr_real est = (gr_real)(t - k) * ra;
    int i;
    est = clampg(est, (gr_real)lo - GR_R(1.0), (gr_real)hi);
    /* Truncation toward zero of a value >= -1: the walk corrects it. */
    i = (int)est;
    while (i >= lo && k + (a * i) < t) {
        i--;
    }
    while (i < hi && k + (a * (i + 1)) >= t) {
        i++;
    }
    return i;
}

/* Scan-converts one fixed-point triangle inside box (from centre_box) into
 * the band with depth plane q and key. */
static void raster_tri(const band *b, const int32_t *Xin, const int32_t *Yin, const int *box,
                       const dplane *q, uint64_t key)
{
    int32_t X[3], Y[3];
    int64_t area, ek[3], ea[3], es[3], et[3];
    gr_real ra[3];
    int e, j;
    const int bx0 = box[0], bx1 = box[1];
    const int walk = (bx1 - bx0) < WALK_MAX;

    X[0] = Xin[0];
    Y[0] = Yin[0];
    area = ((int64_t)(Xin[1] - Xin[0]) * (Yin[2] - Yin[0]))
           - ((int64_t)(Yin[1] - Yin[0]) * (Xin[2] - Xin[0]));
    if (area == 0) {
        return; /* covers no centre under the top-left rule */
    }
    /* Make the screen winding positive (inside: every E > 0). Swapping two
     * vertices only reverses edges, which negates their functions exactly. */
    if (area > 0) {
        X[1] = Xin[1]; Y[1] = Yin[1];
        X[2] = Xin[2]; Y[2] = Yin[2];
    } else {
        X[1] = Xin[2]; Y[1] = Yin[2];
        X[2] = Xin[1]; Y[2] = Yin[1];
    }
    for (e = 0; e < 3; e++) {
        int n = (e == 2) ? 0 : e + 1;
        int64_t dx = (int64_t)X[n] - X[e], dy = (int64_t)Y[n] - Y[e];
        /* E(X, Y) = dx (Y - Ye) - dy (X - Xe), at column 0 of row box[2];
         * then E(i) = ek + ea i along a row and ek += es per row. */
        ek[e] = (dx * (((int64_t)box[2] << SUB) + HALF - Y[e])) - (dy * ((int64_t)HALF - X[e]));
        ea[e] = -dy * ONE;
        es[e] = dx * ONE;
        /* Top-left: the inside is to the right (dy < 0 in y-down screen
         * space) or, horizontal, below (dx > 0): E == 0 counts. */
        et[e] = (dy < 0 || (dy == 0 && dx > 0)) ? 0 : 1;
        /* For the span estimate only (see first_in): never decides. */
        ra[e] = (walk || dy == 0) ? GR_R(0.0) : GR_R(1.0) / (gr_real)ea[e];
    }

    for (j = box[2]; j <= box[3]; j++) {
        int lo = bx0, hi = bx1, i;
        for (e = 0; e < 3; e++) {
            const int64_t k = ek[e], a = ea[e], t = et[e];
            ek[e] = k + es[e];
            if (lo > hi) {
                continue;
            }
            if (a > 0) {
                /* Lower bound: the first i with k + a i >= t. */
                if (k + (a * lo) < t) {
                    if (walk) {
                        do {
                            lo++;
                        } while (lo <= hi && k + (a * lo) < t);
                    } else {
                        lo = first_in(k, a, t, ra[e], lo, hi);
                    }
                }
            } else if (a < 0) {
                /* Upper bound: the last i with k + a i >= t. */
                if (k + (a * hi) < t) {
                    if (walk) {
                        do {
                            hi--;
                        } while (hi >= lo && k + (a * hi) < t);
                    } else {
                        hi = last_in(k, a, t, ra[e], lo, hi);
                    }
                }
            } else if (k < t) {
                hi = lo - 1; /* horizontal edge with the row outside */
            }
        }
        if (lo > hi) {
            continue;
        }
        {
            const size_t row = (size_t)(j - b->y0) * (size_t)b->width;
            if (b->cnt != NULL) {
                uint32_t *c = b->cnt + row;
                for (i = lo; i <= hi; i++) {
                    c[i]++;
                }
            } else {
                gr_real *zr = b->zb + row;
                uint64_t *kr = b->kb + row;
                const gr_real *sx = b->sx;
                const gr_real rq = (q->qy * b->sy[j - b->y0]) + q->qz;
                const gr_real qx = q->qx;
                for (i = lo; i <= hi; i++) {
                    const gr_real w = (qx * sx[i]) + rq;
                    /* Nearer (larger 1/z), or an exact tie and a smaller
                     * key; NaN or non-positive w never enters. The outcome
                     * is coherent along a span (a triangle in front wins
                     * all of it), so the branch predicts well, and the key
                     * is read only on a tie. */
                    if (w > zr[i] || (w == zr[i] && w > GR_R(0.0) && key < kr[i])) {
                        zr[i] = w;
                        kr[i] = key;
                    }
                }
            }
        }
    }
}

/* The depth plane of view-space triangle (v0, v1, v2): 0 when the camera
 * lies in its plane (seen edge-on, it covers nothing) or it is not finite. */
static int depth_plane(const gr_raster_vertex *v0, const gr_raster_vertex *v1,
                       const gr_raster_vertex *v2, dplane *q)
{
    gr_vec3 p0 = gr_v3(v0->x, v0->y, v0->z);
    gr_vec3 e1 = gr_v3(v1->x - v0->x, v1->y - v0->y, v1->z - v0->z);
    gr_vec3 e2 = gr_v3(v2->x - v0->x, v2->y - v0->y, v2->z - v0->z);
    /* N from the short edges, then V0 . N: the triple product V0.(V1 x V2)
     * straight from the long vectors would cancel catastrophically for far
     * triangles seen at a grazing angle. */
    gr_vec3 n = gr_v3_cross(e1, e2);
    gr_real c0 = gr_v3_dot(p0, n);
    gr_real inv;
    if (!(c0 != GR_R(0.0))) {
        return 0;
    }
    inv = GR_R(1.0) / c0;
    q->qx = n.x * inv;
    q->qy = n.y * inv;
    q->qz = n.z * inv;
    return gr_isfinitef(q->qx) && gr_isfinitef(q->qy) && gr_isfinitef(q->qz);
}

/* A clip-space polygon vertex (view space). */
typedef struct cvert {
    gr_real x, y, z;
} cvert;

/* Clips polygon in[0 .. n) against plane bit into out (n + 1 at most);
 * returns the new count. An edge crossing the plane gets one new vertex,
 * computed from its inside end toward its outside end whichever way the
 * edge runs, so two triangles sharing the edge get the same vertex. */
static int clip_poly(const gr_raster_frame *fr, uint32_t bit, const cvert *in, int n, cvert *out)
{
    int k, m = 0;
    for (k = 0; k < n; k++) {
        const cvert *a = &in[k], *c = &in[(k + 1 == n) ? 0 : k + 1];
        gr_real da = plane_dist(fr, bit, a->x, a->y, a->z);
        gr_real dc = plane_dist(fr, bit, c->x, c->y, c->z);
        int ina = da >= GR_R(0.0), inc = dc >= GR_R(0.0);
        if (ina) {
            out[m++] = *a;
        }
        if (ina != inc) {
            const cvert *pi = ina ? a : c, *po = ina ? c : a;
            gr_real di = ina ? da : dc, dout = ina ? dc : da;
            gr_real t = di / (di - dout);
            cvert r;
            r.x = pi->x + (t * (po->x - pi->x));
            r.y = pi->y + (t * (po->y - pi->y));
            r.z = pi->z + (t * (po->z - pi->z));
            if (bit == CLIP_NEAR) {
                r.z = fr->near; /* on the plane exactly, whatever rounding did */
            }
            out[m++] = r;
        }
    }
    return m;
}

/* A triangle with an outcode: clip, project, draw the fan. */
static void raster_clipped(const gr_raster_frame *fr, const band *b, const gr_raster_vertex *v0,
                           const gr_raster_vertex *v1, const gr_raster_vertex *v2, uint32_t mask,
                           const dplane *q, uint64_t key)
{
    cvert p[2][9];
    int32_t X[9], Y[9];
    int n = 3, cur = 0, k;
    uint32_t bit;
    p[0][0].x = v0->x; p[0][0].y = v0->y; p[0][0].z = v0->z;
    p[0][1].x = v1->x; p[0][1].y = v1->y; p[0][1].z = v1->z;
    p[0][2].x = v2->x; p[0][2].y = v2->y; p[0][2].z = v2->z;
    /* Near first, so the guard planes only see z >= near. Each plane adds
     * at most one vertex to a convex polygon: 3 + 5 = 8. */
    for (bit = CLIP_NEAR; bit <= CLIP_BOTTOM; bit <<= 1) {
        if ((mask & bit) != 0) {
            n = clip_poly(fr, bit, p[cur], n, p[cur ^ 1]);
            cur ^= 1;
            if (n < 3) {
                return;
            }
        }
    }
    for (k = 0; k < n; k++) {
        project(fr, p[cur][k].x, p[cur][k].y, p[cur][k].z, &X[k], &Y[k]);
    }
    for (k = 1; k + 1 < n; k++) {
        int32_t tx[3], ty[3];
        int box[4];
        tx[0] = X[0]; ty[0] = Y[0];
        tx[1] = X[k]; ty[1] = Y[k];
        tx[2] = X[k + 1]; ty[2] = Y[k + 1];
        if (centre_box(b, tx, ty, box)) {
            raster_tri(b, tx, ty, box, q, key);
        }
    }
}

/* Triangle t of mesh rm (key base kbase) into the band; ylo, yhi are the
 * band's first and last centre rows in fixed point. One body for the full
 * walk and the binned one, so both draw exactly the same. */
static void raster_one(const gr_raster_frame *fr, const band *b, const gr_raster_mesh *rm,
                       uint64_t kbase, int32_t ylo, int32_t yhi, uint32_t t)
{
    const uint32_t *ix = rm->mesh->idx + ((size_t)t * 3u);
    const gr_raster_vertex *xf = rm->xf;
    const uint32_t nv = rm->mesh->n_verts;
    const uint32_t i0 = ix[0], i1 = ix[1], i2 = ix[2];
    const gr_raster_vertex *v0, *v1, *v2;
    uint64_t key;
    dplane q = { GR_R(0.0), GR_R(0.0), GR_R(0.0) };
    if (i0 >= nv || i1 >= nv || i2 >= nv) {
        return;
    }
    v0 = &xf[i0];
    v1 = &xf[i1];
    v2 = &xf[i2];
    key = kbase | ((uint64_t)(rm->id_offset + t) << 16);
    if ((v0->clip | v1->clip | v2->clip) == 0) {
        int32_t X[3], Y[3];
        int box[4];
        Y[0] = v0->fy;
        Y[1] = v1->fy;
        Y[2] = v2->fy;
        if ((Y[0] < ylo && Y[1] < ylo && Y[2] < ylo) || (Y[0] > yhi && Y[1] > yhi && Y[2] > yhi)) {
            return;
        }
        X[0] = v0->fx;
        X[1] = v1->fx;
        X[2] = v2->fx;
        if (!centre_box(b, X, Y, box)) {
            return;
        }
        /* Overdraw mode checks the plane too: it counts exactly what a
         * band draws. */
        if (!depth_plane(v0, v1, v2, &q)) {
            return;
        }
        raster_tri(b, X, Y, box, &q, key);
    } else {
        uint32_t all = v0->clip & v1->clip & v2->clip;
        uint32_t any = v0->clip | v1->clip | v2->clip;
        if (all != 0 || (any & CLIP_BAD) != 0) {
            return; /* wholly outside one plane, or not finite */
        }
        if (!depth_plane(v0, v1, v2, &q)) {
            return;
        }
        raster_clipped(fr, b, v0, v1, v2, any, &q, key);
    }
}

/* The band's first and last centre rows in fixed point: a cheap reject
 * before anything else. */
static int32_t band_ylo(const band *b)
{
    return (int32_t)(((int32_t)b->y0 << SUB) + HALF);
}
static int32_t band_yhi(const band *b)
{
    return (int32_t)(((int32_t)(b->y1 - 1) << SUB) + HALF);
}

/* Every triangle of one mesh into the band. */
static void raster_mesh(const gr_raster_frame *fr, const band *b, const gr_raster_mesh *rm,
                        uint32_t mesh_index)
{
    const uint32_t nt = rm->mesh->n_tris;
    const uint64_t kbase = ((uint64_t)rm->what << 48) | mesh_index;
    const int32_t ylo = band_ylo(b), yhi = band_yhi(b);
    uint32_t t;
    for (t = 0; t < nt; t++) {
        raster_one(fr, b, rm, kbase, ylo, yhi, t);
    }
}

/* The listed triangles tri[0 .. n) of one mesh into the band. Indices at
 * or beyond the mesh's count (bins of other meshes) are ignored. */
static void raster_list(const gr_raster_frame *fr, const band *b, const gr_raster_mesh *rm,
                        uint32_t mesh_index, const uint32_t *tri, uint32_t n)
{
    const uint32_t nt = rm->mesh->n_tris;
    const uint64_t kbase = ((uint64_t)rm->what << 48) | mesh_index;
    const int32_t ylo = band_ylo(b), yhi = band_yhi(b);
    uint32_t k;
    for (k = 0; k < n; k++) {
        if (tri[k] < nt) {
            raster_one(fr, b, rm, kbase, ylo, yhi, tri[k]);
        }
    }
}

/* ---- checks, resolve and the entry points -------------------------------- */

static gr_status check_args(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                            int y0, int y1, gr_error *err)
{
    int k;
    if (fr == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no frame given");
    }
    if (n_meshes < 0 || n_meshes > GR_RASTER_MAX_MESHES || (n_meshes > 0 && meshes == NULL)) {
        return gr_error_set(err, GR_EINVAL, "raster: %d meshes (0..%d, and an array)", n_meshes,
                            GR_RASTER_MAX_MESHES);
    }
    if (y0 < 0 || y1 < y0 || y1 > fr->cam.height) {
        return gr_error_set(err, GR_EINVAL, "raster: band rows [%d, %d) outside [0, %d)", y0, y1,
                            fr->cam.height);
    }
    for (k = 0; k < n_meshes; k++) {
        const gr_raster_mesh *rm = &meshes[k];
        if (rm->mesh == NULL || (rm->mesh->n_tris > 0 && (rm->mesh->idx == NULL || rm->mesh->verts == NULL))
            || (rm->mesh->n_verts > 0 && rm->xf == NULL)) {
            return gr_error_set(err, GR_EINVAL, "raster: mesh %d has no triangles, vertices or transformed vertices", k);
        }
        if (rm->what == GR_GB_NONE) {
            return gr_error_set(err, GR_EINVAL, "raster: mesh %d has what 0 (GR_GB_NONE)", k);
        }
        if (rm->mesh->n_tris > GR_GB_NO_ID - rm->id_offset) {
            return gr_error_set(err, GR_EINVAL, "raster: mesh %d ids reach GR_GB_NO_ID", k);
        }
    }
    return GR_OK;
}

/* What the resolve needs of one triangle, cached while consecutive pixels
 * show the same one. All of it is a function of the triangle only. */
typedef struct tri_setup {
    uint64_t key;
    gr_vec3 n, a, b;     /* view space: N, E2 x V0, V0 x E1 */
    gr_real c0;          /* V0 . N */
    gr_vec3 n0, dn1, dn2; /* vertex normals: n0, n1 - n0, n2 - n0 */
    gr_vec3 flat;        /* unit normal of the winding, world (no normals) */
    uint32_t id;
    uint16_t mesh;
    uint8_t what, flags;
    int smooth;          /* vertex normals given */
} tri_setup;

/* The unit normal of triangle s's winding, in world space (the flat
 * normal): only when there are no vertex normals, or they cancel. */
static gr_vec3 flat_normal(const gr_raster_mesh *meshes, const tri_setup *s)
{
    const gr_raster_mesh *rm = &meshes[s->mesh];
    const uint32_t *ix = rm->mesh->idx + ((size_t)(s->id - rm->id_offset) * 3u);
    const gr_vec3 *wv = rm->mesh->verts;
    gr_vec3 p0 = wv[ix[0]];
    return gr_v3_normalize(gr_v3_cross(gr_v3_sub(wv[ix[1]], p0), gr_v3_sub(wv[ix[2]], p0)));
}

static void setup_tri(const gr_raster_mesh *meshes, uint64_t key, tri_setup *s)
{
    const uint16_t m = (uint16_t)(key & 0xffffu);
    const gr_raster_mesh *rm = &meshes[m];
    const uint32_t id = (uint32_t)(key >> 16);
    const uint32_t *ix = rm->mesh->idx + ((size_t)(id - rm->id_offset) * 3u);
    const gr_raster_vertex *x0 = &rm->xf[ix[0]], *x1 = &rm->xf[ix[1]], *x2 = &rm->xf[ix[2]];
    gr_vec3 v0 = gr_v3(x0->x, x0->y, x0->z);
    gr_vec3 e1 = gr_v3(x1->x - x0->x, x1->y - x0->y, x1->z - x0->z);
    gr_vec3 e2 = gr_v3(x2->x - x0->x, x2->y - x0->y, x2->z - x0->z);

    s->key = key;
    s->id = id;
    s->mesh = m;
    s->what = (uint8_t)(key >> 48);
    s->n = gr_v3_cross(e1, e2);
    s->a = gr_v3_cross(e2, v0);
    s->b = gr_v3_cross(v0, e1);
    s->c0 = gr_v3_dot(v0, s->n);
    /* The camera sees the back when it lies below the winding's plane:
     * (cam - P0) . N_world < 0. The view basis (right, up, fwd) is
     * left-handed (right = fwd x up), so the cross product of view
     * coordinates is the view image of -N_world, and cam - P0 is -V0 in
     * view space: (cam - P0) . N_world = (-V0) . (-N) = c0. */
    s->flags = (s->c0 < GR_R(0.0)) ? (uint8_t)GR_GB_BACK : 0u;
    s->smooth = rm->normals != NULL;
    if (s->smooth) {
        s->n0 = rm->normals[ix[0]];
        s->dn1 = gr_v3_sub(rm->normals[ix[1]], s->n0);
        s->dn2 = gr_v3_sub(rm->normals[ix[2]], s->n0);
    } else {
        s->flat = flat_normal(meshes, s);
    }
}

/* Turns the z-buffer's keys into the G-buffer's attributes. */
static void resolve(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int y0, int y1,
                    gr_gbuffer *gb)
{
    const int w = gb->width;
    const gr_real inf = gr_inff();
    const gr_vec3 zero = gr_v3(GR_R(0.0), GR_R(0.0), GR_R(0.0));
    /* Zeroed (static storage) although the first covered pixel always runs
     * setup_tri: the compiler cannot see that. */
    static const tri_setup none;
    tri_setup s = none;
    int i, j;
    s.key = EMPTY_KEY;
    for (j = y0; j < y1; j++) {
        const size_t row = (size_t)(j - y0) * (size_t)w;
        const gr_real sy = gb->sy__private[j - y0];
        for (i = 0; i < w; i++) {
            const size_t p = row + (size_t)i;
            const uint64_t key = gb->key__private[p];
            gr_real sx, nd, inv, u, v, z;
            gr_vec3 nrm;
            if (key == EMPTY_KEY) {
                gb->pos[p] = zero;
                gb->nrm[p] = zero;
                gb->depth[p] = inf;
                gb->u[p] = GR_R(0.0);
                gb->v[p] = GR_R(0.0);
                gb->id[p] = GR_GB_NO_ID;
                gb->what[p] = GR_GB_NONE;
                gb->flags[p] = 0;
                gb->mesh[p] = 0;
                continue;
            }
            if (key != s.key) {
                setup_tri(meshes, key, &s);
            }
            sx = gb->sx__private[i];
            /* Cramer's rule on V0 + u E1 + v E2 = z d, d = (sx, sy, 1). */
            nd = ((s.n.x * sx) + (s.n.y * sy)) + s.n.z;
            inv = GR_R(1.0) / nd;
            u = (((s.a.x * sx) + (s.a.y * sy)) + s.a.z) * inv;
            v = (((s.b.x * sx) + (s.b.y * sy)) + s.b.z) * inv;
            z = s.c0 * inv;
            gb->depth[p] = z;
            gb->u[p] = u;
            gb->v[p] = v;
            /* The point of the pixel's camera ray (gr_camera_ray's sum, not
             * normalised) at depth z: in exact arithmetic the perspective-
             * correct mix P0 + u (P1 - P0) + v (P2 - P0), but without its
             * cancellation when the vertices are far from the point (huge
             * or clipped triangles), and on the ray the ray caster casts. */
            gb->pos[p] = gr_v3_madd(fr->cam.pos, gr_v3_madd(gr_v3_madd(fr->cam.fwd, fr->cam.right, sx), fr->cam.up, sy), z);
            if (s.smooth) {
                gr_real l2;
                nrm = gr_v3_madd(gr_v3_madd(s.n0, s.dn1, u), s.dn2, v);
                l2 = gr_v3_dot(nrm, nrm);
                /* gr_v3_normalize's arithmetic, with the root inline. */
                nrm = (l2 > GR_R(0.0)) ? gr_v3_scale(nrm, GR_R(1.0) / SQRTF(l2)) : flat_normal(meshes, &s);
            } else {
                nrm = s.flat;
            }
            gb->nrm[p] = nrm;
            gb->id[p] = s.id;
            gb->what[p] = s.what;
            gb->flags[p] = s.flags;
            gb->mesh[p] = s.mesh;
        }
    }
}

/* Bytes per pixel and the array order (widest alignment first, so each
 * array starts aligned when mem is 8-aligned). */
#define PIXEL_BYTES (8u + 12u + 12u + 4u + 4u + 4u + 4u + 2u + 1u + 1u)

size_t gr_gbuffer_size(int width, int rows)
{
    uint64_t n;
    if (width < 1 || rows < 1 || width > GR_RASTER_MAX_SIZE || rows > GR_RASTER_MAX_SIZE) {
        return 0;
    }
    n = ((uint64_t)width * (uint64_t)rows * PIXEL_BYTES) + (4u * ((uint64_t)width + (uint64_t)rows));
    if (n > (uint64_t)SIZE_MAX) {
        return 0;
    }
    return (size_t)n;
}

gr_status gr_gbuffer_init(gr_gbuffer *gb, int width, int rows, void *mem, size_t size, gr_error *err)
{
    size_t need = gr_gbuffer_size(width, rows), n;
    unsigned char *p = (unsigned char *)mem;
    if (gb == NULL || mem == NULL) {
        return gr_error_set(err, GR_EINVAL, "gbuffer: no G-buffer or memory given");
    }
    if (need == 0) {
        return gr_error_set(err, GR_EINVAL, "gbuffer: %d x %d outside 1..%d a side (or too big)", width,
                            rows, GR_RASTER_MAX_SIZE);
    }
    if (((uintptr_t)mem & 7u) != 0) {
        return gr_error_set(err, GR_EINVAL, "gbuffer: memory not aligned to 8 bytes");
    }
    if (size < need) {
        return gr_error_set(err, GR_EINVAL, "gbuffer: %zu bytes given, %zu needed", size, need);
    }
    n = (size_t)width * (size_t)rows;
    gb->width = width;
    gb->rows = rows;
    gb->y0 = 0;
    gb->y1 = 0;
    gb->key__private = (uint64_t *)(void *)p;
    p += n * 8u;
    gb->pos = (gr_vec3 *)(void *)p;
    p += n * sizeof(gr_vec3);
    gb->nrm = (gr_vec3 *)(void *)p;
    p += n * sizeof(gr_vec3);
    gb->depth = (gr_real *)(void *)p;
    p += n * 4u;
    gb->u = (gr_real *)(void *)p;
    p += n * 4u;
    gb->v = (gr_real *)(void *)p;
    p += n * 4u;
    gb->id = (uint32_t *)(void *)p;
    p += n * 4u;
    gb->sx__private = (gr_real *)(void *)p;
    p += (size_t)width * 4u;
    gb->sy__private = (gr_real *)(void *)p;
    p += (size_t)rows * 4u;
    gb->mesh = (uint16_t *)(void *)p;
    p += n * 2u;
    gb->what = p;
    p += n;
    gb->flags = p;
    return GR_OK;
}
GR_STATIC_ASSERT(sizeof(gr_vec3) == 12, vec3_is_12_bytes);

/* The camera's slope at image point px (x) or py (y): the very expressions
 * of gr_camera_ray, so rasterizer and ray caster mean the same centre. */
static gr_real slope_x(const gr_camera *cam, gr_real px)
{
    return ((GR_R(2.0) * px / (gr_real)cam->width) - GR_R(1.0)) * cam->aspect * cam->tan_half_h;
}
static gr_real slope_y(const gr_camera *cam, gr_real py)
{
    return (GR_R(1.0) - (GR_R(2.0) * py / (gr_real)cam->height)) * cam->tan_half_h;
}

/* The checks of gr_raster_band, then the band cleared and its slopes and
 * target *bd set up for rows [y0, y1). */
static gr_status band_begin(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                            int y0, int y1, gr_gbuffer *gb, band *bd, gr_error *err)
{
    gr_status st;
    size_t k, n;
    int i;
    if (gb == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no G-buffer given");
    }
    st = check_args(fr, meshes, n_meshes, y0, y1, err);
    if (st != GR_OK) {
        return st;
    }
    if (gb->width != fr->cam.width || y1 - y0 > gb->rows) {
        return gr_error_set(err, GR_EINVAL, "raster: G-buffer %d wide with %d rows; band needs %d x %d",
                            gb->width, gb->rows, fr->cam.width, y1 - y0);
    }
    n = (size_t)(y1 - y0) * (size_t)gb->width;
    for (k = 0; k < n; k++) {
        gb->depth[k] = GR_R(0.0);
        gb->key__private[k] = EMPTY_KEY;
    }
    for (i = 0; i < gb->width; i++) {
        gb->sx__private[i] = slope_x(&fr->cam, (gr_real)i + GR_R(0.5));
    }
    for (i = y0; i < y1; i++) {
        gb->sy__private[i - y0] = slope_y(&fr->cam, (gr_real)i + GR_R(0.5));
    }
    bd->width = gb->width;
    bd->y0 = y0;
    bd->y1 = y1;
    bd->sx = gb->sx__private;
    bd->sy = gb->sy__private;
    bd->zb = gb->depth; /* holds 1/z until the resolve writes z */
    bd->kb = gb->key__private;
    bd->cnt = NULL;
    return GR_OK;
}

gr_status gr_raster_band(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                         int y0, int y1, gr_gbuffer *gb, gr_error *err)
{
    band b;
    int i;
    gr_status st = band_begin(fr, meshes, n_meshes, y0, y1, gb, &b, err);
    if (st != GR_OK) {
        return st;
    }
    if (y1 > y0) {
        for (i = 0; i < n_meshes; i++) {
            raster_mesh(fr, &b, &meshes[i], (uint32_t)i);
        }
    }
    resolve(fr, meshes, y0, y1, gb);
    gb->y0 = y0;
    gb->y1 = y1;
    return GR_OK;
}

/* ---- per-frame binning ----------------------------------------------------- */

/* Where triangle t of rm goes: 0 nowhere (it draws nothing in any band),
 * 1 bands [*ba, *bb] (at most two), 2 the tall list. The test for 1 is
 * centre_box's against the whole image, so a band gets the triangle exactly
 * when gr_raster_band's box test would pass it; clipped triangles get their
 * extent only after clipping, so they are tall (conservative: a band they
 * miss draws nothing of them). Skips only what raster_one skips. */
static int bin_of(const gr_raster_frame *fr, const gr_raster_mesh *rm, uint32_t t, uint64_t recip,
                  int *ba, int *bb)
{
    const uint32_t *ix = rm->mesh->idx + ((size_t)t * 3u);
    const uint32_t nv = rm->mesh->n_verts;
    const gr_raster_vertex *v0, *v1, *v2;
    int32_t xmin, xmax, ymin, ymax;
    int ya, yb;
    uint32_t any;
    if (ix[0] >= nv || ix[1] >= nv || ix[2] >= nv) {
        return 0;
    }
    v0 = &rm->xf[ix[0]];
    v1 = &rm->xf[ix[1]];
    v2 = &rm->xf[ix[2]];
    any = v0->clip | v1->clip | v2->clip;
    if (any != 0) {
        if ((v0->clip & v1->clip & v2->clip) != 0 || (any & CLIP_BAD) != 0) {
            return 0;
        }
        return 2;
    }
    /* centre_box against the whole image, written out: this runs for
     * every triangle twice a frame. */
    xmin = xmax = v0->fx;
    ymin = ymax = v0->fy;
    if (v1->fx < xmin) xmin = v1->fx;
    if (v1->fx > xmax) xmax = v1->fx;
    if (v2->fx < xmin) xmin = v2->fx;
    if (v2->fx > xmax) xmax = v2->fx;
    if (v1->fy < ymin) ymin = v1->fy;
    if (v1->fy > ymax) ymax = v1->fy;
    if (v2->fy < ymin) ymin = v2->fy;
    if (v2->fy > ymax) ymax = v2->fy;
    ya = floor_centre(ymin - 1) + 1;
    yb = floor_centre(ymax);
    if (ya < 0) ya = 0;
    if (yb > fr->cam.height - 1) yb = fr->cam.height - 1;
    if (ya > yb || floor_centre(xmax) < 0 || floor_centre(xmin - 1) + 1 > fr->cam.width - 1) {
        return 0;
    }
    /* row / band_rows by the rounded-up reciprocal: exact for rows and
     * band_rows below 2^14 (the error term stays below 2^28 / 2^32), and
     * no integer division in the loop. */
    *ba = (int)(((uint64_t)(uint32_t)ya * recip) >> 32);
    *bb = (int)(((uint64_t)(uint32_t)yb * recip) >> 32);
    return (*bb - *ba > 1) ? 2 : 1;
}

/* gr_raster_bin's code of a triangle that goes nowhere (cells are fewer
 * than 2^31, so no cell's code reaches it). */
#define SKIP_CODE UINT32_MAX

size_t gr_raster_bin_size(int height, int band_rows, int n_meshes, uint64_t n_tris)
{
    uint64_t n_bands, n;
    if (height < 1 || height > GR_RASTER_MAX_SIZE || band_rows < 1 || band_rows > GR_RASTER_MAX_SIZE
        || n_meshes < 0 || n_meshes > GR_RASTER_MAX_MESHES || n_tris >= ((uint64_t)1 << 31)) {
        return 0;
    }
    n_bands = ((uint64_t)height + (uint64_t)band_rows - 1u) / (uint64_t)band_rows;
    /* Offsets of every (band or tall list, mesh) cell and one past the
     * end; two entries a triangle at most (see gr_raster_bins); and a
     * scratch code a triangle, so the triangles are classified once. */
    n = (4u * (((n_bands + 1u) * (uint64_t)n_meshes) + 1u)) + (12u * n_tris);
    if (n > (uint64_t)SIZE_MAX) {
        return 0;
    }
    return (size_t)n;
}

gr_status gr_raster_bin(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                        int band_rows, void *mem, size_t size, gr_raster_bins *bins, gr_error *err)
{
    gr_status st;
    uint64_t total = 0;
    size_t need, cells, c;
    uint32_t *off, *tri, *code;
    uint64_t recip, q;
    int m, n_bands;
    if (bins == NULL || mem == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no bins or memory given");
    }
    if (((uintptr_t)mem & 3u) != 0) {
        return gr_error_set(err, GR_EINVAL, "raster: bin memory not aligned to 4 bytes");
    }
    st = check_args(fr, meshes, n_meshes, 0, (fr != NULL) ? fr->cam.height : 0, err);
    if (st != GR_OK) {
        return st;
    }
    for (m = 0; m < n_meshes; m++) {
        total += meshes[m].mesh->n_tris;
    }
    need = gr_raster_bin_size(fr->cam.height, band_rows, n_meshes, total);
    if (need == 0 || size < need) {
        return gr_error_set(err, GR_EINVAL, "raster: bins of %d rows for %d meshes: %zu bytes given, "
                            "%zu needed (0: out of range)", band_rows, n_meshes, size, need);
    }
    n_bands = (fr->cam.height + band_rows - 1) / band_rows;
    /* ceil(2^32 / band_rows), by a 32-bit division (no int64 division, as
     * everywhere here). */
    recip = (uint64_t)(UINT32_MAX / (uint32_t)band_rows) + 1u;
    cells = (size_t)(n_bands + 1) * (size_t)n_meshes;
    off = (uint32_t *)mem;
    tri = off + cells + 1u;
    /* A counting sort: classify and count per cell into off[c + 1], prefix
     * sums (off[c] is then where cell c starts), fill advancing off[c]
     * (then the end of c) from the saved codes, and shift back by one.
     * Each cell lists its triangles in increasing index order. */
    for (c = 0; c <= cells; c++) {
        off[c] = 0;
    }
    code = tri + (2u * (size_t)total);
    for (m = 0, q = 0; m < n_meshes; m++) {
        const uint32_t nt = meshes[m].mesh->n_tris;
        const size_t ct = ((size_t)n_bands * (size_t)n_meshes) + (size_t)m;
        uint32_t t;
        for (t = 0; t < nt; t++, q++) {
            int ba = 0, bb = 0, k = bin_of(fr, &meshes[m], t, recip, &ba, &bb);
            /* The cell of the first band, and one bit for a second band;
             * the fill pass reads this instead of classifying again. */
            if (k == 2) {
                code[q] = (uint32_t)ct << 1;
                off[ct + 1u]++;
            } else if (k == 1) {
                const size_t c0 = ((size_t)ba * (size_t)n_meshes) + (size_t)m;
                code[q] = ((uint32_t)c0 << 1) | (uint32_t)(bb - ba);
                off[c0 + 1u]++;
                if (bb > ba) {
                    off[c0 + (size_t)n_meshes + 1u]++;
                }
            } else {
                code[q] = SKIP_CODE;
            }
        }
    }
    for (c = 0; c < cells; c++) {
        off[c + 1u] += off[c];
    }
    for (m = 0, q = 0; m < n_meshes; m++) {
        const uint32_t nt = meshes[m].mesh->n_tris;
        uint32_t t;
        for (t = 0; t < nt; t++, q++) {
            const uint32_t cd = code[q];
            if (cd != SKIP_CODE) {
                const size_t c0 = (size_t)(cd >> 1);
                tri[off[c0]++] = t;
                if ((cd & 1u) != 0) {
                    tri[off[c0 + (size_t)n_meshes]++] = t;
                }
            }
        }
    }
    for (c = cells; c > 0; c--) {
        off[c] = off[c - 1u];
    }
    off[0] = 0;
    bins->band_rows = band_rows;
    bins->n_bands = n_bands;
    bins->n_meshes = n_meshes;
    bins->height = fr->cam.height;
    bins->n_entries = off[cells];
    bins->off__private = off;
    bins->tri__private = tri;
    return GR_OK;
}

gr_status gr_raster_band_binned(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                int n_meshes, const gr_raster_bins *bins, int band_index,
                                gr_gbuffer *gb, gr_error *err)
{
    band b;
    gr_status st;
    int i, y0, y1;
    if (bins == NULL || fr == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no bins or frame given");
    }
    if (bins->n_meshes != n_meshes || bins->height != fr->cam.height || bins->band_rows < 1) {
        return gr_error_set(err, GR_EINVAL, "raster: bins of %d meshes, height %d; given %d, %d",
                            bins->n_meshes, bins->height, n_meshes, fr->cam.height);
    }
    if (band_index < 0 || band_index >= bins->n_bands) {
        return gr_error_set(err, GR_EINVAL, "raster: band %d outside [0, %d)", band_index,
                            bins->n_bands);
    }
    y0 = band_index * bins->band_rows;
    y1 = (bins->height - y0 > bins->band_rows) ? y0 + bins->band_rows : bins->height;
    st = band_begin(fr, meshes, n_meshes, y0, y1, gb, &b, err);
    if (st != GR_OK) {
        return st;
    }
    for (i = 0; i < n_meshes; i++) {
        const uint32_t *off = bins->off__private;
        const size_t c = ((size_t)band_index * (size_t)n_meshes) + (size_t)i;
        const size_t ct = ((size_t)bins->n_bands * (size_t)n_meshes) + (size_t)i;
        raster_list(fr, &b, &meshes[i], (uint32_t)i, bins->tri__private + off[c], off[c + 1u] - off[c]);
        raster_list(fr, &b, &meshes[i], (uint32_t)i, bins->tri__private + off[ct],
                    off[ct + 1u] - off[ct]);
    }
    resolve(fr, meshes, y0, y1, gb);
    gb->y0 = y0;
    gb->y1 = y1;
    return GR_OK;
}

gr_status gr_raster_overdraw(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                             int y0, int y1, uint32_t *counts, gr_error *err)
{
    gr_status st;
    band b;
    int i;
    if (counts == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no counts given");
    }
    st = check_args(fr, meshes, n_meshes, y0, y1, err);
    if (st != GR_OK) {
        return st;
    }
    b.width = fr->cam.width;
    b.y0 = y0;
    b.y1 = y1;
    b.sx = NULL;
    b.sy = NULL;
    b.zb = NULL;
    b.kb = NULL;
    b.cnt = counts;
    if (y1 > y0) {
        for (i = 0; i < n_meshes; i++) {
            raster_mesh(fr, &b, &meshes[i], (uint32_t)i);
        }
    }
    return GR_OK;
}
