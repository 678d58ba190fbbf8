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
 *     three linear inequalities E_e(i) >= t_e: narrow triangles test every
 *     centre of the box row; wider ones start from a float
 *     estimate of the crossing and walk to the answer with the same
 *     integer test (first_in, last_in). Either way the integers alone
 *     decide, so the span is exact and the same everywhere; no float ever
 *     decides coverage, and there is no int64 division. The edges are
 *     plain scalars (most triangles are far, sub-pixel tall grid triangles
 *     whose whole cost is this setup), and narrow boxes test every centre
 *     of the row without data-dependent branches.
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
 *     result is independent of the order triangles arrive in. The plane
 *     is computed on a triangle's first covered span only.
 *  5. Resolve: each covered pixel's triangle is intersected with the
 *     pixel's camera ray in closed form (Cramer's rule on
 *     V0 + u E1 + v E2 = z d): u = d.(E2 x V0) / d.N, v = d.(V0 x E1) / d.N,
 *     z = V0.N / d.N. These are the perspective-correct barycentrics (the
 *     ratios of affine functions of the screen position, i.e. attribute/w
 *     over 1/w), computed in float from the unrounded vertices, so the
 *     position and normal agree with ray casting to float precision; only
 *     coverage uses the rounded vertices. The resolve walks runs of
 *     pixels showing one triangle (set up once per run).
 *  6. Binning (gr_raster_bin, optional, once per frame): a counting sort
 *     of the triangles by the bands their centre rows touch; triangles
 *     with an outcode are clipped there, once, and binned by the clipped
 *     polygon (so a band never clips a triangle that misses it).
 *
 * Vector paths (GR_RASTER_SSE, on where the compiler targets SSE2, i.e.
 * every x86-64): the transform, the depth test of spans and the resolve
 * run four vertices or pixels at a time through SSE2 intrinsics. Every
 * lane performs the scalar code's operations in its order, and SSE's +,
 * -, *, /, sqrt, compares, min and max are the IEEE operations lane by
 * lane, so the bits are those of the plain C path that every other target
 * runs (the tests compare the transform lane against the scalar loop and
 * the G-buffer against the closed form; the golden images are the same
 * with -DGR_RASTER_SSE=0 and on aarch64).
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

/* GR_RASTER_SSE: 1 runs the transform, the span depth test, the resolve
 * and parts of the binning four at a time with SSE2 (the x86-64 baseline),
 * whose +, -, *, /, sqrt, compares, min and max are the IEEE operations
 * lane by lane: the very bits of the scalar code, which is what every
 * other target runs (and what -DGR_RASTER_SSE=0 forces, to compare).
 * Needs the hardware square root. */
#ifndef GR_RASTER_SSE
#if defined(__SSE2__) && GR_HW_SQRT
#define GR_RASTER_SSE 1
#else
#define GR_RASTER_SSE 0
#endif
#endif
#if GR_RASTER_SSE
#include <emmintrin.h>
#endif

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

/* Boxes narrower than this many pixels find each row's span by testing
 * every centre of the box row against the three edges instead of
 * estimating the crossings: cheaper for the small triangles of a fine
 * grid; the result is the same integers. */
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

#if GR_RASTER_SSE
GR_STATIC_ASSERT(sizeof(gr_raster_vertex) == 24, raster_vertex_is_24_bytes);

/* A signed 0 or bit, per lane, where mask is all ones. */
static __m128i lane_bit(__m128 mask, uint32_t bit)
{
    return _mm_and_si128(_mm_castps_si128(mask), _mm_set1_epi32((int)bit));
}

/* round(256 p) half away from zero, per lane (to_fixed). */
static __m128i to_fixed4(__m128 p)
{
    const __m128 v = _mm_mul_ps(p, _mm_set1_ps((gr_real)ONE));
    const __m128 pos = _mm_cmpge_ps(v, _mm_setzero_ps());
    const __m128 half = _mm_or_ps(_mm_and_ps(pos, _mm_set1_ps(GR_R(0.5))),
                                  _mm_andnot_ps(pos, _mm_set1_ps(GR_R(-0.5))));
    return _mm_cvttps_epi32(_mm_add_ps(v, half));
}

/* Vertices verts[0 .. 4 m) into out: gr_raster_transform's operations in
 * its order, one lane a vertex (SSE's +, *, / and compares are the scalar
 * IEEE operations per lane; max and min are clampg exactly, NaN
 * included), so the bits are the scalar loop's. */
static void transform4(const gr_raster_frame *fr, const gr_vec3 *verts, uint32_t m,
                       gr_raster_vertex *out)
{
    const gr_real lim = GR_RASTER_MAX_COORD;
    const __m128 cpx = _mm_set1_ps(fr->cam.pos.x), cpy = _mm_set1_ps(fr->cam.pos.y);
    const __m128 cpz = _mm_set1_ps(fr->cam.pos.z);
    const __m128 rx = _mm_set1_ps(fr->cam.right.x), ry = _mm_set1_ps(fr->cam.right.y);
    const __m128 rz = _mm_set1_ps(fr->cam.right.z);
    const __m128 ux = _mm_set1_ps(fr->cam.up.x), uy = _mm_set1_ps(fr->cam.up.y);
    const __m128 uz = _mm_set1_ps(fr->cam.up.z);
    const __m128 fx = _mm_set1_ps(fr->cam.fwd.x), fy = _mm_set1_ps(fr->cam.fwd.y);
    const __m128 fz = _mm_set1_ps(fr->cam.fwd.z);
    const __m128 lo = _mm_set1_ps(-lim), hi = _mm_set1_ps(lim), zero = _mm_setzero_ps();
    const __m128 g = _mm_set1_ps((gr_real)GR_RASTER_GUARD), nr = _mm_set1_ps(fr->near);
    const __m128 kx = _mm_set1_ps(fr->kx), ky = _mm_set1_ps(fr->ky);
    const __m128 cx = _mm_set1_ps(fr->cx), cy = _mm_set1_ps(fr->cy);
    const __m128 xlo = _mm_set1_ps(fr->xlo), xhi = _mm_set1_ps(fr->xhi);
    const __m128 ylo = _mm_set1_ps(fr->ylo), yhi = _mm_set1_ps(fr->yhi);
    const __m128 one = _mm_set1_ps(GR_R(1.0));
    uint32_t c;
    for (c = 0; c < m; c++, verts += 4, out += 4) {
        const __m128 dx = _mm_sub_ps(_mm_setr_ps(verts[0].x, verts[1].x, verts[2].x, verts[3].x), cpx);
        const __m128 dy = _mm_sub_ps(_mm_setr_ps(verts[0].y, verts[1].y, verts[2].y, verts[3].y), cpy);
        const __m128 dz = _mm_sub_ps(_mm_setr_ps(verts[0].z, verts[1].z, verts[2].z, verts[3].z), cpz);
        const __m128 x = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, rx), _mm_mul_ps(dy, ry)), _mm_mul_ps(dz, rz));
        const __m128 y = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, ux), _mm_mul_ps(dy, uy)), _mm_mul_ps(dz, uz));
        const __m128 z = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, fx), _mm_mul_ps(dy, fy)), _mm_mul_ps(dz, fz));
        /* In range (NaN fails every compare). */
        const __m128 ok = _mm_and_ps(
            _mm_and_ps(_mm_and_ps(_mm_cmple_ps(x, hi), _mm_cmpge_ps(x, lo)),
                       _mm_and_ps(_mm_cmple_ps(y, hi), _mm_cmpge_ps(y, lo))),
            _mm_and_ps(_mm_cmple_ps(z, hi), _mm_cmpge_ps(z, lo)));
        const __m128 gz = _mm_mul_ps(g, z), kxx = _mm_mul_ps(kx, x), kyy = _mm_mul_ps(ky, y);
        __m128i code = lane_bit(_mm_cmplt_ps(_mm_sub_ps(z, nr), zero), CLIP_NEAR);
        __m128i fxi, fyi, in;
        __m128 inv, a, b, e, ci, fxs, fys;
        unsigned char *ob = (unsigned char *)(void *)out;
        code = _mm_or_si128(code, lane_bit(_mm_cmplt_ps(_mm_add_ps(kxx, gz), zero), CLIP_LEFT));
        code = _mm_or_si128(code, lane_bit(_mm_cmplt_ps(_mm_sub_ps(gz, kxx), zero), CLIP_RIGHT));
        code = _mm_or_si128(code, lane_bit(_mm_cmplt_ps(_mm_sub_ps(gz, kyy), zero), CLIP_TOP));
        code = _mm_or_si128(code, lane_bit(_mm_cmplt_ps(_mm_add_ps(kyy, gz), zero), CLIP_BOTTOM));
        /* Out of range: CLIP_BAD alone. */
        code = _mm_or_si128(_mm_and_si128(_mm_castps_si128(ok), code),
                            _mm_andnot_si128(_mm_castps_si128(ok), _mm_set1_epi32((int)CLIP_BAD)));
        /* project(): computed for every lane, kept where the code is 0. */
        inv = _mm_div_ps(one, z);
        fxi = to_fixed4(_mm_min_ps(_mm_max_ps(_mm_add_ps(cx, _mm_mul_ps(kxx, inv)), xlo), xhi));
        fyi = to_fixed4(_mm_min_ps(_mm_max_ps(_mm_sub_ps(cy, _mm_mul_ps(kyy, inv)), ylo), yhi));
        in = _mm_cmpeq_epi32(code, _mm_setzero_si128());
        fxs = _mm_castsi128_ps(_mm_and_si128(in, fxi));
        fys = _mm_castsi128_ps(_mm_and_si128(in, fyi));
        ci = _mm_castsi128_ps(code);
        /* Four 24-byte records: x y z fx | fy clip x y | z fx fy clip. */
        a = _mm_unpacklo_ps(x, y);
        b = _mm_unpacklo_ps(z, fxs);
        e = _mm_unpacklo_ps(fys, ci);
        /* (Through the bytes of out: 16-byte stores across records.) */
        _mm_storeu_ps((float *)(void *)ob, _mm_movelh_ps(a, b));
        _mm_storeu_ps((float *)(void *)(ob + 16), _mm_shuffle_ps(e, a, _MM_SHUFFLE(3, 2, 1, 0)));
        _mm_storeu_ps((float *)(void *)(ob + 32), _mm_movehl_ps(e, b));
        a = _mm_unpackhi_ps(x, y);
        b = _mm_unpackhi_ps(z, fxs);
        e = _mm_unpackhi_ps(fys, ci);
        _mm_storeu_ps((float *)(void *)(ob + 48), _mm_movelh_ps(a, b));
        _mm_storeu_ps((float *)(void *)(ob + 64), _mm_shuffle_ps(e, a, _MM_SHUFFLE(3, 2, 1, 0)));
        _mm_storeu_ps((float *)(void *)(ob + 80), _mm_movehl_ps(e, b));
    }
}
#endif

