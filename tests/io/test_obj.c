/*
 * test_obj.c - the Wavefront OBJ reader and writer: every face-corner form,
 * negative and forward indices, fan triangulation order, ignored statements,
 * comments, CRLF and line continuations, each error message with its line,
 * allocation failures at every point (GR_ENOMEM, nothing leaked), and a
 * write/read round trip through a temporary directory.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "grotto/io.h"
#include "gr_test.h"

static gr_status parse(const char *text, gr_mesh_data *m, gr_error *err)
{
    return gr_obj_parse(text, strlen(text), "cave.obj", NULL, m, err);
}

static void expect_error(const char *text, gr_status code, const char *msg)
{
    gr_mesh_data m;
    gr_error err;
    gr_error_clear(&err);
    assert_int_equal(parse(text, &m, &err), code);
    assert_int_equal(err.code, code);
    assert_string_equal(err.msg, msg);
    assert_null(m.verts);
    assert_null(m.idx);
    assert_int_equal(m.n_verts, 0);
    assert_int_equal(m.n_tris, 0);
}

static void expect_idx(const gr_mesh_data *m, const uint32_t *want, uint32_t n_tris)
{
    uint32_t i = 0;
    assert_int_equal(m->n_tris, n_tris);
    for (i = 0; i < 3 * n_tris; i++) {
        assert_int_equal(m->idx[i], want[i]);
    }
}

/* ---- reading ----------------------------------------------------------------- */

static void test_triangle(void **state)
{
    gr_mesh_data m;
    gr_error err;
    gr_mesh view;
    static const uint32_t want[] = {0, 1, 2};
    (void)state;
    assert_int_equal(parse("v 0 0 0\nv 1 0 0\nv 0 1.5 -2e-1\nf 1 2 3\n", &m, &err), GR_OK);
    assert_int_equal(m.n_verts, 3);
    expect_idx(&m, want, 1);
    assert_true(m.verts[2].y == 1.5f && m.verts[2].z == -0.2f && m.verts[1].x == 1.0f);
    view = gr_mesh_data_view(&m);
    assert_ptr_equal(view.verts, m.verts);
    assert_ptr_equal(view.idx, m.idx);
    assert_int_equal(view.n_verts, 3);
    assert_int_equal(view.n_tris, 1);
    gr_mesh_data_free(&m);
    assert_null(m.verts);
    assert_int_equal(m.n_tris, 0);
}

static void test_fan(void **state)
{
    gr_mesh_data m;
    gr_error err;
    /* A quad and a pentagon: (c1 c2 c3), (c1 c3 c4), (c1 c4 c5). */
    static const uint32_t want[] = {0, 1, 2, 0, 2, 3, 4, 0, 1, 4, 1, 2, 4, 2, 3};
    (void)state;
    assert_int_equal(parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 2 2\n"
                           "f 1 2 3 4\nf 5 1 2 3 4\n",
                           &m, &err),
                     GR_OK);
    expect_idx(&m, want, 5);
    gr_mesh_data_free(&m);
}

static void test_corner_forms(void **state)
{
    gr_mesh_data m;
    gr_error err;
    static const uint32_t want[] = {0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 2, 1, 0};
    (void)state;
    assert_int_equal(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
                           "f 1 2 3\n"
                           "f 1/1 2/1 3/1\n"
                           "f 1//1 2//1 3//1\n"
                           "f 1/1/1 2/1/1 3/1/1\n"
                           "f +3/-1/-1 2//+1 -3\n",
                           &m, &err),
                     GR_OK);
    expect_idx(&m, want, 5);
    gr_mesh_data_free(&m);
}

static void test_negative_indices(void **state)
{
    gr_mesh_data m;
    gr_error err;
    /* -1 is the latest vertex defined so far, not the last of the file. */
    static const uint32_t want[] = {0, 1, 2, 3, 4, 5, 1, 4, 5};
    (void)state;
    assert_int_equal(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                           "v 0 0 1\nv 1 0 1\nv 0 1 1\nf -3 -2 -1\nf 2 -2 -1\n",
                           &m, &err),
                     GR_OK);
    expect_idx(&m, want, 3);
    assert_int_equal(m.n_verts, 6);
    gr_mesh_data_free(&m);
}

