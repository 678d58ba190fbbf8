/*
 * sh_gaunt_cmd.c - `grotto sh gaunt L`: every nonzero real Gaunt
 * coefficient C_ijk = integral of y_i y_j y_k for L bands, for inspection
 * and for checking against independent computations.
 *
 * Output (stdout): one line "i j k value" per nonzero entry, value printed
 * with %.17g (round-trips the double), ALL index orders, sorted
 * lexicographically by (i, j, k) - exactly the gr_sh_gaunt_build table
 * (docs/sh.md, "Gaunt tensor"). Indices are k = l(l+1)+m.
 * Errors: L missing, not a plain decimal integer, or outside
 * 1..GR_SH_MAX_BANDS: "grotto: sh gaunt: L must be an integer in 1..16",
 * exit 2. Out of memory or a failed write: exit 1.
 */
#include "cli.h"
#include "sh_cmd.h" /* cli_sh_gaunt; cli_sh dispatches "gaunt" here */
#include "grotto/sh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The error message spells the limit out. */
GR_STATIC_ASSERT(GR_SH_MAX_BANDS == 16, gaunt_cli_message_says_16);

/* A plain decimal integer in 1..GR_SH_MAX_BANDS, else 0: digits only (no
 * sign, no spaces); leading zeros are allowed ("08" is 8). */
static int parse_bands(const char *s)
{
    int v = 0;
    const char *p = s;
    if (s == NULL || *s == '\0') {
        return 0;
    }
    for (; *p != '\0'; p++) {
        if (*p < '0' || *p > '9') {
            return 0;
        }
        v = (v * 10) + (*p - '0');
        if (v > GR_SH_MAX_BANDS) {
            return 0; /* also stops overflow on long inputs */
        }
    }
    return (v >= 1) ? v : 0;
}

int cli_sh_gaunt(int argc, char **argv)
{
    gr_sh_gaunt_entry *t = NULL;
    gr_error err;
    size_t cnt, n = 0, e;
    gr_status st;
    int bands;

    if (argc == 2 && (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0)) {
        printf("usage: grotto sh gaunt L\n"
               "\n"
               "Prints every nonzero real Gaunt coefficient C_ijk (the integral of\n"
               "y_i y_j y_k over the sphere) for L bands, L in 1..%d, as `i j k value`\n"
               "(%%.17g), one per line, all index orders, sorted by (i, j, k).\n"
               "Indices are k = l(l+1)+m; docs/sh.md has the basis.\n",
               GR_SH_MAX_BANDS);
        return 0;
    }
    bands = (argc == 2) ? parse_bands(argv[1]) : 0;
    if (bands == 0) {
        return cli_fail(GR_EINVAL, "sh gaunt: L must be an integer in 1..16");
    }
    cnt = gr_sh_gaunt_count(bands);
    t = malloc(cnt * sizeof *t);
    if (t == NULL) {
        return cli_fail(GR_ENOMEM, "sh gaunt: out of memory");
    }
    st = gr_sh_gaunt_build(bands, t, cnt, &n, &err);
    if (st != GR_OK) {
        free(t);
        return cli_fail(st, err.msg);
    }
    for (e = 0; e < n; e++) {
        printf("%u %u %u %.17g\n", (unsigned)t[e].i, (unsigned)t[e].j, (unsigned)t[e].k, t[e].c);
    }
    free(t);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fputs("grotto: sh gaunt: cannot write the output\n", stderr);
        return EXIT_RUNTIME;
    }
    return 0;
}