void gr_raster_transform(const gr_raster_frame *fr, const gr_vec3 *verts, uint32_t n,
                         gr_raster_vertex *out)
{
    uint32_t k = 0;
    const gr_real lim = GR_RASTER_MAX_COORD;
    gr_vec3 cp, r, u, f;
    gr_real cx, cy, kx, ky, xlo, xhi, ylo, yhi;
    if (fr == NULL || verts == NULL || out == NULL) {
        return;
    }
    /* The frame's constants in locals: the stores through out could
     * otherwise alias *fr for the compiler, which then reloads them per
     * vertex. The arithmetic is gr_v3_sub and gr_v3_dot's, in their
     * order. */
    cx = fr->cx;
    cy = fr->cy;
    kx = fr->kx;
    ky = fr->ky;
    xlo = fr->xlo;
    xhi = fr->xhi;
    ylo = fr->ylo;
    yhi = fr->yhi;
    cp = fr->cam.pos;
    r = fr->cam.right;
    u = fr->cam.up;
    f = fr->cam.fwd;
#if GR_RASTER_SSE
    if (n >= 4) {
        transform4(fr, verts, n >> 2, out);
        k = n & ~3u;
    }
#endif
    for (; k < n; k++) {
        const gr_real dx = verts[k].x - cp.x, dy = verts[k].y - cp.y, dz = verts[k].z - cp.z;
        const gr_real x = ((dx * r.x) + (dy * r.y)) + (dz * r.z);
        const gr_real y = ((dx * u.x) + (dy * u.y)) + (dz * u.z);
        const gr_real z = ((dx * f.x) + (dy * f.y)) + (dz * f.z);
        gr_raster_vertex *o = &out[k];
        uint32_t clip;
        o->x = x;
        o->y = y;
        o->z = z;
        o->fx = 0;
        o->fy = 0;
        /* Negated tests: NaN fails them. Infinite or huge coordinates would
         * overflow the clip arithmetic, so such vertices drop their
         * triangles. */
        if (!((x <= lim) & (x >= -lim) & (y <= lim) & (y >= -lim) & (z <= lim) & (z >= -lim))) {
            o->clip = CLIP_BAD;
            continue;
        }
        clip = outcode(fr, x, y, z);
        o->clip = clip;
        if (clip == 0) {
            /* project(), written out with the frame's constants in
             * registers. */
            const gr_real inv = GR_R(1.0) / z;
            o->fx = to_fixed(clampg(cx + ((kx * x) * inv), xlo, xhi));
            o->fy = to_fixed(clampg(cy - ((ky * y) * inv), ylo, yhi));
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

/* 1/z at a pixel = qx sx + (qy sy + qz), of the view-space triangle
 * (v0, v1, v2). Computed on the triangle's first covered span (state 0
 * until then, 1 valid, -1 edge-on or not finite: draws nothing), because
 * many far grid triangles that reach scan conversion cover no centre and
 * never need it; the value is a function of the triangle alone, so when it
 * is computed changes nothing. */
typedef struct dplane {
    gr_real qx, qy, qz;
    int state;
    const gr_raster_vertex *v0, *v1, *v2;
} dplane;

static int depth_plane(dplane *q);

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

#if GR_RASTER_SSE
/* The depth test of draw_span on pixels lo, lo + 1, ... four at a time
 * while no lane ties (an exact tie needs the key order: the scalar loop
 * takes it, and the rest): the same w per lane (one product, one sum), and
 * the nearer depth is the larger, which is max. Returns the first pixel
 * not done. */
static int depth_test4(gr_real *zr, uint64_t *kr, const gr_real *sx, gr_real qx, gr_real rq,
                       uint64_t key, int lo, int hi)
{
    const __m128 qx4 = _mm_set1_ps(qx), rq4 = _mm_set1_ps(rq);
    const __m128i key2 = _mm_set1_epi64x((long long)key);
    int i;
    for (i = lo; i + 3 <= hi; i += 4) {
        const __m128 w = _mm_add_ps(_mm_mul_ps(qx4, _mm_loadu_ps(sx + i)), rq4);
        const __m128 z = _mm_loadu_ps(zr + i);
        const __m128 tie = _mm_and_ps(_mm_cmpeq_ps(w, z), _mm_cmpgt_ps(w, _mm_setzero_ps()));
        const __m128 gt = _mm_cmpgt_ps(w, z);
        if (_mm_movemask_ps(tie) != 0) {
            break;
        }
        if (_mm_movemask_ps(gt) != 0) {
            const __m128i m = _mm_castps_si128(gt);
            const __m128i m0 = _mm_unpacklo_epi32(m, m), m1 = _mm_unpackhi_epi32(m, m);
            __m128i *k0 = (__m128i *)(void *)(kr + i), *k1 = (__m128i *)(void *)(kr + i + 2);
            const __m128i o0 = _mm_loadu_si128(k0), o1 = _mm_loadu_si128(k1);
            _mm_storeu_ps(zr + i, _mm_max_ps(w, z));
            _mm_storeu_si128(k0, _mm_or_si128(_mm_and_si128(m0, key2), _mm_andnot_si128(m0, o0)));
            _mm_storeu_si128(k1, _mm_or_si128(_mm_and_si128(m1, key2), _mm_andnot_si128(m1, o1)));
        }
    }
    return i;
}
#endif

/* Draws the covered span [lo, hi] of band row j: the depth test (or the
 * overdraw count). Returns 0 when the triangle's depth plane turns out
 * unusable (it then draws nothing at all: this is its first span). */
static int draw_span(const band *b, dplane *q, uint64_t key, int j, int lo, int hi)
{
    const size_t row = (size_t)(j - b->y0) * (size_t)b->width;
    int i;
    if (q->state <= 0) {
        if (q->state == 0) {
            q->state = depth_plane(q) ? 1 : -1;
        }
        if (q->state < 0) {
            return 0;
        }
    }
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
#if GR_RASTER_SSE
        i = (hi - lo >= 3) ? depth_test4(zr, kr, sx, qx, rq, key, lo, hi) : lo;
        for (; i <= hi; i++) {
#else
        for (i = lo; i <= hi; i++) {
#endif
            const gr_real w = (qx * sx[i]) + rq;
            /* Nearer (larger 1/z), or an exact tie and a smaller key; NaN
             * or non-positive w never enters. The outcome is coherent
             * along a span (a triangle in front wins all of it), so the
             * branch predicts well, and the key is read only on a tie. */
            if (w > zr[i] || (w == zr[i] && w > GR_R(0.0) && key < kr[i])) {
                zr[i] = w;
                kr[i] = key;
            }
        }
    }
    return 1;
}

/* Narrows [*lo, *hi] to the centres of a row where the edge function
 * E(i) = k + a i is >= t (a wide box: see first_in, last_in). */
static GR_INLINE void clip_span(int64_t k, int64_t a, int64_t t, gr_real ra, int *lo, int *hi)
{
    if (*lo > *hi) {
        return;
    }
    if (a > 0) {
        /* Lower bound: the first i with k + a i >= t. */
        if (k + (a * *lo) < t) {
            *lo = first_in(k, a, t, ra, *lo, *hi);
        }
    } else if (a < 0) {
        /* Upper bound: the last i with k + a i >= t. */
        if (k + (a * *hi) < t) {
            *hi = last_in(k, a, t, ra, *lo, *hi);
        }
    } else if (k < t) {
        *hi = *lo - 1; /* horizontal edge with the row outside */
    }
}

/* Scan-converts one fixed-point triangle inside box (from centre_box) into
 * the band with depth plane q and key. The three edges are plain scalars
 * (not arrays indexed by a loop), which the compiler keeps in registers:
 * this runs for every small far triangle. */
static void raster_tri(const band *b, const int32_t *Xin, const int32_t *Yin, const int *box,
                       dplane *q, uint64_t key)
{
    const int bx0 = box[0], bx1 = box[1];
    const int32_t X0 = Xin[0], Y0 = Yin[0];
    int32_t X1, Y1, X2, Y2;
    int64_t dx0, dy0, dx1, dy1, dx2, dy2, t0, t1, t2, pyc;
    const int64_t area = ((int64_t)(Xin[1] - X0) * (Yin[2] - Y0))
                         - ((int64_t)(Yin[1] - Y0) * (Xin[2] - X0));
    int j;
    if (area == 0) {
        return; /* covers no centre under the top-left rule */
    }
    /* Make the screen winding positive (inside: every E > 0). Swapping two
     * vertices only reverses edges, which negates their functions exactly. */
    if (area > 0) {
        X1 = Xin[1]; Y1 = Yin[1];
        X2 = Xin[2]; Y2 = Yin[2];
    } else {
        X1 = Xin[2]; Y1 = Yin[2];
        X2 = Xin[1]; Y2 = Yin[1];
    }
    /* Edge e runs from vertex e to vertex e + 1 (mod 3):
     * E(X, Y) = dx (Y - Ye) - dy (X - Xe). Along a row E(i) = k + a i with
     * a = -256 dy; from row to row k grows by 256 dx. */
    dx0 = (int64_t)X1 - X0; dy0 = (int64_t)Y1 - Y0;
    dx1 = (int64_t)X2 - X1; dy1 = (int64_t)Y2 - Y1;
    dx2 = (int64_t)X0 - X2; dy2 = (int64_t)Y0 - Y2;
    /* Top-left: the inside is to the right (dy < 0 in y-down screen
     * space) or, horizontal, below (dx > 0): E == 0 counts (t = 0), else
     * E must be >= 1. No branch: which edge is which is random. */
    t0 = (int64_t)!((dy0 < 0) | ((dy0 == 0) & (dx0 > 0)));
    t1 = (int64_t)!((dy1 < 0) | ((dy1 == 0) & (dx1 > 0)));
    t2 = (int64_t)!((dy2 < 0) | ((dy2 == 0) & (dx2 > 0)));
    pyc = ((int64_t)box[2] << SUB) + HALF; /* the first row's centre */
    if (bx1 - bx0 < WALK_MAX) {
        /* A narrow box: test every centre of the row against all three
         * edges and keep the first and last inside (the row's inside is
         * one interval: three monotone half-rows). Without branches but
         * the loop's own: for the many tiny far triangles the
         * data-dependent branches of a search mispredicted more than this
         * costs. r = E - t at the row's first column, so inside is r >= 0. */
        const int64_t pxc = ((int64_t)bx0 << SUB) + HALF;
        const int64_t a0 = -dy0 * ONE, a1 = -dy1 * ONE, a2 = -dy2 * ONE;
        const int64_t s0 = dx0 * ONE, s1 = dx1 * ONE, s2 = dx2 * ONE;
        int64_t r0 = ((dx0 * (pyc - Y0)) - (dy0 * (pxc - X0))) - t0;
        int64_t r1 = ((dx1 * (pyc - Y1)) - (dy1 * (pxc - X1))) - t1;
        int64_t r2 = ((dx2 * (pyc - Y2)) - (dy2 * (pxc - X2))) - t2;
        for (j = box[2]; j <= box[3]; j++, r0 += s0, r1 += s1, r2 += s2) {
            int64_t e0 = r0, e1 = r1, e2 = r2;
            int lo = bx1 + 1, hi = bx0 - 1, i;
            for (i = bx0; i <= bx1; i++, e0 += a0, e1 += a1, e2 += a2) {
                const int in = (e0 | e1 | e2) >= 0; /* every E - t >= 0 */
                const int first = in ? i : bx1 + 1;
                lo = (first < lo) ? first : lo;
                hi = in ? i : hi;
            }
            if (lo <= hi && !draw_span(b, q, key, j, lo, hi)) {
                return;
            }
        }
    } else {
        /* A wide box: each row's bounds from a float estimate of the
         * crossings, corrected by the exact integer test (first_in,
         * last_in); k is E at column 0 of the row. */
        const int64_t a0 = -dy0 * ONE, a1 = -dy1 * ONE, a2 = -dy2 * ONE;
        const int64_t s0 = dx0 * ONE, s1 = dx1 * ONE, s2 = dx2 * ONE;
        /* For the estimate only: never decides. */
        const gr_real ra0 = (dy0 == 0) ? GR_R(0.0) : GR_R(1.0) / (gr_real)a0;
        const gr_real ra1 = (dy1 == 0) ? GR_R(0.0) : GR_R(1.0) / (gr_real)a1;
        const gr_real ra2 = (dy2 == 0) ? GR_R(0.0) : GR_R(1.0) / (gr_real)a2;
        int64_t k0 = (dx0 * (pyc - Y0)) - (dy0 * ((int64_t)HALF - X0));
        int64_t k1 = (dx1 * (pyc - Y1)) - (dy1 * ((int64_t)HALF - X1));
        int64_t k2 = (dx2 * (pyc - Y2)) - (dy2 * ((int64_t)HALF - X2));
        for (j = box[2]; j <= box[3]; j++, k0 += s0, k1 += s1, k2 += s2) {
            int lo = bx0, hi = bx1;
            clip_span(k0, a0, t0, ra0, &lo, &hi);
            clip_span(k1, a1, t1, ra1, &lo, &hi);
            clip_span(k2, a2, t2, ra2, &lo, &hi);
            if (lo <= hi && !draw_span(b, q, key, j, lo, hi)) {
                return;
            }
        }
    }
}

/* x - x is 0 exactly when x is finite (inf - inf and NaN give NaN):
 * inline, for three values at once. */
static int finite3(gr_real a, gr_real b, gr_real c)
{
    return ((a - a) + (b - b)) + (c - c) == GR_R(0.0);
}

/* The depth plane of q's view-space triangle (v0, v1, v2) into q: 0 when
 * the camera lies in its plane (seen edge-on, it covers nothing) or it is
 * not finite. */
static int depth_plane(dplane *q)
{
    const gr_raster_vertex *v0 = q->v0, *v1 = q->v1, *v2 = q->v2;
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
    return finite3(q->qx, q->qy, q->qz);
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

/* A triangle with outcode bits mask clipped against those planes and
 * projected: the convex polygon's vertices X, Y [0 .. n) in fixed point;
 * returns n (below 3: nothing left). One function for the bands and the
 * bins, so both see the same polygon. */
static int clip_project(const gr_raster_frame *fr, const gr_raster_vertex *v0,
                        const gr_raster_vertex *v1, const gr_raster_vertex *v2, uint32_t mask,
                        int32_t *X, int32_t *Y)
{
    cvert p[2][9];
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
                return n;
            }
        }
    }
    for (k = 0; k < n; k++) {
        project(fr, p[cur][k].x, p[cur][k].y, p[cur][k].z, &X[k], &Y[k]);
    }
    return n;
}

/* A triangle with an outcode: clip, project, draw the fan. */
static void raster_clipped(const gr_raster_frame *fr, const band *b, const gr_raster_vertex *v0,
                           const gr_raster_vertex *v1, const gr_raster_vertex *v2, uint32_t mask,
                           dplane *q, uint64_t key)
{
    int32_t X[9], Y[9];
    const int n = clip_project(fr, v0, v1, v2, mask, X, Y);
    int k;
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
    dplane q;
    if (i0 >= nv || i1 >= nv || i2 >= nv) {
        return;
    }
    v0 = &xf[i0];
    v1 = &xf[i1];
    v2 = &xf[i2];
    q.qx = q.qy = q.qz = GR_R(0.0);
    q.state = 0;
    q.v0 = v0;
    q.v1 = v1;
    q.v2 = v2;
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
        /* Overdraw mode checks the plane too (in raster_tri): it counts
         * exactly what a band draws. */
        raster_tri(b, X, Y, box, &q, key);
    } else {
        uint32_t all = v0->clip & v1->clip & v2->clip;
        uint32_t any = v0->clip | v1->clip | v2->clip;
        if (all != 0 || (any & CLIP_BAD) != 0) {
            return; /* wholly outside one plane, or not finite */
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

/* The G-buffer's arrays as separate restrict pointers: gr_gbuffer_init
 * carves them apart, and without that the byte stores (what, flags), which
 * may alias anything, made the compiler reload every pointer per pixel. */
typedef struct gb_out {
    gr_real *GR_RESTRICT pos; /* as floats: x, y, z per pixel */
    gr_real *GR_RESTRICT nrm;
    gr_real *GR_RESTRICT depth;
    gr_real *GR_RESTRICT u;
    gr_real *GR_RESTRICT v;
    uint32_t *GR_RESTRICT id;
    uint8_t *GR_RESTRICT what;
    uint8_t *GR_RESTRICT flags;
    uint16_t *GR_RESTRICT mesh;
} gb_out;

/* What a run of pixels on one row showing one triangle shares: the
 * triangle's setup and the products with the row's slope sy (each the
 * same single product the per-pixel sum would form). */
typedef struct run_const {
    gr_vec3 cp, cf, cr;     /* camera position, fwd, right */
    gr_real ux, uy, uz;     /* up sy: added last to the ray direction, as
                             * gr_camera_ray: (fwd + right sx) + up sy */
    gr_real ny, ay, by;     /* N.y sy, A.y sy, B.y sy */
} run_const;

/* Resolves pixel p (column slope sx) of a run: the reference arithmetic;
 * the vector path below computes exactly this, four pixels at a time. */
static void resolve_px(const gr_raster_mesh *meshes, const tri_setup *s, const run_const *rc,
                       gr_real sx, const gb_out *o, size_t p)
{
    /* Cramer's rule on V0 + u E1 + v E2 = z d, d = (sx, sy, 1). */
    const gr_real inv = GR_R(1.0) / (((s->n.x * sx) + rc->ny) + s->n.z);
    const gr_real u = (((s->a.x * sx) + rc->ay) + s->a.z) * inv;
    const gr_real v = (((s->b.x * sx) + rc->by) + s->b.z) * inv;
    const gr_real z = s->c0 * inv;
    gr_vec3 nv;
    o->depth[p] = z;
    o->u[p] = u;
    o->v[p] = v;
    /* The point of the pixel's camera ray (gr_camera_ray's sum, not
     * normalised) at depth z: in exact arithmetic the perspective-correct
     * mix P0 + u (P1 - P0) + v (P2 - P0), but without its cancellation
     * when the vertices are far from the point (huge or clipped
     * triangles), and on the ray the ray caster casts. */
    o->pos[3u * p] = rc->cp.x + (((rc->cf.x + (rc->cr.x * sx)) + rc->ux) * z);
    o->pos[(3u * p) + 1u] = rc->cp.y + (((rc->cf.y + (rc->cr.y * sx)) + rc->uy) * z);
    o->pos[(3u * p) + 2u] = rc->cp.z + (((rc->cf.z + (rc->cr.z * sx)) + rc->uz) * z);
    if (s->smooth) {
        gr_real l2;
        nv = gr_v3_madd(gr_v3_madd(s->n0, s->dn1, u), s->dn2, v);
        l2 = gr_v3_dot(nv, nv);
        /* gr_v3_normalize's arithmetic, with the root inline. */
        nv = (l2 > GR_R(0.0)) ? gr_v3_scale(nv, GR_R(1.0) / SQRTF(l2)) : flat_normal(meshes, s);
    } else {
        nv = s->flat;
    }
    o->nrm[3u * p] = nv.x;
    o->nrm[(3u * p) + 1u] = nv.y;
    o->nrm[(3u * p) + 2u] = nv.z;
    o->id[p] = s->id;
    o->what[p] = s->what;
    o->flags[p] = s->flags;
    o->mesh[p] = s->mesh;
}

#if GR_RASTER_SSE
/* x, y, z of four pixels (one register each) to the AoS floats
 * out[0 .. 12): x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3. */
static void store_xyz4(gr_real *out, __m128 x, __m128 y, __m128 z)
{
    const __m128 a = _mm_unpacklo_ps(x, y); /* x0 y0 x1 y1 */
    const __m128 b = _mm_unpackhi_ps(x, y); /* x2 y2 x3 y3 */
    const __m128 t0 = _mm_shuffle_ps(z, a, _MM_SHUFFLE(2, 2, 0, 0)); /* z0 z0 x1 x1 */
    const __m128 t1 = _mm_shuffle_ps(a, z, _MM_SHUFFLE(1, 1, 3, 3)); /* y1 y1 z1 z1 */
    const __m128 t2 = _mm_shuffle_ps(z, b, _MM_SHUFFLE(3, 2, 3, 2)); /* z2 z3 x3 y3 */
    _mm_storeu_ps(out, _mm_shuffle_ps(a, t0, _MM_SHUFFLE(2, 0, 1, 0)));
    _mm_storeu_ps(out + 4, _mm_shuffle_ps(t1, b, _MM_SHUFFLE(1, 0, 2, 0)));
    _mm_storeu_ps(out + 8, _mm_shuffle_ps(t2, t2, _MM_SHUFFLE(1, 3, 2, 0)));
}

/* The pixels p .. p + 4 m - 1 of a run, column slopes sxs[0 .. 4 m), four
 * at a time: resolve_px's operations in its order, one lane a pixel (SSE's
 * +, *, / and sqrt are the correctly rounded scalar operations per lane,
 * so the bits are the same). */
static void resolve_px4(const gr_raster_mesh *meshes, const tri_setup *s, const run_const *rc,
                        const gr_real *sxs, int m, const gb_out *o, size_t p)
{
    const __m128 one = _mm_set1_ps(GR_R(1.0));
    const __m128 nx_ = _mm_set1_ps(s->n.x), ny_ = _mm_set1_ps(rc->ny), nz_ = _mm_set1_ps(s->n.z);
    const __m128 ax_ = _mm_set1_ps(s->a.x), ay_ = _mm_set1_ps(rc->ay), az_ = _mm_set1_ps(s->a.z);
    const __m128 bx_ = _mm_set1_ps(s->b.x), by_ = _mm_set1_ps(rc->by), bz_ = _mm_set1_ps(s->b.z);
    const __m128 c0 = _mm_set1_ps(s->c0);
    const __m128 fx = _mm_set1_ps(rc->cf.x), fy = _mm_set1_ps(rc->cf.y), fz = _mm_set1_ps(rc->cf.z);
    const __m128 rx = _mm_set1_ps(rc->cr.x), ry = _mm_set1_ps(rc->cr.y), rz = _mm_set1_ps(rc->cr.z);
    const __m128 ux = _mm_set1_ps(rc->ux), uy = _mm_set1_ps(rc->uy), uz = _mm_set1_ps(rc->uz);
    const __m128 cx = _mm_set1_ps(rc->cp.x), cy = _mm_set1_ps(rc->cp.y), cz = _mm_set1_ps(rc->cp.z);
    const __m128 n0x = _mm_set1_ps(s->n0.x), n0y = _mm_set1_ps(s->n0.y), n0z = _mm_set1_ps(s->n0.z);
    const __m128 d1x = _mm_set1_ps(s->dn1.x), d1y = _mm_set1_ps(s->dn1.y), d1z = _mm_set1_ps(s->dn1.z);
    const __m128 d2x = _mm_set1_ps(s->dn2.x), d2y = _mm_set1_ps(s->dn2.y), d2z = _mm_set1_ps(s->dn2.z);
    const __m128 flx = _mm_set1_ps(s->flat.x), fly = _mm_set1_ps(s->flat.y);
    const __m128 flz = _mm_set1_ps(s->flat.z);
    const __m128i id4 = _mm_set1_epi32((int)s->id);
    const __m128i mesh4 = _mm_set1_epi16((short)s->mesh);
    int c, k;
    for (c = 0; c < m; c++, sxs += 4, p += 4) {
        const __m128 sx = _mm_loadu_ps(sxs);
        /* Cramer's rule, then the point of the pixel's camera ray at z. */
        const __m128 inv = _mm_div_ps(one, _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx_, sx), ny_), nz_));
        const __m128 u = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(ax_, sx), ay_), az_), inv);
        const __m128 v = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(bx_, sx), by_), bz_), inv);
        const __m128 z = _mm_mul_ps(c0, inv);
        _mm_storeu_ps(o->depth + p, z);
        _mm_storeu_ps(o->u + p, u);
        _mm_storeu_ps(o->v + p, v);
        store_xyz4(o->pos + (3u * p),
                   _mm_add_ps(cx, _mm_mul_ps(_mm_add_ps(_mm_add_ps(fx, _mm_mul_ps(rx, sx)), ux), z)),
                   _mm_add_ps(cy, _mm_mul_ps(_mm_add_ps(_mm_add_ps(fy, _mm_mul_ps(ry, sx)), uy), z)),
                   _mm_add_ps(cz, _mm_mul_ps(_mm_add_ps(_mm_add_ps(fz, _mm_mul_ps(rz, sx)), uz), z)));
        if (s->smooth) {
            const __m128 nx = _mm_add_ps(_mm_add_ps(n0x, _mm_mul_ps(d1x, u)), _mm_mul_ps(d2x, v));
            const __m128 ny = _mm_add_ps(_mm_add_ps(n0y, _mm_mul_ps(d1y, u)), _mm_mul_ps(d2y, v));
            const __m128 nz = _mm_add_ps(_mm_add_ps(n0z, _mm_mul_ps(d1z, u)), _mm_mul_ps(d2z, v));
            const __m128 l2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, nx), _mm_mul_ps(ny, ny)),
                                         _mm_mul_ps(nz, nz));
            const __m128 r = _mm_div_ps(one, _mm_sqrt_ps(l2));
            const int ok = _mm_movemask_ps(_mm_cmpgt_ps(l2, _mm_setzero_ps()));
            store_xyz4(o->nrm + (3u * p), _mm_mul_ps(nx, r), _mm_mul_ps(ny, r), _mm_mul_ps(nz, r));
            for (k = 0; ok != 0xf && k < 4; k++) {
                if ((ok & (1 << k)) == 0) {
                    /* The vertex normals cancel: the winding's normal. */
                    const gr_vec3 f = flat_normal(meshes, s);
                    o->nrm[3u * (p + (size_t)k)] = f.x;
                    o->nrm[(3u * (p + (size_t)k)) + 1u] = f.y;
                    o->nrm[(3u * (p + (size_t)k)) + 2u] = f.z;
                }
            }
        } else {
            store_xyz4(o->nrm + (3u * p), flx, fly, flz);
        }
        _mm_storeu_si128((__m128i *)(void *)(o->id + p), id4);
        _mm_storel_epi64((__m128i *)(void *)(o->mesh + p), mesh4);
        /* Four bytes each, written as bytes: a float store at an odd
         * address (what _mm_store_ss compiles to) is undefined behaviour,
         * which gcc's UBSan reports (make sanitize). */
        for (k = 0; k < 4; k++) {
            o->what[p + (size_t)k] = s->what;
            o->flags[p + (size_t)k] = s->flags;
        }
    }
}
#endif

