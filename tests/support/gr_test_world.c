/*
 * gr_test_world.c - a scene's world for the shading tests, and a
 * transport for the transport tests; see gr_test.h.
 */
#define _POSIX_C_SOURCE 200809L /* posix_memalign */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>

#include "gr_test.h"

void gr_test_world_build(gr_test_world *w)
{
    gr_error err;
    if (w->scene.cave.builtin) {
        uint32_t nv = 0, nt = 0;
        gr_cave_builtin_counts(&nv, &nt);
        w->verts = malloc(sizeof *w->verts * nv);
        w->idx = malloc(sizeof *w->idx * 3 * nt);
        assert_non_null(w->verts);
        assert_non_null(w->idx);
        gr_cave_builtin_build(w->verts, w->idx, &w->mesh);
    }
    if (w->mesh.n_tris > 0) {
        size_t tb = 0, sb = 0;
        assert_int_equal(gr_bvh_build_size(w->mesh.n_tris, NULL, &tb, &sb, &err), GR_OK);
        assert_int_equal(posix_memalign(&w->tree, 16, tb), 0);
        assert_int_equal(posix_memalign(&w->scratch, 16, sb), 0);
        assert_int_equal(gr_bvh_build(&w->mesh, NULL, w->tree, tb, w->scratch, sb, &w->bvh, &err),
                         GR_OK);
    }
    w->normals = malloc(sizeof *w->normals * (w->mesh.n_verts + 1));
    w->skyvis = malloc(sizeof *w->skyvis * 6 * (w->mesh.n_verts + 1));
    assert_non_null(w->normals);
    assert_non_null(w->skyvis);
    assert_int_equal(gr_sky_init(&w->sky, &w->scene.sky, &w->scene.sun, NULL, &err), GR_OK);
}

void gr_test_world_free(gr_test_world *w)
{
    free(w->verts);
    free(w->idx);
    free(w->normals);
    free(w->skyvis);
    free(w->tree);
    free(w->scratch);
}

void gr_test_transport_init(gr_transport *tr, void **mem, const gr_scene *s, const gr_mesh *mesh)
{
    gr_error err;
    size_t bytes = 0;
    assert_int_equal(gr_transport_size(s, &bytes, &err), GR_OK);
    *mem = NULL;
    assert_int_equal(posix_memalign(mem, 16, bytes), 0);
    assert_int_equal(gr_transport_init(tr, s, mesh, NULL, *mem, bytes, &err), GR_OK);
}
