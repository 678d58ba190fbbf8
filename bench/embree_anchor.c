/*
 * embree_anchor.c - Embree 3 as the benchmark anchor of `grotto bench bvh`
 * (bench/anchor.h): one triangle geometry, RTC_BUILD_QUALITY_HIGH, default
 * scene flags, rtcOccluded1 / rtcIntersect1 on the very rays grotto's BVH
 * answers. Compiled into the CLI only (GR_EMBREE=1 when the Makefile finds
 * <embree3/rtcore.h>, linked with -lembree3); with GR_EMBREE=0 it is a stub
 * that reports Embree as not installed. The library never links it.
 */
#include "anchor.h"

#include <stddef.h>

#ifndef GR_EMBREE
#define GR_EMBREE 0
#endif

#if GR_EMBREE

#include <embree3/rtcore.h>
#include <stdlib.h>

struct anchor {
    RTCDevice device;
    RTCScene scene;
    size_t bytes; /* live bytes, from the memory monitor */
};

int anchor_available(void) { return 1; }

const char *anchor_name(void) { return "Embree " RTC_VERSION_STRING; }

/* Embree's memory monitor: keeps the running total of live bytes. Called
 * from the build thread only (the device has one). */
static bool count_bytes(void *ptr, ssize_t bytes, bool post)
{
    anchor *a = (anchor *)ptr;
    (void)post;
    a->bytes = (size_t)((ssize_t)a->bytes + bytes);
    return true;
}

anchor *anchor_build(const gr_mesh *mesh, double (*now)(void), double *build_ms, size_t *bytes)
{
    anchor *a = (anchor *)calloc(1, sizeof *a);
    RTCGeometry geom;
    float *v;
    unsigned *idx;
    double t0 = 0.0;
    uint32_t i;

    if (a == NULL) {
        return NULL;
    }
    a->device = rtcNewDevice("threads=1");
    if (a->device == NULL) {
        free(a);
        return NULL;
    }
    rtcSetDeviceMemoryMonitorFunction(a->device, count_bytes, a);
    t0 = now();
    a->scene = rtcNewScene(a->device);
    rtcSetSceneBuildQuality(a->scene, RTC_BUILD_QUALITY_HIGH);
    geom = rtcNewGeometry(a->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    v = (float *)rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                         3 * sizeof(float), mesh->n_verts);
    idx = (unsigned *)rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                              3 * sizeof(unsigned), mesh->n_tris);
    if (v == NULL || idx == NULL) {
        rtcReleaseGeometry(geom);
        anchor_free(a);
        return NULL;
    }
    for (i = 0; i < mesh->n_verts; i++) {
        v[3 * i + 0] = mesh->verts[i].x;
        v[3 * i + 1] = mesh->verts[i].y;
        v[3 * i + 2] = mesh->verts[i].z;
    }
    for (i = 0; i < 3 * mesh->n_tris; i++) {
        idx[i] = mesh->idx[i];
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(a->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(a->scene);
    *build_ms = (now() - t0) * 1e3;
    *bytes = a->bytes;
    if (rtcGetDeviceError(a->device) != RTC_ERROR_NONE) {
        anchor_free(a);
        return NULL;
    }
    return a;
}

static void to_rtc(const gr_ray *r, struct RTCRay *q)
{
    q->org_x = r->org.x;
    q->org_y = r->org.y;
    q->org_z = r->org.z;
    q->tnear = r->tmin;
    q->dir_x = r->dir.x;
    q->dir_y = r->dir.y;
    q->dir_z = r->dir.z;
    q->time = 0.0f;
    q->tfar = r->tmax;
    q->mask = 0xffffffffu;
    q->id = 0;
    q->flags = 0;
}

int anchor_occluded(const anchor *a, const gr_ray *ray)
{
    struct RTCIntersectContext ctx;
    struct RTCRay q;
    rtcInitIntersectContext(&ctx);
    to_rtc(ray, &q);
    rtcOccluded1(a->scene, &ctx, &q);
    /* Embree marks an occluded ray by setting tfar to -inf. */
    return q.tfar < 0.0f;
}

int anchor_intersect(const anchor *a, const gr_ray *ray, gr_hit *hit)
{
    struct RTCIntersectContext ctx;
    struct RTCRayHit q;
    rtcInitIntersectContext(&ctx);
    to_rtc(ray, &q.ray);
    q.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    q.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(a->scene, &ctx, &q);
    if (q.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        return 0;
    }
    hit->t = q.ray.tfar;
    hit->u = q.hit.u;
    hit->v = q.hit.v;
    hit->prim = q.hit.primID;
    return 1;
}

void anchor_free(anchor *a)
{
    if (a == NULL) {
        return;
    }
    if (a->scene != NULL) {
        rtcReleaseScene(a->scene);
    }
    if (a->device != NULL) {
        rtcReleaseDevice(a->device);
    }
    free(a);
}

#else /* GR_EMBREE */

int anchor_available(void) { return 0; }

const char *anchor_name(void) { return "Embree: not installed (apt-get install libembree-dev)"; }

anchor *anchor_build(const gr_mesh *mesh, double (*now)(void), double *build_ms, size_t *bytes)
{
    (void)mesh;
    (void)now;
    *build_ms = 0.0;
    *bytes = 0;
    return NULL;
}

int anchor_occluded(const anchor *a, const gr_ray *ray)
{
    (void)a;
    (void)ray;
    return 0;
}

int anchor_intersect(const anchor *a, const gr_ray *ray, gr_hit *hit)
{
    (void)a;
    (void)ray;
    (void)hit;
    return 0;
}

void anchor_free(anchor *a) { (void)a; }

#endif /* GR_EMBREE */
