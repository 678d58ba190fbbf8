/*
 * bench_int.h - helpers shared by the CLI's benchmarks (bench.c: `grotto
 * bench bvh`; bench_raster.c: `grotto bench raster`). Not part of the
 * library.
 */
#ifndef GROTTO_CLI_BENCH_INT_H
#define GROTTO_CLI_BENCH_INT_H

/* The median of v[0 .. n) (n >= 1); sorts v in place. */
double bench_median(double *v, int n);

/* (Integer options go through cli_parse_int in cli.h.) */

/* Prints "key": v (6 significant digits) and, unless last, ", ". */
void bench_json_num(const char *key, double v, int last);

/* `grotto bench raster` (bench_raster.c): argv[1] is "raster". */
int cli_bench_raster(int argc, char **argv);
void cli_help_bench_raster(void);

/* `grotto bench transport` (bench_transport.c): argv[1] is "transport". */
int cli_bench_transport(int argc, char **argv);
void cli_help_bench_transport(void);
int cli_bench_paper(int argc, char **argv);
void cli_help_bench_paper(void);

#endif /* GROTTO_CLI_BENCH_INT_H */
