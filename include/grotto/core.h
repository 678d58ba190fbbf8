/*
 * grotto/core.h - what every module stands on: the hot-path scalar gr_real,
 * small vectors, status codes and error messages, the allocator hook, and
 * grotto's own deterministic math functions.
 *
 * Freestanding: this header includes only <stddef.h>, <stdint.h>, <float.h>,
 * <limits.h> and <stdarg.h>, and nothing declared here touches files or stdio.
 * Determinism: the math functions are built from +, -, *, / and the IEEE
 * square root only, so with -ffp-contract=off they return the same bits on
 * every compiler and architecture.
 */
#ifndef GROTTO_CORE_H
#define GROTTO_CORE_H

#include "grotto/config.h"
#include <float.h>
#include <limits.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GR_VERSION_MAJOR 0
#define GR_VERSION_MINOR 1
#define GR_VERSION_PATCH 0
#define GR_VERSION_STRING "0.1.0"

#ifndef GR_API
#define GR_API extern
#endif

#if defined(__GNUC__) || defined(__clang__)
#define GR_INLINE __inline__
#define GR_RESTRICT __restrict__
#define GR_UNUSED __attribute__((unused))
#else
#define GR_INLINE
#define GR_RESTRICT
#define GR_UNUSED
#endif

/* GR_STATIC_ASSERT(c, name): a negative array size fails the build. */
#define GR_STATIC_ASSERT(c, name) typedef char gr__static_assert_##name[(c) ? 1 : -1]

#define GR_PI 3.14159265358979323846
#define GR_PIF 3.14159265358979323846f

/* ---- the hot-path scalar --------------------------------------------- */

/* gr_real: every per-pixel computation uses this type and the helpers
 * below, so the fixed-point build (GR_FIXED, a later issue) can swap it
 * without touching an algorithm. Constants are written GR_R(1.5). */
typedef float gr_real;
#define GR_R(x) ((gr_real)(x))
GR_STATIC_ASSERT(sizeof(gr_real) == 4, gr_real_is_32_bits);

/* ---- status and errors ------------------------------------------------ */

typedef enum gr_status {
    GR_OK = 0,
    GR_EINVAL,  /* a bad argument or bad input data */
    GR_ENOMEM,  /* an allocation failed */
    GR_EIO,     /* a file could not be read or written */
    GR_EFORMAT, /* a file's contents are malformed */
    GR_ERANGE   /* a value or size outside its documented limits */
} gr_status;

/* A caller-owned error report: one line, no newline, no "grotto: " prefix
 * (the CLI adds it). Every function that takes a gr_error * accepts NULL. */
typedef struct gr_error {
    gr_status code;
    char msg[256];
} gr_error;

/* A short constant name of a status ("invalid argument", ...). */
GR_API const char *gr_status_name(gr_status s);

/* Sets err->code and formats err->msg (err may be NULL). Understands only
 * %s, %c, %%, and %d, %u, %x with the length modifiers l and ll (and z for
 * %zu, %zx) and a zero-padded width such as %08x or %016llx, so the
 * <inttypes.h> forms "%" PRIu64 and "%016" PRIx64 work: the core has no
 * stdio. Truncates to fit. Returns code, so a caller can write
 * `return gr_error_set(err, GR_EINVAL, "...")`. */
GR_API gr_status gr_error_set(gr_error *err, gr_status code, const char *fmt, ...);
/* The same with a va_list (for a function that adds its own prefix). */
GR_API gr_status gr_error_vset(gr_error *err, gr_status code, const char *fmt, va_list ap);

/* Clears err to GR_OK and an empty message (err may be NULL). */
GR_API void gr_error_clear(gr_error *err);

/* ---- allocation ---------------------------------------------------------- */

/* The allocator hook: readers that must grow arrays (OBJ, env maps) take
 * one. realloc(ud, NULL, 0, n) allocates; realloc(ud, p, old, 0) frees and
 * returns NULL; otherwise it resizes. A failed call returns NULL and leaves
 * p untouched. Tests inject failures through it. */
typedef struct gr_allocator {
    void *(*realloc)(void *ud, void *p, size_t old_size, size_t new_size);
    void *ud;
} gr_allocator;

/* ---- vectors ------------------------------------------------------------- */

typedef struct gr_vec3 {
    gr_real x, y, z;
} gr_vec3;

static GR_INLINE gr_vec3 gr_v3(gr_real x, gr_real y, gr_real z)
{
    gr_vec3 r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}
