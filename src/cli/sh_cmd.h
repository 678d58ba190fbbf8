/*
 * sh_cmd.h - `grotto sh ...`: inspection of the spherical-harmonics module
 * (docs/sh.md). Not part of the library.
 */
#ifndef GROTTO_SH_CMD_H
#define GROTTO_SH_CMD_H

/* `grotto sh SUBCOMMAND ...`; argv[0] is "sh". Dispatches eval and sky
 * (sh_cmd.c) and gaunt (cli_sh_gaunt). Returns the exit code: 0, 1 on a
 * runtime failure, 2 on a usage or input error (one line on stderr). */
int cli_sh(int argc, char **argv);

/* `grotto help sh`: the usage of every subcommand, on stdout. */
void cli_help_sh(void);

/* `grotto sh gaunt L`; argv[0] is "gaunt". Implemented in sh_gaunt_cmd.c
 * (the Gaunt work); same exit codes as cli_sh. */
int cli_sh_gaunt(int argc, char **argv);

#endif /* GROTTO_SH_CMD_H */
