/*
 * sh_cmd.c - `grotto sh eval` and `grotto sh sky`; `grotto sh gaunt` is
 * handed to cli_sh_gaunt (sh_gaunt_cmd.c).
 *
 * eval: the L*L basis values at a world (y-up) direction, normalised in
 * double first, one per line in index order k = l(l+1)+m, "%.17g" (enough
 * digits to give the double back exactly).
 * sky: the scene's sky projected with gr_sh_project_sky (env maps texel
 * by texel, other skies by a split Gauss rule; docs/sh.md), one line per
 * coefficient "k l m r g b", each value "%.17g". A negative zero prints as
 * 0 (x + 0.0), so equal values print equally. Both outputs depend only
 * on the arguments and the scene: the same bytes on every run.
 */
#include "sh_cmd.h"

#include "cli.h"
#include "grotto/sh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void cli_help_sh(void)
{
    printf("usage: grotto sh eval L X Y Z\n"
           "       grotto sh sky [SCENE] [--bands L] [--set section.key=value]...\n"
           "       grotto sh gaunt L\n"
           "\n"
           "Inspects grotto's real spherical harmonics (docs/sh.md): bands l = 0..L-1,\n"
           "L from 1 to %d, index k = l(l+1)+m.\n"
           "\n"
           "  eval L X Y Z   the L*L basis values y_k at the world direction (X, Y, Z)\n"
           "                 (y up; normalised first, must not be zero), one per line\n"
           "                 in the order of k, %%.17g\n"
           "  sky [SCENE]    the SH coefficients of the sky radiance of SCENE (default:\n"
           "                 the built-in scene), one line per coefficient:\n"
           "                 \"k l m r g b\", values %%.17g; the sun disc is not included\n"
           "    --bands L    bands to project (default 4: the paper's 16 coefficients)\n"
           "    --set K=V    override a scene key; repeatable\n"
           "  gaunt L        every nonzero Gaunt coefficient C_ijk = integral y_i y_j y_k\n"
           "                 for i, j, k < L*L, as \"i j k value\", one per line\n",
           GR_SH_MAX_BANDS);
}

/* A finite real number, the whole string. */
static int parse_real(const char *s, double *out)
{
    char *end = NULL;
    double v = 0.0;
    if (s == NULL || *s == '\0') {
        return 0;
    }
    v = strtod(s, &end);
    if (*end != '\0' || !gr_isfinite(v)) {
        return 0;
    }
    *out = v;
    return 1;
}

static int sh_eval(int argc, char **argv)
{
    double out[GR_SH_MAX_BANDS * GR_SH_MAX_BANDS], d[3];
    gr_error err;
    gr_status st = GR_OK;
    int L = 0, i = 0;

    if (argc == 2 && (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0)) {
        cli_help_sh();
        return 0;
    }
    if (argc != 5) {
        return cli_usage("sh eval needs L X Y Z%s", "");
    }
    if (!cli_parse_int(argv[1], 1, GR_SH_MAX_BANDS, &L)) {
        return cli_usage("sh eval: bands L must be an integer 1..16, got '%s'", argv[1]);
    }
    for (i = 0; i < 3; i++) {
        if (!parse_real(argv[2 + i], &d[i])) {
            return cli_usage("sh eval: direction components must be finite numbers, got '%s'",
                             argv[2 + i]);
        }
    }
    st = gr_sh_eval_dir_d(L, d[0], d[1], d[2], out, &err);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    for (i = 0; i < L * L; i++) {
        /* + 0.0 prints a negative zero as 0 */
        printf("%.17g\n", out[i] + 0.0);
    }
    return (fflush(stdout) == 0) ? 0 : EXIT_RUNTIME;
}

static int sh_sky(int argc, char **argv)
{
    cli_scene_opts o;
    gr_scene scene;
    cli_world w;
    gr_error err;
    gr_status st = GR_OK;
    double *c = NULL;
    int L = 4, i = 0, l = 0, m = 0, n = 0;

    memset(&o, 0, sizeof o);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            cli_help_sh();
            return 0;
        }
        if (strcmp(a, "--bands") == 0) {
            if (i + 1 >= argc) {
                return cli_usage("%s needs a band count 1..16", a);
            }
            if (!cli_parse_int(argv[i + 1], 1, GR_SH_MAX_BANDS, &L)) {
                return cli_usage("--bands must be an integer 1..16, got '%s'", argv[i + 1]);
            }
            i++;
        } else if (strcmp(a, "--set") == 0) {
            if (i + 1 >= argc) {
                return cli_usage("%s needs section.key=value", a);
            }
            if (o.n_sets == (int)(sizeof o.sets / sizeof o.sets[0])) {
                return cli_usage("too many %s options (at most 256)", a);
            }
            o.sets[o.n_sets++] = argv[++i];
        } else if (a[0] == '-' && a[1] != '\0') {
            return cli_usage("unknown option '%s' for sh sky", a);
        } else if (o.path != NULL) {
            return cli_usage("more than one scene file given ('%s')", a);
        } else {
            o.path = a;
        }
    }
    st = cli_load_scene(&o, &scene, &err);
    if (st == GR_OK) {
        st = cli_load_world(&scene, &w, &err);
    }
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    n = L * L;
    c = (double *)malloc(sizeof(double) * 3u * (size_t)n);
    if (c == NULL) {
        cli_free_world(&w);
        return cli_fail(GR_ENOMEM, "out of memory");
    }
    st = gr_sh_project_sky(&w.sky, L, NULL, c, &err);
    cli_free_world(&w);
    if (st != GR_OK) {
        free(c);
        return cli_fail(st, err.msg);
    }
    for (l = 0; l < L; l++) {
        for (m = -l; m <= l; m++) {
            int k = gr_sh_index(l, m);
            printf("%d %d %d %.17g %.17g %.17g\n", k, l, m, c[k] + 0.0, c[n + k] + 0.0,
                   c[(2 * n) + k] + 0.0);
        }
    }
    free(c);
    return (fflush(stdout) == 0) ? 0 : EXIT_RUNTIME;
}

int cli_sh(int argc, char **argv)
{
    const char *sub = (argc > 1) ? argv[1] : NULL;
    if (sub == NULL) {
        return cli_usage("sh needs a subcommand: eval, sky or gaunt%s", "");
    }
    if (strcmp(sub, "-h") == 0 || strcmp(sub, "--help") == 0) {
        cli_help_sh();
        return 0;
    }
    if (strcmp(sub, "eval") == 0) {
        return sh_eval(argc - 1, argv + 1);
    }
    if (strcmp(sub, "sky") == 0) {
        return sh_sky(argc - 1, argv + 1);
    }
    if (strcmp(sub, "gaunt") == 0) {
        return cli_sh_gaunt(argc - 1, argv + 1);
    }
    return cli_usage("unknown sh subcommand '%s' (eval, sky or gaunt)", sub);
}
