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

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_scene s, before;
    gr_error err;
    gr_status st = GR_OK;

    gr_scene_default(&s);
    memcpy(&before, &s, sizeof s);
    memset(&err, 0, sizeof err);
    st = gr_scene_parse((const char *)data, size, "fuzz.ini", &s, &err);
    if (st != GR_OK) {
        fuzz_check_error(st, &err);
        fuzz_require(memcmp(&s, &before, sizeof s) == 0);
        return 0;
    }
    fuzz_scene_round_trip(&s, "the parsed scene");
    return 0;
}
