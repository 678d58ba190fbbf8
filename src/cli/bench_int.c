/*
 * bench_int.c - helpers shared by the CLI's benchmarks (bench_int.h): the
 * median every reported time is, and the option and JSON plumbing, so the
 * benchmarks read and print alike.
 */
#include "bench_int.h"

#include <stdio.h>
#include <stdlib.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x < y) ? -1 : ((x > y) ? 1 : 0);
}

double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return ((n & 1) != 0) ? v[n / 2] : (0.5 * (v[(n / 2) - 1] + v[n / 2]));
}

void bench_json_num(const char *key, double v, int last)
{
    printf("\"%s\": %.6g%s", key, v, last ? "" : ", ");
}