/* Resolves the run of n >= 1 pixels p .. p + n - 1 of a band row that all
 * show triangle s; sxs[0 .. n) are their column slopes. */
static void resolve_run(const gr_raster_mesh *meshes, const tri_setup *s, const run_const *rc,
                        const gr_real *sxs, int n, const gb_out *o, size_t p)
{
    int k = 0;
#if GR_RASTER_SSE
    if (n >= 4) {
        resolve_px4(meshes, s, rc, sxs, n >> 2, o, p);
        k = n & ~3;
    }
#endif
    for (; k < n; k++) {
        resolve_px(meshes, s, rc, sxs[k], o, p + (size_t)k);
    }
}

/* The end of the run of key in keys[.. w) from e: the first index >= e
 * whose key differs, or w. */
static int run_end(const uint64_t *keys, uint64_t key, int e, int w)
{
#if GR_RASTER_SSE
    /* Four keys a step: two 64-bit equalities are two pairs of 32-bit
     * ones, both halves equal. */
    const __m128i k2 = _mm_set1_epi64x((long long)key);
    for (; e + 4 <= w; e += 4) {
        const __m128i a = _mm_cmpeq_epi32(_mm_loadu_si128((const __m128i *)(const void *)(keys + e)), k2);
        const __m128i b = _mm_cmpeq_epi32(_mm_loadu_si128((const __m128i *)(const void *)(keys + e + 2)), k2);
        const __m128i a2 = _mm_and_si128(a, _mm_shuffle_epi32(a, _MM_SHUFFLE(2, 3, 0, 1)));
        const __m128i b2 = _mm_and_si128(b, _mm_shuffle_epi32(b, _MM_SHUFFLE(2, 3, 0, 1)));
        const int m = _mm_movemask_pd(_mm_castsi128_pd(a2)) | (_mm_movemask_pd(_mm_castsi128_pd(b2)) << 2);
        if (m != 0xf) {
            break;
        }
    }
#endif
    while (e < w && keys[e] == key) {
        e++;
    }
    return e;
}