static void test_forward_references(void **state)
{
    gr_mesh_data m;
    gr_error err;
    static const uint32_t want[] = {0, 1, 2};
    (void)state;
    assert_int_equal(parse("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", &m, &err), GR_OK);
    expect_idx(&m, want, 1);
    gr_mesh_data_free(&m);
    /* Out of range even at the end: the first bad face line is named. */
    expect_error("v 0 0 0\nf 1 2 3\nf 1 2 9001\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", GR_EFORMAT,
                 "cave.obj:3: face index 9001 out of range (mesh has 3 vertices)");
    expect_error("f 1 2 5\nf 1 2 4\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", GR_EFORMAT,
                 "cave.obj:1: face index 5 out of range (mesh has 3 vertices)");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\nf 1 2 5\nv 1 1 1\n", GR_EFORMAT,
                 "cave.obj:6: face index 5 out of range (mesh has 4 vertices)");
}

static void test_ignored_and_whitespace(void **state)
{
    gr_mesh_data m;
    gr_error err;
    static const uint32_t want[] = {0, 1, 2, 0, 2, 3};
    (void)state;
    assert_int_equal(parse("# a cave\r\n"
                           "mtllib cave.mtl\r\n"
                           "o Grotto\r\n"
                           "\r\n"
                           "   \t\r\n"
                           "g walls floor\r\n"
                           "usemtl rock\r\n"
                           "s off\r\n"
                           "v 0 0 0 1.0   # homogeneous w\r\n"
                           "v\t1 0 0\r\n"
                           "v 1 1 0 0.5 0.2 0.1\r\n"
                           "v 0 1 \\\r\n"
                           "  0\r\n"
                           "vt 0.5 0.5\r\n"
                           "vn 0 0 1\r\n"
                           "l 1 2\r\n"
                           "p 1\r\n"
                           "f 1 2 \\\n3 4 # comment\r\n"
                           "# trailing comment without newline",
                           &m, &err),
                     GR_OK);
    assert_int_equal(m.n_verts, 4);
    expect_idx(&m, want, 2);
    assert_true(m.verts[3].z == 0.0f && m.verts[3].y == 1.0f);
    gr_mesh_data_free(&m);
    /* No final newline. */
    assert_int_equal(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3", &m, &err), GR_OK);
    assert_int_equal(m.n_tris, 1);
    gr_mesh_data_free(&m);
}

static void test_not_nul_terminated(void **state)
{
    /* The parser reads only len bytes: the rest of the buffer is junk. */
    static const char text[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nGARBAGE 1e999999";
    gr_mesh_data m;
    gr_error err;
    (void)state;
    assert_int_equal(gr_obj_parse(text, strlen(text) - 16, "x.obj", NULL, &m, &err), GR_OK);
    assert_int_equal(m.n_tris, 1);
    gr_mesh_data_free(&m);
    /* A number cut by len: "3.5" read as "3.", still a number. */
    assert_int_equal(gr_obj_parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nv 1 2 3.5", 40, "x.obj",
                                  NULL, &m, &err),
                     GR_OK);
    assert_int_equal(m.n_verts, 4);
    assert_true(m.verts[3].z == 3.0f);
    gr_mesh_data_free(&m);
}

static void test_errors(void **state)
{
    (void)state;
    expect_error("", GR_EFORMAT, "cave.obj: no faces");
    expect_error("# nothing\nv 0 0 0\n", GR_EFORMAT, "cave.obj: no faces");
    expect_error("v 0 0 0\nvp 0.5\n", GR_EFORMAT, "cave.obj:2: unknown statement 'vp'");
    expect_error("v 0 0 0\n\n\nbogus stuff\n", GR_EFORMAT, "cave.obj:4: unknown statement 'bogus'");
    expect_error("v 0 0 0\nv 1 0 0 2 \\\n 3\n\nbogus\n", GR_EFORMAT,
                 "cave.obj:2: v has 5 numbers (x y z [w] or x y z r g b)");
    expect_error("v 0 0 0\nv 1 0 \\\n\\\n 2\nvv\n", GR_EFORMAT, "cave.obj:5: unknown statement 'vv'");
    expect_error("v 0 0 0\nv 1 0 0 \\\n 2\n\nbogus\n", GR_EFORMAT,
                 "cave.obj:5: unknown statement 'bogus'");
    expect_error("v 0 0 0\nv 1 0 abc\n", GR_EFORMAT, "cave.obj:2: bad number 'abc'");
    expect_error("v 0 0 0\nv 1 0 1.5.2\n", GR_EFORMAT, "cave.obj:2: bad number '1.5.2'");
    expect_error("v 1 2\n", GR_EFORMAT, "cave.obj:1: v has 2 numbers (x y z [w] or x y z r g b)");
    expect_error("v 1 2 3 4 5 6 7 8\n", GR_EFORMAT,
                 "cave.obj:1: too many numbers in v (x y z [w] or x y z r g b)");
    expect_error("v nan 0 0\n", GR_EFORMAT, "cave.obj:1: number 'nan' is not finite");
    expect_error("v 0 inf 0\n", GR_EFORMAT, "cave.obj:1: number 'inf' is not finite");
    expect_error("v 0 0 1e39\n", GR_EFORMAT, "cave.obj:1: number '1e39' is not finite");
    expect_error("v 0 0 0\nv 1 0 0\nf 1 2\n", GR_EFORMAT,
                 "cave.obj:3: face has 2 corners (needs at least 3)");
    expect_error("v 0 0 0\nf\n", GR_EFORMAT, "cave.obj:2: face has 0 corners (needs at least 3)");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 0 2\n", GR_EFORMAT,
                 "cave.obj:4: face index 0 is invalid (OBJ indices start at 1)");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", GR_EFORMAT,
                 "cave.obj:4: face index -4 out of range (3 vertices defined so far)");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n", GR_ERANGE,
                 "cave.obj:4: face index 99999999999 is too large");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", GR_EFORMAT,
                 "cave.obj:4: bad face corner '3x'");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/\n", GR_EFORMAT,
                 "cave.obj:4: bad face corner '3/'");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 /3\n", GR_EFORMAT,
                 "cave.obj:4: bad face corner '/3'");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n", GR_EFORMAT,
                 "cave.obj:4: bad face corner '3/1/1/1'");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/x\n", GR_EFORMAT,
                 "cave.obj:4: bad texture index in face corner '3/x'");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/0\n", GR_EFORMAT,
                 "cave.obj:4: bad texture index in face corner '3/0'");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3//\n", GR_EFORMAT,
                 "cave.obj:4: bad normal index in face corner '3//'");
    expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/q\n", GR_EFORMAT,
                 "cave.obj:4: bad normal index in face corner '3/1/q'");
    expect_error("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 4\r\n", GR_EFORMAT,
                 "cave.obj:4: face index 4 out of range (mesh has 3 vertices)");
    expect_error("v 0 0 0\nf 1 1 1\n\x01\x02zz\n", GR_EFORMAT,
                 "cave.obj:3: unknown statement '??zz'");
    expect_error("v 0 0 0\nf 1 1 1\naaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\n", GR_EFORMAT,
                 "cave.obj:3: unknown statement 'aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa...'");
}