static GR_INLINE gr_vec3 gr_v3_add(gr_vec3 a, gr_vec3 b) { return gr_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static GR_INLINE gr_vec3 gr_v3_sub(gr_vec3 a, gr_vec3 b) { return gr_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static GR_INLINE gr_vec3 gr_v3_mul(gr_vec3 a, gr_vec3 b) { return gr_v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static GR_INLINE gr_vec3 gr_v3_scale(gr_vec3 a, gr_real s) { return gr_v3(a.x * s, a.y * s, a.z * s); }
static GR_INLINE gr_real gr_v3_dot(gr_vec3 a, gr_vec3 b) { return (a.x * b.x) + (a.y * b.y) + (a.z * b.z); }
static GR_INLINE gr_vec3 gr_v3_cross(gr_vec3 a, gr_vec3 b)
{
    return gr_v3((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
}
/* a + b*s */
static GR_INLINE gr_vec3 gr_v3_madd(gr_vec3 a, gr_vec3 b, gr_real s) { return gr_v3(a.x + (b.x * s), a.y + (b.y * s), a.z + (b.z * s)); }

/* ---- math ---------------------------------------------------------------- */

/* grotto's own elementary functions, float and double. None calls libm.
 * The maximum errors against a correctly rounded result, measured by
 * tests/core/test_math.c over each domain, are listed in docs/math.md.
 * Special values follow C99 Annex F where it is cheap to do so (NaN in,
 * NaN out; exp of a large argument is +inf; log of 0 is -inf; log of a
 * negative number is NaN). */
GR_API float gr_sqrtf(float x);
GR_API float gr_expf(float x);
GR_API float gr_logf(float x);
GR_API float gr_powf(float x, float y);
GR_API float gr_sinf(float x);
GR_API float gr_cosf(float x);
GR_API float gr_tanf(float x);
GR_API float gr_atan2f(float y, float x);
GR_API float gr_asinf(float x);
GR_API float gr_acosf(float x);
GR_API float gr_atanf(float x);

GR_API double gr_sqrt(double x);
GR_API double gr_exp(double x);
GR_API double gr_log(double x);
GR_API double gr_pow(double x, double y);
GR_API double gr_sin(double x);
GR_API double gr_cos(double x);
GR_API double gr_tan(double x);
GR_API double gr_atan2(double y, double x);
GR_API double gr_asin(double x);
GR_API double gr_acos(double x);
GR_API double gr_atan(double x);

/* Exact helpers (no rounding beyond the IEEE operations). */
GR_API float gr_floorf(float x);
GR_API double gr_floor(double x);
GR_API int gr_isfinitef(float x);
GR_API int gr_isfinite(double x);
GR_API int gr_isnanf(float x);
/* +inf (float), from its bit pattern: no <math.h> in the core. */
GR_API float gr_inff(void);

static GR_INLINE gr_real gr_minr(gr_real a, gr_real b) { return (a < b) ? a : b; }
static GR_INLINE gr_real gr_maxr(gr_real a, gr_real b) { return (a > b) ? a : b; }
static GR_INLINE gr_real gr_clampr(gr_real x, gr_real lo, gr_real hi) { return (x < lo) ? lo : ((x > hi) ? hi : x); }
static GR_INLINE gr_real gr_absr(gr_real x) { return (x < GR_R(0.0)) ? -x : x; }

/* |a| normalised; the zero vector stays zero. */
static GR_INLINE gr_vec3 gr_v3_normalize(gr_vec3 a)
{
    gr_real l2 = gr_v3_dot(a, a);
    if (l2 > GR_R(0.0)) {
        return gr_v3_scale(a, GR_R(1.0) / gr_sqrtf(l2));
    }
    return a;
}
static GR_INLINE gr_real gr_v3_length(gr_vec3 a) { return gr_sqrtf(gr_v3_dot(a, a)); }

/* ---- deterministic random numbers ---------------------------------------- */

/* A counter-based hash: a pure function of its inputs, so random numbers
 * depend on (seed, index), never on thread scheduling. */
static GR_INLINE uint64_t gr_hash64(uint64_t x)
{
    /* The splitmix64 finaliser (Steele, Lea, Flood 2014). */
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return x;
}
/* A float in [0, 1) from 24 bits of a hash. */
static GR_INLINE float gr_hash_unit(uint64_t h) { return (float)(h >> 40) * (1.0f / 16777216.0f); }

/* Hashing bytes (cache keys, core/hash.c): 64-bit FNV-1a, continued from
 * h (start with GR_HASH_INIT). gr_hash_u64 feeds the 8 bytes of v low byte
 * first and gr_hash_f32 / gr_hash_f64 the IEEE-754 bits of x the same way,
 * so a key is the same on every host whatever its byte order (hashing a
 * struct's raw memory is not). Feed a length before variable-length data. */
#define GR_HASH_INIT 0xcbf29ce484222325ULL
GR_API uint64_t gr_hash_bytes(uint64_t h, const void *p, size_t n);
GR_API uint64_t gr_hash_u64(uint64_t h, uint64_t v);
GR_API uint64_t gr_hash_f32(uint64_t h, float x);
GR_API uint64_t gr_hash_f64(uint64_t h, double x);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_CORE_H */
