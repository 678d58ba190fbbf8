/*
 * fuzz_scene.c - libFuzzer target for scene files: gr_scene_parse on top of
 * the default scene (docs/robustness.md).
 *
 * Checked besides memory safety (ASan, UBSan): a failed parse leaves the
 * scene untouched and reports one line; a successful one prints
 * (gr_scene_format) to a text that parses again, and that second scene
 * prints to the same text (the format's round trip, docs/scene.md).
 */
#include "fuzz_common.h"

/* The scene printed into a malloc'ed, exactly sized string. */
static char *format_scene(const gr_scene *s, size_t *len)
{
    size_t n = gr_scene_format(s, NULL, 0);
    char *buf = (char *)malloc(n + 1);
    fuzz_require(buf != NULL);
    fuzz_require(gr_scene_format(s, buf, n + 1) == n);
    fuzz_require(strlen(buf) == n);
    *len = n;
    return buf;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_scene s, before, again;
    gr_error err;
    gr_status st = GR_OK;
    char *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;

    gr_scene_default(&s);
    memcpy(&before, &s, sizeof s);
    memset(&err, 0, sizeof err);
    st = gr_scene_parse((const char *)data, size, "fuzz.ini", &s, &err);
    if (st != GR_OK) {
        fuzz_check_error(st, &err);
        fuzz_require(memcmp(&s, &before, sizeof s) == 0);
        return 0;
    }
    a = format_scene(&s, &na);
    gr_scene_default(&again);
    st = gr_scene_parse(a, na, "fuzz.ini", &again, &err);
    if (st != GR_OK) {
        fprintf(stderr, "printed scene does not parse: %s\n", err.msg);
        abort();
    }
    b = format_scene(&again, &nb);
    if (na != nb || memcmp(a, b, na) != 0) {
        fprintf(stderr, "round trip differs:\n--- first\n%s\n--- second\n%s\n", a, b);
        abort();
    }
    free(a);
    free(b);
    return 0;
}