static void test_null_name_and_err(void **state)
{
    gr_mesh_data m;
    gr_error err;
    (void)state;
    assert_int_equal(gr_obj_parse("x\n", 2, NULL, NULL, &m, &err), GR_EFORMAT);
    assert_string_equal(err.msg, "(obj):1: unknown statement 'x'");
    assert_int_equal(gr_obj_parse("x\n", 2, "a.obj", NULL, &m, NULL), GR_EFORMAT);
    assert_int_equal(gr_obj_parse(NULL, 0, "a.obj", NULL, &m, &err), GR_EFORMAT);
    assert_string_equal(err.msg, "a.obj: no faces");
}

/* A mesh big enough to make the arrays grow several times. */
static char *big_obj(int n, size_t *len)
{
    size_t cap = (size_t)n * 64 + 64, off = 0;
    char *s = (char *)malloc(cap);
    int i = 0;
    assert_non_null(s);
    for (i = 0; i < n; i++) {
        off += (size_t)snprintf(s + off, cap - off, "v %d 0 %d\n", i, i % 7);
        if (i >= 2) {
            off += (size_t)snprintf(s + off, cap - off, "f %d %d -1\n", i - 1, i);
        }
    }
    *len = off;
    return s;
}

static void test_alloc_failures(void **state)
{
    size_t len = 0;
    char *text = big_obj(2000, &len);
    gr_test_counter c;
    gr_allocator a;
    gr_mesh_data m;
    gr_error err;
    long total = 0, k = 0;
    (void)state;
    memset(&c, 0, sizeof c);
    a.realloc = gr_test_count_realloc;
    a.ud = &c;
    assert_int_equal(gr_obj_parse(text, len, "big.obj", &a, &m, &err), GR_OK);
    assert_int_equal(m.n_verts, 2000);
    assert_int_equal(m.n_tris, 1998);
    assert_int_equal(m.idx[3 * 1997 + 2], 1999);
    assert_ptr_equal(m.alloc, &a);
    assert_int_equal(c.live, (long)(2000 * sizeof(gr_vec3) + 1998 * 12));
    gr_mesh_data_free(&m);
    assert_int_equal(c.live, 0);
    assert_int_equal(c.blocks, 0);
    total = c.calls;
    assert_true(total > 4);
    for (k = 1; k <= total; k++) {
        memset(&c, 0, sizeof c);
        c.fail_at = k;
        gr_error_clear(&err);
        assert_int_equal(gr_obj_parse(text, len, "big.obj", &a, &m, &err), GR_ENOMEM);
        assert_int_equal(err.code, GR_ENOMEM);
        assert_non_null(strstr(err.msg, "big.obj"));
        assert_non_null(strstr(err.msg, "out of memory"));
        assert_null(m.verts);
        assert_null(m.idx);
        assert_int_equal(c.live, 0);
        assert_int_equal(c.blocks, 0);
    }
    free(text);
}

