/*
 * fuzz_set.c - libFuzzer target for the CLI's --set overrides: the input is
 * split at '\n' into assignments "section.key=value", each applied with
 * gr_scene_set to the scene the previous ones left (starting from the
 * default scene), as `grotto render --set ... --set ...` does
 * (docs/robustness.md).
 *
 * Checked besides memory safety: a refused assignment leaves the scene
 * untouched and reports one line naming the override ("--set ..."); the
 * final scene prints to a text that parses back to a scene printing the
 * same text.
 */
#include "fuzz_common.h"

static char *format_scene(const gr_scene *s, size_t *len)
{
    size_t n = gr_scene_format(s, NULL, 0);
    char *buf = (char *)malloc(n + 1);
    fuzz_require(buf != NULL);
    fuzz_require(gr_scene_format(s, buf, n + 1) == n);
    *len = n;
    return buf;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_scene s, before, again;
    gr_error err;
    size_t pos = 0;
    char *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;

    gr_scene_default(&s);
    while (pos < size) {
        size_t end = pos;
        char *one = NULL;
        gr_status st = GR_OK;
        while (end < size && data[end] != '\n') {
            end++;
        }
        /* An exactly sized C string (stops at an embedded NUL, as argv would). */
        one = fuzz_strndup(data + pos, end - pos);
        memcpy(&before, &s, sizeof s);
        memset(&err, 0, sizeof err);
        st = gr_scene_set(&s, one, &err);
        if (st != GR_OK) {
            fuzz_check_error(st, &err);
            fuzz_require(strncmp(err.msg, "--set", 5) == 0);
            fuzz_require(memcmp(&s, &before, sizeof s) == 0);
        } else {
            fuzz_require(err.code == GR_OK);
        }
        free(one);
        pos = end + 1;
    }
    a = format_scene(&s, &na);
    gr_scene_default(&again);
    if (gr_scene_parse(a, na, "fuzz.ini", &again, &err) != GR_OK) {
        fprintf(stderr, "scene after --set does not print to a parsable file: %s\n", err.msg);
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
