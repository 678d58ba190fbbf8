/*
 * main.c - the grotto program: command dispatch, help and version.
 *
 * Only cli/ and io/ print or touch files; everything here reports errors as
 * one line "grotto: ..." on stderr and exits 0 (success), 1 (runtime
 * failure) or 2 (usage or input error).
 */
#include "cli.h"
#include "sh_cmd.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static void help_main(FILE *f)
{
    fprintf(f,
            "usage: grotto <command> [options]\n"
            "\n"
            "grotto renders sea water under occluders: sea caves like Capri's Blue Grotto.\n"
            "\n"
            "commands:\n"
            "  render [SCENE]        render a scene (default: the built-in Blue Grotto)\n"
            "  scene [SCENE]         print a scene (default: the built-in one) as a scene file\n"
            "  mesh [SCENE] -o FILE  write the scene's cave mesh as Wavefront OBJ\n"
            "  bench bvh [MESH.obj]  benchmark the ray engine (docs/bench.md)\n"
            "  bench raster          benchmark the waves and the rasterizer\n"
            "  bench transport       the paper's fast path: cost, and error against the\n"
            "                        reference integrator (docs/transport.md)\n"
            "  bench paper           the paper's Table 1 and frame time beside ours\n"
            "  sh eval|gaunt|sky     inspect the spherical harmonics (docs/sh.md)\n"
            "  help [COMMAND]        show help for a command\n"
            "\n"
            "options:\n"
            "  -h, --help            show this help\n"
            "  --version             show the version\n"
            "\n"
            "Scene files are documented in docs/scene.md. Exit status: 0 success,\n"
            "1 runtime failure, 2 usage or input error.\n");
}

int cli_fail(gr_status st, const char *msg)
{
    fprintf(stderr, "grotto: %s\n", msg);
    return (st == GR_ENOMEM) ? EXIT_RUNTIME : EXIT_INPUT;
}

int cli_usage(const char *fmt, const char *arg)
{
    fputs("grotto: ", stderr);
    fprintf(stderr, fmt, arg);
    fputs(" (see grotto --help)\n", stderr);
    return EXIT_INPUT;
}

int main(int argc, char **argv)
{
    const char *cmd = (argc > 1) ? argv[1] : NULL;

    if (cmd == NULL) {
        return cli_usage("missing command: render, scene, mesh, bench, sh or help%s", "");
    }
    if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0) {
        help_main(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("grotto %s\n", GR_VERSION_STRING);
        return 0;
    }
    if (strcmp(cmd, "help") == 0) {
        const char *topic = (argc > 2) ? argv[2] : NULL;
        if (topic == NULL) {
            help_main(stdout);
        } else if (strcmp(topic, "render") == 0) {
            cli_help_render();
        } else if (strcmp(topic, "scene") == 0) {
            cli_help_scene();
        } else if (strcmp(topic, "mesh") == 0) {
            cli_help_mesh();
        } else if (strcmp(topic, "bench") == 0) {
            cli_help_bench();
        } else if (strcmp(topic, "sh") == 0) {
            cli_help_sh();
        } else {
            return cli_usage("no help for unknown command '%s'", topic);
        }
        return 0;
    }
    if (strcmp(cmd, "render") == 0) {
        return cli_render(argc - 1, argv + 1);
    }
    if (strcmp(cmd, "scene") == 0) {
        return cli_scene(argc - 1, argv + 1);
    }
    if (strcmp(cmd, "mesh") == 0) {
        return cli_mesh(argc - 1, argv + 1);
    }
    if (strcmp(cmd, "sh") == 0) {
        return cli_sh(argc - 1, argv + 1);
    }
    if (strcmp(cmd, "bench") == 0) {
        return cli_bench(argc - 1, argv + 1);
    }
    return cli_usage("unknown command '%s'", cmd);
}