/* ---- files ------------------------------------------------------------------ */

static void test_write_and_load(void **state)
{
    gr_vec3 v[4];
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    gr_mesh mesh;
    gr_mesh_data back;
    gr_error err;
    char path[128];
    uint32_t i = 0;
    (void)state;
    v[0] = gr_v3(0.1f, -2.5f, 3.0e-7f);
    v[1] = gr_v3(1.0f / 3.0f, 16777217.0f, -0.0f);
    v[2] = gr_v3(1e30f, -1e-30f, 0.7f);
    v[3] = gr_v3(123.456f, 7.0f, 8.0f);
    mesh.verts = v;
    mesh.idx = idx;
    mesh.n_verts = 4;
    mesh.n_tris = 2;
    snprintf(path, sizeof path, "%s/cave.obj", gr_test_tmpdir());
    assert_int_equal(gr_obj_write(path, &mesh, &err), GR_OK);
    assert_int_equal(gr_obj_load(path, NULL, &back, &err), GR_OK);
    assert_int_equal(back.n_verts, 4);
    assert_int_equal(back.n_tris, 2);
    for (i = 0; i < 4; i++) {
        /* %.9g round-trips every float bit for bit. */
        assert_memory_equal(&back.verts[i], &v[i], sizeof v[i]);
    }
    assert_memory_equal(back.idx, idx, sizeof idx);
    gr_mesh_data_free(&back);

    /* Bad meshes are refused and leave no file. */
    idx[5] = 4;
    snprintf(path, sizeof path, "%s/bad.obj", gr_test_tmpdir());
    assert_int_equal(gr_obj_write(path, &mesh, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "triangle 1 has index 4 (mesh has 4 vertices)"));
    assert_int_equal(access(path, F_OK), -1);
    idx[5] = 3;
    v[2].y = NAN;
    assert_int_equal(gr_obj_write(path, &mesh, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "vertex 2 is not finite"));
    assert_int_equal(access(path, F_OK), -1);

    /* Loading a missing file is GR_EIO naming it. */
    snprintf(path, sizeof path, "%s/missing.obj", gr_test_tmpdir());
    assert_int_equal(gr_obj_load(path, NULL, &back, &err), GR_EIO);
    assert_non_null(strstr(err.msg, "missing.obj"));
    assert_null(back.verts);
    /* Writing into a directory that does not exist fails cleanly. */
    snprintf(path, sizeof path, "%s/nodir/cave.obj", gr_test_tmpdir());
    v[2].y = 0.0f;
    assert_int_equal(gr_obj_write(path, &mesh, &err), GR_EIO);
}

static void test_load_error_names_path(void **state)
{
    char path[128];
    FILE *f = NULL;
    gr_mesh_data m;
    gr_error err;
    (void)state;
    snprintf(path, sizeof path, "%s/broken.obj", gr_test_tmpdir());
    f = fopen(path, "wb");
    assert_non_null(f);
    fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n", f);
    fclose(f);
    assert_int_equal(gr_obj_load(path, NULL, &m, &err), GR_EFORMAT);
    {
        char want[256];
        snprintf(want, sizeof want, "%s:5: face index 7 out of range (mesh has 3 vertices)", path);
        assert_string_equal(err.msg, want);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_triangle),
        cmocka_unit_test(test_fan),
        cmocka_unit_test(test_corner_forms),
        cmocka_unit_test(test_negative_indices),
        cmocka_unit_test(test_forward_references),
        cmocka_unit_test(test_ignored_and_whitespace),
        cmocka_unit_test(test_not_nul_terminated),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_null_name_and_err),
        cmocka_unit_test(test_alloc_failures),
        cmocka_unit_test(test_write_and_load),
        cmocka_unit_test(test_load_error_names_path),
    };
    return cmocka_run_group_tests(tests, gr_test_tmpdir_setup, gr_test_tmpdir_teardown);
}
