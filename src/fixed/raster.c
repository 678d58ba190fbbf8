/*
 * raster.c - the fixed-point path's scanline rasterizer of the cave: which
 * triangle each sample of a row sees first (a visibility buffer), so the
 * primary rays need no BVH walk. Integers only.
 *
 * Set-up (gr__fx_raster_setup, once per camera): each vertex in camera
 * space (Q16.16), each triangle clipped to the near plane (0.01 m, as the
 * float rasterizer's) into a polygon of 3 or 4 vertices, projected to the
 * sample grid in 1/256 pixel (the ray through pixel centre x + 1/2 is the
 * camera's, so a vertex lands where gr_camera_ray would see it), with its
 * 1/z for the depth test. A clipped vertex is computed from the edge's two
 * ends in index order, so both triangles of a shared edge get the same
 * point: the mesh stays watertight on screen.
 *
 * A row: every triangle whose rows cover it is scan-converted over its
 * bounding box: edge functions in 64 bits, a sample on an edge belongs to
 * exactly one of the two triangles sharing it (the tie rule below), depth
 * by 1/z interpolated with Q16.16 barycentrics, equal depths to the lower
 * triangle index. A polygon beyond the guard band (a coordinate past 2^29
 * in 1/256 pixel, where the edge functions could overflow) turns the
 * rasterizer off for the frame: the primary rays are then cast.
 */
#include "fx_int.h"

#define NEAR 655      /* Q16.16: 0.01 m */
#define GUARD 536870912 /* 2^29 in 1/256 pixel */

/* Camera-space coordinates of vertex v: right, up, forward (Q16.16). */
static void to_cam(const gr_fx *fx, const int32_t *p, int32_t *c)
{
    int32_t rel[3];
    int k = 0;
    for (k = 0; k < 3; k++) {
        rel[k] = p[k] - fx->cam_pos[k];
    }
    c[0] = fx_dot(rel, fx->cam_right);
    c[1] = fx_dot(rel, fx->cam_up);
    c[2] = fx_dot(rel, fx->cam_fwd);
}

/* The point of segment a-b (camera space, a in front, b behind the near
 * plane, or the reverse) on the plane z = NEAR. */
static void clip_point(const int32_t *a, const int32_t *b, int32_t *out)
{
    /* t = (NEAR - a.z) / (b.z - a.z), the same numbers whichever end is
     * given first: the caller orders them by vertex index */
    int64_t num = (int64_t)NEAR - a[2], den = (int64_t)b[2] - a[2];
    int k = 0;
    for (k = 0; k < 2; k++) {
        out[k] = a[k] + (int32_t)(((int64_t)(b[k] - a[k]) * num) / den);
    }
    out[2] = NEAR;
}

/* Projects camera-space c into *r's vertex i; 0 beyond the guard band. */
static int project(const gr_fx *fx, const int32_t *c, gr_fx_rtri *r, int i)
{
    int64_t x = ((int64_t)fx->sub_w * 128) + (((int64_t)c[0] * fx->kx8) / c[2]);
    int64_t y = ((int64_t)fx->sub_h * 128) - (((int64_t)c[1] * fx->ky8) / c[2]);
    if (x > GUARD || x < -GUARD || y > GUARD || y < -GUARD) {
        return 0;
    }
    r->x[i] = (int32_t)x;
    r->y[i] = (int32_t)y;
    r->iz[i] = (uint32_t)(((int64_t)1 << 40) / c[2]);
    return 1;
}

int gr__fx_raster_setup(gr_fx *fx, int32_t *cam, gr_fx_rtri *rt)
{
    uint32_t v = 0, t = 0;
    int ok = 1;
    for (v = 0; v < fx->n_verts; v++) {
        to_cam(fx, &fx->vpos[3 * v], &cam[3 * v]);
    }
    for (t = 0; t < fx->bvh.n_tris; t++) {
        const uint32_t *ix = &fx->idx[3 * t];
        gr_fx_rtri *r = &rt[t];
        int32_t poly[4][3];
        int n = 0, k = 0, in = 0;
        for (k = 0; k < 3; k++) {
            in += cam[(3 * ix[k]) + 2] >= NEAR;
        }
        r->n = 0;
        if (in == 0) {
            continue;
        }
        /* Sutherland-Hodgman against z >= NEAR */
        for (k = 0; k < 3; k++) {
            uint32_t ia = ix[k], ib = ix[(k + 1) % 3];
            const int32_t *a = &cam[3 * ia], *b = &cam[3 * ib];
            int a_in = a[2] >= NEAR, b_in = b[2] >= NEAR;
            if (a_in) {
                poly[n][0] = a[0];
                poly[n][1] = a[1];
                poly[n][2] = a[2];
                n++;
            }
            if (a_in != b_in) {
                if (ia < ib) {
                    clip_point(a, b, poly[n]);
                } else {
                    clip_point(b, a, poly[n]);
                }
                n++;
            }
        }
        for (k = 0; k < n; k++) {
            if (!project(fx, poly[k], r, k)) {
                ok = 0;
            }
        }
        r->n = n;
        r->y0 = r->y1 = 0;
        if (n >= 3) {
            int32_t lo = r->y[0], hi = r->y[0];
            for (k = 1; k < n; k++) {
                lo = (r->y[k] < lo) ? r->y[k] : lo;
                hi = (r->y[k] > hi) ? r->y[k] : hi;
            }
            /* sample rows whose centres (row + 1/2) may lie inside */
            r->y0 = (int32_t)fx_sar((int64_t)lo - 128, 8);
            r->y1 = (int32_t)fx_sar((int64_t)hi - 128, 8) + 1;
        }
    }
    return ok;
}