/* Whether the pixel of key is in the subset a partial resolve writes. */
static int in_subset(const gr_raster_subset *sel, uint64_t key)
{
    uint32_t id = 0;
    if (sel->mesh < 0) {
        return 1;
    }
    if (key == EMPTY_KEY || (int)(key & 0xffffu) != sel->mesh) {
        return sel->others != 0;
    }
    id = (uint32_t)(key >> 16);
    return id >= sel->id0 && id < sel->id1;
}

/* Turns the z-buffer's keys into the G-buffer's attributes, a run of
 * pixels showing the same triangle at a time (those of sel only, unless
 * sel is NULL). */
static void resolve(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int y0, int y1,
                    gr_gbuffer *gb, const gr_raster_subset *sel)
{
    const int w = gb->width;
    const gr_real inf = gr_inff();
    const gr_vec3 cu = fr->cam.up;
    const uint64_t *GR_RESTRICT keys = gb->key__private;
    const gr_real *sxs = gb->sx__private;
    gb_out o;
    run_const rc;
    /* Zeroed (static storage) although the first covered pixel always runs
     * setup_tri: the compiler cannot see that. */
    static const tri_setup none;
    tri_setup s = none;
    int i, j;
    o.pos = (gr_real *)(void *)gb->pos;
    o.nrm = (gr_real *)(void *)gb->nrm;
    o.depth = gb->depth;
    o.u = gb->u;
    o.v = gb->v;
    o.id = gb->id;
    o.what = gb->what;
    o.flags = gb->flags;
    o.mesh = gb->mesh;
    rc.cp = fr->cam.pos;
    rc.cf = fr->cam.fwd;
    rc.cr = fr->cam.right;
    s.key = EMPTY_KEY;
    for (j = y0; j < y1; j++) {
        const size_t row = (size_t)(j - y0) * (size_t)w;
        const gr_real sy = gb->sy__private[j - y0];
        rc.ux = cu.x * sy;
        rc.uy = cu.y * sy;
        rc.uz = cu.z * sy;
        for (i = 0; i < w;) {
            const uint64_t key = keys[row + (size_t)i];
            int e = run_end(keys + row, key, i + 1, w), k;
            if (sel != NULL && !in_subset(sel, key)) {
                /* another call's pixels: a run is one key, so skipping
                 * whole runs leaves every written pixel as the full
                 * resolve writes it */
                i = e;
                continue;
            }
            if (key == EMPTY_KEY) {
                for (k = i; k < e; k++) {
                    const size_t p = row + (size_t)k;
                    o.pos[3u * p] = GR_R(0.0);
                    o.pos[(3u * p) + 1u] = GR_R(0.0);
                    o.pos[(3u * p) + 2u] = GR_R(0.0);
                    o.nrm[3u * p] = GR_R(0.0);
                    o.nrm[(3u * p) + 1u] = GR_R(0.0);
                    o.nrm[(3u * p) + 2u] = GR_R(0.0);
                    o.depth[p] = inf;
                    o.u[p] = GR_R(0.0);
                    o.v[p] = GR_R(0.0);
                    o.id[p] = GR_GB_NO_ID;
                    o.what[p] = GR_GB_NONE;
                    o.flags[p] = 0;
                    o.mesh[p] = 0;
                }
            } else {
                if (key != s.key) {
                    setup_tri(meshes, key, &s);
                }
                rc.ny = s.n.y * sy;
                rc.ay = s.a.y * sy;
                rc.by = s.b.y * sy;
                resolve_run(meshes, &s, &rc, sxs + i, e - i, &o, row + (size_t)i);
            }
            i = e;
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
    {
        /* Fills, four a step (the compiler turns each step into vector
         * stores; a plain loop stayed one store a pixel). */
        gr_real *GR_RESTRICT d = gb->depth;
        uint64_t *GR_RESTRICT kk = gb->key__private;
        for (k = 0; k + 4 <= n; k += 4) {
            d[k] = GR_R(0.0);
            d[k + 1] = GR_R(0.0);
            d[k + 2] = GR_R(0.0);
            d[k + 3] = GR_R(0.0);
            kk[k] = EMPTY_KEY;
            kk[k + 1] = EMPTY_KEY;
            kk[k + 2] = EMPTY_KEY;
            kk[k + 3] = EMPTY_KEY;
        }
        for (; k < n; k++) {
            d[k] = GR_R(0.0);
            kk[k] = EMPTY_KEY;
        }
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
    resolve(fr, meshes, y0, y1, gb, NULL);
    gb->y0 = y0;
    gb->y1 = y1;
    return GR_OK;
}

/* ---- per-frame binning ----------------------------------------------------- */

/* Where a triangle whose fixed-point vertices span the box [xmin, xmax] x
 * [ymin, ymax] goes: 0 nowhere (no pixel centre of the image in the box),
 * 1 bands [*ba, *bb] (at most two), 2 the tall list. The test is
 * centre_box's against the whole image, so a band gets the triangle
 * exactly when gr_raster_band's box test would pass it. */
static int bin_box(const gr_raster_frame *fr, int32_t xmin, int32_t xmax, int32_t ymin,
                   int32_t ymax, uint64_t recip, int *ba, int *bb)
{
    int ya = floor_centre(ymin - 1) + 1, yb = floor_centre(ymax);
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

/* bin_of for a triangle with an outcode (and not wholly outside a plane):
 * clipped here, once a frame, and binned by its clipped polygon's box (the
 * union of its fan's boxes). Nearly all of them cross the guard band or
 * the near plane far from the image; when they all went to the tall list,
 * every band re-clipped every one of them, for nothing. */
static int bin_clipped(const gr_raster_frame *fr, const gr_raster_vertex *v0,
                       const gr_raster_vertex *v1, const gr_raster_vertex *v2, uint32_t mask,
                       uint64_t recip, int *ba, int *bb)
{
    int32_t X[9], Y[9], xmin, xmax, ymin, ymax;
    const int n = clip_project(fr, v0, v1, v2, mask, X, Y);
    int k;
    if (n < 3) {
        return 0;
    }
    xmin = xmax = X[0];
    ymin = ymax = Y[0];
    for (k = 1; k < n; k++) {
        xmin = (X[k] < xmin) ? X[k] : xmin;
        xmax = (X[k] > xmax) ? X[k] : xmax;
        ymin = (Y[k] < ymin) ? Y[k] : ymin;
        ymax = (Y[k] > ymax) ? Y[k] : ymax;
    }
    return bin_box(fr, xmin, xmax, ymin, ymax, recip, ba, bb);
}

/* What bin_of reads of a frame and a mesh, in locals: the stores of the
 * counting sort (uint32) could alias the mesh's counts and the image
 * size for the compiler, which then reloaded them for every triangle. */
typedef struct bin_ctx {
    const gr_raster_frame *fr;
    const uint32_t *idx;
    const gr_raster_vertex *xf;
    uint32_t nv;
    int wmax, hmax; /* the image's last column and row */
    uint64_t recip;
} bin_ctx;

/* Where triangle t of the mesh goes (bin_box's answer); skips only what
 * raster_one skips. */
static int bin_of(const bin_ctx *bc, uint32_t t, int *ba, int *bb)
{
    const uint32_t *ix = bc->idx + ((size_t)t * 3u);
    const uint32_t nv = bc->nv;
    const gr_raster_vertex *v0, *v1, *v2;
    int32_t xmin, xmax, ymin, ymax;
    int ya, yb;
    uint32_t any;
    if (ix[0] >= nv || ix[1] >= nv || ix[2] >= nv) {
        return 0;
    }
    v0 = &bc->xf[ix[0]];
    v1 = &bc->xf[ix[1]];
    v2 = &bc->xf[ix[2]];
    any = v0->clip | v1->clip | v2->clip;
    if (any != 0) {
        if ((v0->clip & v1->clip & v2->clip) != 0 || (any & CLIP_BAD) != 0) {
            return 0;
        }
        return bin_clipped(bc->fr, v0, v1, v2, any, bc->recip, ba, bb);
    }
    /* bin_box written out: this runs for every triangle twice a frame. */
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
    if (yb > bc->hmax) yb = bc->hmax;
    if (ya > yb || floor_centre(xmax) < 0 || floor_centre(xmin - 1) + 1 > bc->wmax) {
        return 0;
    }
    *ba = (int)(((uint64_t)(uint32_t)ya * bc->recip) >> 32);
    *bb = (int)(((uint64_t)(uint32_t)yb * bc->recip) >> 32);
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

/* gr_raster_bin's memory for (fr, meshes, band_rows), after its checks:
 * per (band or tall list) x mesh cell an offset and one past the end,
 * then two entries a triangle, then a code a triangle. */
typedef struct bin_layout {
    uint64_t total;  /* triangles of all meshes */
    size_t cells;    /* (n_bands + 1) n_meshes */
    int n_bands;
    uint64_t recip;  /* ceil(2^32 / band_rows) */
    uint32_t *off, *tri, *code;
} bin_layout;

static gr_status bin_setup(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                           int band_rows, void *mem, size_t size, bin_layout *L, gr_error *err)
{
    gr_status st;
    size_t need;
    int m;
    if (mem == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no bin memory given");
    }
    if (((uintptr_t)mem & 3u) != 0) {
        return gr_error_set(err, GR_EINVAL, "raster: bin memory not aligned to 4 bytes");
    }
    st = check_args(fr, meshes, n_meshes, 0, (fr != NULL) ? fr->cam.height : 0, err);
    if (st != GR_OK) {
        return st;
    }
    L->total = 0;
    for (m = 0; m < n_meshes; m++) {
        L->total += meshes[m].mesh->n_tris;
    }
    need = gr_raster_bin_size(fr->cam.height, band_rows, n_meshes, L->total);
    if (need == 0 || size < need) {
        return gr_error_set(err, GR_EINVAL, "raster: bins of %d rows for %d meshes: %zu bytes given, "
                            "%zu needed (0: out of range)", band_rows, n_meshes, size, need);
    }
    L->n_bands = (fr->cam.height + band_rows - 1) / band_rows;
    /* ceil(2^32 / band_rows), by a 32-bit division (no int64 division, as
     * everywhere here). */
    L->recip = (uint64_t)(UINT32_MAX / (uint32_t)band_rows) + 1u;
    L->cells = (size_t)(L->n_bands + 1) * (size_t)n_meshes;
    L->off = (uint32_t *)mem;
    L->tri = L->off + L->cells + 1u;
    L->code = L->tri + (2u * (size_t)L->total);
    return GR_OK;
}

/* The codes of triangles [first, end) (the meshes' triangles one after
 * another): the cell of the first band and one bit for a second band, the
 * tall list's cell, or SKIP_CODE; the fill reads them instead of
 * classifying again. With cnt, also counts each into cnt[cell + 1] (one
 * pass, for gr_raster_bin on one thread). */
static void bin_codes(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                      const bin_layout *L, uint64_t first, uint64_t end, uint32_t *cnt)
{
    uint64_t q = first, base = 0;
    int m;
    for (m = 0; m < n_meshes && q < end; m++) {
        const uint32_t nt = meshes[m].mesh->n_tris;
        const size_t ct = ((size_t)L->n_bands * (size_t)n_meshes) + (size_t)m;
        bin_ctx bc;
        if (q >= base + nt) {
            base += nt;
            continue;
        }
        bc.fr = fr;
        bc.idx = meshes[m].mesh->idx;
        bc.xf = meshes[m].xf;
        bc.nv = meshes[m].mesh->n_verts;
        bc.wmax = fr->cam.width - 1;
        bc.hmax = fr->cam.height - 1;
        bc.recip = L->recip;
        {
            /* This mesh's share of [q, end), by its own indices. */
            uint32_t *cm = L->code + base;
            const uint32_t t1 = (end - base < (uint64_t)nt) ? (uint32_t)(end - base) : nt;
            uint32_t t;
            for (t = (uint32_t)(q - base); t < t1; t++) {
                int ba = 0, bb = 0, k = bin_of(&bc, t, &ba, &bb);
                if (k == 2) {
                    cm[t] = (uint32_t)ct << 1;
                    if (cnt != NULL) {
                        cnt[ct + 1u]++;
                    }
                } else if (k == 1) {
                    const size_t c0 = ((size_t)ba * (size_t)n_meshes) + (size_t)m;
                    cm[t] = ((uint32_t)c0 << 1) | (uint32_t)(bb - ba);
                    if (cnt != NULL) {
                        cnt[c0 + 1u]++;
                        if (bb > ba) {
                            cnt[c0 + (size_t)n_meshes + 1u]++;
                        }
                    }
                } else {
                    cm[t] = SKIP_CODE;
                }
            }
            q = base + t1;
        }
        base += nt;
    }
}

#if GR_RASTER_SSE
/* Whether the four codes from c all say SKIP_CODE: most triangles go
 * nowhere, in long stretches (the grid beside and behind the view). */
static int skip4(const uint32_t *c)
{
    const __m128i c4 = _mm_loadu_si128((const __m128i *)(const void *)c);
    return _mm_movemask_epi8(_mm_cmpeq_epi32(c4, _mm_set1_epi32(-1))) == 0xffff;
}
#endif

/* The rest of the counting sort, given the codes and the counts in
 * off[c + 1]: prefix sums (off[c] is then where cell c starts), fill
 * advancing off[c] (then the end of c), shift back by one; each cell lists
 * its triangles in increasing index order. A code naming no cell (memory
 * no classify step wrote) counts as SKIP_CODE here and in the counts:
 * nothing is read or written out of bounds whatever the codes. */
static void bin_fill(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                     int band_rows, const bin_layout *L, gr_raster_bins *bins)
{
    uint32_t *off = L->off;
    size_t c;
    uint64_t q;
    int m;
    for (c = 0; c < L->cells; c++) {
        off[c + 1u] += off[c];
    }
    for (m = 0, q = 0; m < n_meshes; m++) {
        const uint32_t nt = meshes[m].mesh->n_tris;
        uint32_t t;
        for (t = 0; t < nt; t++, q++) {
            const uint32_t cd = L->code[q];
            const size_t c0 = (size_t)(cd >> 1);
#if GR_RASTER_SSE
            if ((t & 3u) == 0 && t + 4u <= nt && skip4(L->code + q)) {
                t += 3u;
                q += 3u;
                continue;
            }
#endif
            if (c0 < L->cells) {
                L->tri[off[c0]++] = t;
                if ((cd & 1u) != 0 && c0 + (size_t)n_meshes < L->cells) {
                    L->tri[off[c0 + (size_t)n_meshes]++] = t;
                }
            }
        }
    }
    for (c = L->cells; c > 0; c--) {
        off[c] = off[c - 1u];
    }
    off[0] = 0;
    bins->band_rows = band_rows;
    bins->n_bands = L->n_bands;
    bins->n_meshes = n_meshes;
    bins->height = fr->cam.height;
    bins->n_entries = off[L->cells];
    bins->off__private = off;
    bins->tri__private = L->tri;
}

gr_status gr_raster_bin_classify(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                 int n_meshes, int band_rows, void *mem, size_t size,
                                 uint64_t first, uint64_t count, gr_error *err)
{
    bin_layout L;
    gr_status st = bin_setup(fr, meshes, n_meshes, band_rows, mem, size, &L, err);
    if (st != GR_OK) {
        return st;
    }
    if (first > L.total || count > L.total - first) {
        /* (The core's formatter has %lu, not %llu.) */
        return gr_error_set(err, GR_EINVAL, "raster: triangles [%lu, +%lu) outside the %lu binned",
                            (unsigned long)first, (unsigned long)count, (unsigned long)L.total);
    }
    bin_codes(fr, meshes, n_meshes, &L, first, first + count, NULL);
    return GR_OK;
}

gr_status gr_raster_bin_finish(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                               int n_meshes, int band_rows, void *mem, size_t size,
                               gr_raster_bins *bins, gr_error *err)
{
    bin_layout L;
    size_t c;
    uint64_t q;
    gr_status st;
    if (bins == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no bins given");
    }
    st = bin_setup(fr, meshes, n_meshes, band_rows, mem, size, &L, err);
    if (st != GR_OK) {
        return st;
    }
    for (c = 0; c <= L.cells; c++) {
        L.off[c] = 0;
    }
    for (q = 0; q < L.total; q++) {
        const uint32_t cd = L.code[q];
        const size_t c0 = (size_t)(cd >> 1);
#if GR_RASTER_SSE
        if ((q & 3u) == 0 && q + 4u <= L.total && skip4(L.code + q)) {
            q += 3u;
            continue;
        }
#endif
        if (c0 < L.cells) {
            L.off[c0 + 1u]++;
            if ((cd & 1u) != 0 && c0 + (size_t)n_meshes < L.cells) {
                L.off[c0 + (size_t)n_meshes + 1u]++;
            }
        }
    }
    bin_fill(fr, meshes, n_meshes, band_rows, &L, bins);
    return GR_OK;
}

gr_status gr_raster_bin(const gr_raster_frame *fr, const gr_raster_mesh *meshes, int n_meshes,
                        int band_rows, void *mem, size_t size, gr_raster_bins *bins, gr_error *err)
{
    gr_status st;
    bin_layout L;
    size_t c;
    if (bins == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no bins or memory given");
    }
    st = bin_setup(fr, meshes, n_meshes, band_rows, mem, size, &L, err);
    if (st != GR_OK) {
        return st;
    }
    /* One thread: classify and count in one pass. */
    for (c = 0; c <= L.cells; c++) {
        L.off[c] = 0;
    }
    bin_codes(fr, meshes, n_meshes, &L, 0, L.total, L.off);
    bin_fill(fr, meshes, n_meshes, band_rows, &L, bins);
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
    resolve(fr, meshes, y0, y1, gb, NULL);
    gb->y0 = y0;
    gb->y1 = y1;
    return GR_OK;
}

/* ---- a band in steps ------------------------------------------------------- */

/* The band target of a G-buffer opened by gr_raster_band_open. */
static void band_of_gb(gr_gbuffer *gb, band *bd)
{
    bd->width = gb->width;
    bd->y0 = gb->y0;
    bd->y1 = gb->y1;
    bd->sx = gb->sx__private;
    bd->sy = gb->sy__private;
    bd->zb = gb->depth;
    bd->kb = gb->key__private;
    bd->cnt = NULL;
}

gr_status gr_raster_band_open(const gr_raster_frame *fr, int y0, int y1, gr_gbuffer *gb,
                              gr_error *err)
{
    band b;
    gr_status st = band_begin(fr, NULL, 0, y0, y1, gb, &b, err);
    if (st != GR_OK) {
        return st;
    }
    gb->y0 = y0;
    gb->y1 = y1;
    return GR_OK;
}

gr_status gr_raster_band_draw(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                              int n_meshes, int mesh_index, gr_gbuffer *gb, gr_error *err)
{
    band b;
    gr_status st;
    if (gb == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no G-buffer given");
    }
    st = check_args(fr, meshes, n_meshes, gb->y0, gb->y1, err);
    if (st != GR_OK) {
        return st;
    }
    if (mesh_index < 0 || mesh_index >= n_meshes || gb->width != fr->cam.width) {
        return gr_error_set(err, GR_EINVAL, "raster: mesh %d of %d, or a G-buffer of another width",
                            mesh_index, n_meshes);
    }
    band_of_gb(gb, &b);
    if (b.y1 > b.y0) {
        raster_mesh(fr, &b, &meshes[mesh_index], (uint32_t)mesh_index);
    }
    return GR_OK;
}

gr_status gr_raster_band_draw_binned(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                     const gr_raster_bins *bins, int band_index, gr_gbuffer *gb,
                                     gr_error *err)
{
    band b;
    gr_status st;
    int i;
    if (bins == NULL || fr == NULL || gb == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no bins, frame or G-buffer given");
    }
    st = check_args(fr, meshes, bins->n_meshes, gb->y0, gb->y1, err);
    if (st != GR_OK) {
        return st;
    }
    if (bins->height != fr->cam.height || band_index < 0 || band_index >= bins->n_bands ||
        gb->y0 != band_index * bins->band_rows || gb->width != fr->cam.width) {
        return gr_error_set(err, GR_EINVAL, "raster: band %d of the bins is not the G-buffer's",
                            band_index);
    }
    band_of_gb(gb, &b);
    for (i = 0; i < bins->n_meshes; i++) {
        const uint32_t *off = bins->off__private;
        const size_t c = ((size_t)band_index * (size_t)bins->n_meshes) + (size_t)i;
        const size_t ct = ((size_t)bins->n_bands * (size_t)bins->n_meshes) + (size_t)i;
        raster_list(fr, &b, &meshes[i], (uint32_t)i, bins->tri__private + off[c], off[c + 1u] - off[c]);
        raster_list(fr, &b, &meshes[i], (uint32_t)i, bins->tri__private + off[ct],
                    off[ct + 1u] - off[ct]);
    }
    return GR_OK;
}

gr_status gr_raster_band_resolve(const gr_raster_frame *fr, const gr_raster_mesh *meshes,
                                 int n_meshes, const gr_raster_subset *sel, gr_gbuffer *gb,
                                 gr_error *err)
{
    gr_status st;
    if (gb == NULL) {
        return gr_error_set(err, GR_EINVAL, "raster: no G-buffer given");
    }
    st = check_args(fr, meshes, n_meshes, gb->y0, gb->y1, err);
    if (st != GR_OK) {
        return st;
    }
    if (gb->width != fr->cam.width) {
        return gr_error_set(err, GR_EINVAL, "raster: a G-buffer of another width");
    }
    resolve(fr, meshes, gb->y0, gb->y1, gb, sel);
    return GR_OK;
}

int gr_raster_tri_bands(const gr_raster_frame *fr, int band_rows, const gr_raster_vertex *v0,
                        const gr_raster_vertex *v1, const gr_raster_vertex *v2, int *first,
                        int *last)
{
    uint32_t ix[3] = {0u, 1u, 2u};
    gr_raster_vertex xf[3];
    bin_ctx bc;
    if (fr == NULL || v0 == NULL || v1 == NULL || v2 == NULL || first == NULL || last == NULL ||
        band_rows < 1 || band_rows > GR_RASTER_MAX_SIZE) {
        return 0;
    }
    /* bin_of itself, on a mesh of this one triangle: a band gets the
     * triangle exactly when the binned walk would draw it there */
    xf[0] = *v0;
    xf[1] = *v1;
    xf[2] = *v2;
    bc.fr = fr;
    bc.idx = ix;
    bc.xf = xf;
    bc.nv = 3u;
    bc.wmax = fr->cam.width - 1;
    bc.hmax = fr->cam.height - 1;
    bc.recip = (uint64_t)(UINT32_MAX / (uint32_t)band_rows) + 1u;
    return bin_of(&bc, 0u, first, last) != 0;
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
