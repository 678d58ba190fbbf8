/*
 * fuzz_obj.c - libFuzzer target for Wavefront OBJ: gr_obj_parse through a
 * checking allocator (docs/robustness.md).
 *
 * Checked besides memory safety: on success at least one triangle, every
 * index below the vertex count, every vertex finite, and the arrays freed
 * with the sizes they were allocated with; on failure one line and no
 * memory kept.
 */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_allocator a;
    fuzz_alloc_state as;
    gr_mesh_data m;
    gr_error err;
    gr_status st = GR_OK;
    size_t i = 0;

    fuzz_alloc_init(&a, &as);
    memset(&err, 0, sizeof err);
    st = gr_obj_parse((const char *)data, size, "fuzz.obj", &a, &m, &err);
    if (st != GR_OK) {
        fuzz_check_error(st, &err);
        fuzz_require(m.verts == NULL && m.idx == NULL && m.n_verts == 0 && m.n_tris == 0);
        fuzz_require(as.live == 0);
        return 0;
    }
    fuzz_require(m.n_tris > 0 && m.n_verts > 0 && m.verts != NULL && m.idx != NULL);
    fuzz_require(m.alloc == &a);
    for (i = 0; i < (size_t)m.n_tris * 3u; i++) {
        fuzz_require(m.idx[i] < m.n_verts);
    }
    for (i = 0; i < m.n_verts; i++) {
        gr_vec3 v = m.verts[i];
        fuzz_require(v.x - v.x == 0.0f && v.y - v.y == 0.0f && v.z - v.z == 0.0f);
    }
    gr_mesh_data_free(&m);
    fuzz_require(as.live == 0);
    return 0;
}
