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

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_scene s, before;
    gr_error err;
    size_t pos = 0;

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
    fuzz_scene_round_trip(&s, "the scene after --set");
    return 0;
}