/* One triangle (a, b, c of polygon r) into the row's buffers. */
static void raster_tri(const gr_fx *fx, const gr_fx_rtri *r, int a, int b, int c, uint32_t id,
                       int64_t py, uint32_t *bid, uint32_t *biz)
{
    int64_t ax = r->x[a], ay = r->y[a], bx = r->x[b], by = r->y[b], cx = r->x[c], cy = r->y[c];
    int64_t area = ((bx - ax) * (cy - ay)) - ((by - ay) * (cx - ax)), lo = 0, hi = 0;
    int64_t ex[3], ey[3], ox[3], oy[3];
    int tie[3], k = 0;
    int x0 = 0, x1 = 0, x = 0;
    uint32_t iz[3];
    if (area == 0) {
        return;
    }
    if (area < 0) { /* the other winding: swap b and c */
        int64_t tx = bx, ty = by;
        bx = cx;
        by = cy;
        cx = tx;
        cy = ty;
        area = -area;
        iz[0] = r->iz[a];
        iz[1] = r->iz[c];
        iz[2] = r->iz[b];
    } else {
        iz[0] = r->iz[a];
        iz[1] = r->iz[b];
        iz[2] = r->iz[c];
    }
    /* edge k runs from o_k along e_k, opposite vertex k */
    ox[0] = bx; oy[0] = by; ex[0] = cx - bx; ey[0] = cy - by;
    ox[1] = cx; oy[1] = cy; ex[1] = ax - cx; ey[1] = ay - cy;
    ox[2] = ax; oy[2] = ay; ex[2] = bx - ax; ey[2] = by - ay;
    for (k = 0; k < 3; k++) {
        /* a sample exactly on an edge: the triangle whose edge runs down,
         * or left along a row, takes it (the neighbour's runs the other
         * way) */
        tie[k] = (ey[k] > 0) || (ey[k] == 0 && ex[k] < 0);
    }
    lo = (ax < bx) ? ax : bx;
    lo = (cx < lo) ? cx : lo;
    hi = (ax > bx) ? ax : bx;
    hi = (cx > hi) ? cx : hi;
    lo = fx_sar(lo - 128, 8);
    hi = fx_sar(hi - 128, 8) + 1;
    x0 = (lo < 0) ? 0 : (int)lo;
    x1 = (hi >= fx->sub_w) ? fx->sub_w - 1 : (int)hi;
    for (x = x0; x <= x1; x++) {
        int64_t px = ((int64_t)x * 256) + 128, e[3];
        int inside = 1;
        for (k = 0; k < 3 && inside; k++) {
            e[k] = (ex[k] * (py - oy[k])) - (ey[k] * (px - ox[k]));
            inside = (e[k] > 0) || (e[k] == 0 && tie[k]);
        }
        if (!inside) {
            continue;
        }
        {
            uint64_t z = (((uint64_t)(uint32_t)gr__fx_div(e[0], area) * iz[0]) +
                          ((uint64_t)(uint32_t)gr__fx_div(e[1], area) * iz[1]) +
                          ((uint64_t)(uint32_t)gr__fx_div(e[2], area) * iz[2])) >> 16;
            uint32_t zq = fx_sat32(z);
            if (zq > biz[x] || (zq == biz[x] && id < bid[x])) {
                biz[x] = zq;
                bid[x] = id;
            }
        }
    }
}

void gr__fx_raster_row(const gr_fx *fx, int row, uint32_t *bid, uint32_t *biz)
{
    uint32_t t = 0;
    int x = 0;
    int64_t py = ((int64_t)row * 256) + 128;
    for (x = 0; x < fx->sub_w; x++) {
        bid[x] = 0xffffffffu;
        biz[x] = 0;
    }
    for (t = 0; t < fx->bvh.n_tris; t++) {
        const gr_fx_rtri *r = &fx->rtri[t];
        if (r->n < 3 || row < r->y0 || row > r->y1) {
            continue;
        }
        raster_tri(fx, r, 0, 1, 2, t, py, bid, biz);
        if (r->n == 4) {
            raster_tri(fx, r, 0, 2, 3, t, py, bid, biz);
        }
    }
}
