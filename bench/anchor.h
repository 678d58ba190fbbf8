/*
 * bench/anchor.h - the benchmark's reference ray engine (Embree 3 when the
 * CLI is built with it, GR_EMBREE=1; otherwise a stub that says how to get
 * it). Used by `grotto bench bvh` only: the library never depends on it.
 *
 * Rays are grotto's gr_ray, converted one for one (org, dir, tnear = tmin,
 * tfar = tmax), so both engines answer exactly the same queries.
 * Threads: a built anchor is read-only; queries may run concurrently.
 */
#ifndef GROTTO_BENCH_ANCHOR_H
#define GROTTO_BENCH_ANCHOR_H

#include "grotto/geom.h"

typedef struct anchor anchor;

/* 1 when built with Embree, else 0. */
int anchor_available(void);

/* "Embree 3.13.5", or "Embree: not installed (apt-get install
 * libembree-dev)". */
const char *anchor_name(void);

/* Builds the engine over mesh (copied in) with RTC_BUILD_QUALITY_HIGH on
 * a device limited to one build thread, so its build time compares with
 * grotto's single-threaded build. *build_ms: the geometry upload, build and
 * commit, timed with now() (seconds); *bytes: what Embree's memory monitor
 * counted as live after the commit (buffers and tree). NULL when not
 * available or on failure. */
anchor *anchor_build(const gr_mesh *mesh, double (*now)(void), double *build_ms, size_t *bytes);

/* Any hit in [tmin, tmax]: rtcOccluded1. Returns 1 or 0. */
int anchor_occluded(const anchor *a, const gr_ray *ray);

/* Closest hit: rtcIntersect1. Returns 1 and fills *hit (t, u, v, prim),
 * or 0. */
int anchor_intersect(const anchor *a, const gr_ray *ray, gr_hit *hit);

void anchor_free(anchor *a);

#endif /* GROTTO_BENCH_ANCHOR_H */
