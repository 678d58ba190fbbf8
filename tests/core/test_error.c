/*
 * test_error.c - the core's message formatter: every conversion grotto's
 * messages use, against the C library's snprintf on the same arguments
 * (the oracle), including the <inttypes.h> forms of 64-bit values.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "grotto/core.h"

static void test_conversions(void **state)
{
    gr_error e;
    char want[256];
    uint64_t big = 0xfedcba9876543210ULL;
    (void)state;
    assert_int_equal(gr_error_set(&e, GR_EINVAL, "a %s b %c %% %d %u %x", "str", 'q', -42, 42u,
                                  0xbeefu),
                     GR_EINVAL);
    snprintf(want, sizeof want, "a %s b %c %% %d %u %x", "str", 'q', -42, 42u, 0xbeefu);
    assert_string_equal(e.msg, want);
    assert_int_equal(e.code, GR_EINVAL);
    gr_error_set(&e, GR_OK, "%ld %lu %zu %lld %llu %llx", -7L, 7UL, (size_t)123456789u,
                 -9000000000LL, 18000000000ULL, 0xabcdef0123ULL);
    snprintf(want, sizeof want, "%ld %lu %zu %lld %llu %llx", -7L, 7UL, (size_t)123456789u,
             -9000000000LL, 18000000000ULL, 0xabcdef0123ULL);
    assert_string_equal(e.msg, want);
    gr_error_set(&e, GR_OK, "%" PRIu64 " 0x%016" PRIx64 " 0x%08" PRIx32 " %" PRIu32 " %03d", big,
                 (uint64_t)0x12345ULL, (uint32_t)0xabcu, (uint32_t)4000000000u, 7);
    snprintf(want, sizeof want, "%" PRIu64 " 0x%016" PRIx64 " 0x%08" PRIx32 " %" PRIu32 " %03d",
             big, (uint64_t)0x12345ULL, (uint32_t)0xabcu, (uint32_t)4000000000u, 7);
    assert_string_equal(e.msg, want);
    /* INT_MIN and the widest unsigned */
    gr_error_set(&e, GR_OK, "%d %llu", INT_MIN, ~0ULL);
    snprintf(want, sizeof want, "%d %llu", INT_MIN, ~0ULL);
    assert_string_equal(e.msg, want);
}

static void test_unknown_and_truncation(void **state)
{
    gr_error e;
    char longs[600];
    (void)state;
    /* An unknown conversion is printed as written, and so is a trailing %. */
    gr_error_set(&e, GR_OK, "x %f y %5d z %");
    assert_string_equal(e.msg, "x %f y %5d z %");
    memset(longs, 'a', sizeof longs - 1);
    longs[sizeof longs - 1] = '\0';
    gr_error_set(&e, GR_OK, "%s", longs);
    assert_int_equal(strlen(e.msg), sizeof e.msg - 1);
    assert_int_equal(gr_error_set(NULL, GR_ERANGE, "%s", "no report"), GR_ERANGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_conversions),
        cmocka_unit_test(test_unknown_and_truncation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
