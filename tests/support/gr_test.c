/*
 * gr_test.c - helpers shared by the test programs; see gr_test.h.
 */
#define _XOPEN_SOURCE 700 /* mkdtemp, nftw */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gr_test.h"

/* ---- a temporary directory per test program --------------------------------- */

static char tmpdir[64];

const char *gr_test_tmpdir(void)
{
    return tmpdir;
}

int gr_test_tmpdir_setup(void **state)
{
    (void)state;
    strcpy(tmpdir, "/tmp/grotto-test-XXXXXX");
    if (mkdtemp(tmpdir) == NULL) {
        tmpdir[0] = '\0';
        return -1;
    }
    return 0;
}

static int remove_entry(const char *path, const struct stat *st, int type, struct FTW *ftw)
{
    (void)st;
    (void)type;
    (void)ftw;
    return remove(path);
}

int gr_test_tmpdir_teardown(void **state)
{
    int rc = 0;
    (void)state;
    if (tmpdir[0] == '\0') {
        return 0;
    }
    rc = nftw(tmpdir, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    tmpdir[0] = '\0';
    return (rc == 0) ? 0 : -1;
}

/* ---- whole files ------------------------------------------------------------ */

unsigned char *gr_test_read_file(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    unsigned char *d = NULL;
    long sz = 0;
    *n = 0;
    if (f == NULL) {
        return NULL;
    }
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    sz = ftell(f);
    assert_true(sz >= 0);
    assert_int_equal(fseek(f, 0, SEEK_SET), 0);
    d = (unsigned char *)malloc((size_t)sz + 1);
    assert_non_null(d);
    *n = fread(d, 1, (size_t)sz, f);
    assert_int_equal(*n, (size_t)sz);
    d[*n] = 0;
    fclose(f);
    return d;
}

void gr_test_write_file(const char *path, const void *d, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(d, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* ---- a counting allocator that can fail the Nth call ------------------------- */

void *gr_test_count_realloc(void *ud, void *p, size_t old_size, size_t new_size)
{
    gr_test_counter *c = (gr_test_counter *)ud;
    void *q = NULL;
    if (new_size == 0) {
        if (p != NULL) {
            c->live -= (long)old_size;
            c->blocks--;
        }
        free(p);
        return NULL;
    }
    c->calls++;
    if (c->fail_at != 0 && c->calls == c->fail_at) {
        return NULL;
    }
    q = realloc(p, new_size);
    if (q != NULL) {
        c->live += (long)new_size - (long)((p != NULL) ? old_size : 0);
        if (p == NULL) {
            c->blocks++;
        }
    }
    return q;
}

/* ---- numbers ---------------------------------------------------------------- */

void gr_test_assert_near(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        fail_msg("got %.9g, want %.9g (tol %.3g)", got, want, tol);
    }
}

gr_vec3 gr_test_unit(double x, double y, double z)
{
    double l = sqrt(x * x + y * y + z * z);
    return gr_v3((float)(x / l), (float)(y / l), (float)(z / l));
}

gr_ray gr_test_ray(gr_vec3 o, gr_vec3 d, float tmin, float tmax)
{
    gr_ray r;
    r.org = o;
    r.dir = d;
    r.tmin = tmin;
    r.tmax = tmax;
    return r;
}

/* ---- reproducible random numbers -------------------------------------------- */

static uint64_t rng_state;

void gr_test_seed(uint64_t seed)
{
    rng_state = seed;
}

float gr_test_rnd(void)
{
    rng_state += 1u;
    return gr_hash_unit(gr_hash64(rng_state));
}

float gr_test_rnds(void)
{
    return (gr_test_rnd() * 2.0f) - 1.0f;
}

gr_vec3 gr_test_rnd_dir(void)
{
    for (;;) {
        gr_vec3 d = gr_v3(gr_test_rnds(), gr_test_rnds(), gr_test_rnds());
        float l2 = gr_v3_dot(d, d);
        if (l2 > 1e-4f && l2 <= 1.0f) {
            return gr_v3_scale(d, 1.0f / sqrtf(l2));
        }
    }
}

uint64_t gr_test_fnv_word(uint64_t h, uint32_t w)
{
    int i;
    for (i = 0; i < 4; i++) {
        h ^= (w >> (8 * i)) & 0xffu;
        h *= 0x100000001b3ULL;
    }
    return h;
}

double gr_test_fresnel(double cos_i, double n_i, double n_t)
{
    double sin_t = n_i / n_t * sqrt(1.0 - cos_i * cos_i), cos_t = 0, rs = 0, rp = 0;
    if (sin_t >= 1.0) {
        return 1.0;
    }
    cos_t = sqrt(1.0 - sin_t * sin_t);
    rs = (n_i * cos_i - n_t * cos_t) / (n_i * cos_i + n_t * cos_t);
    rp = (n_i * cos_t - n_t * cos_i) / (n_i * cos_t + n_t * cos_i);
    return 0.5 * (rs * rs + rp * rp);
}
