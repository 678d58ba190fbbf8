/*
 * test_camera.c - gr_camera_init / gr_camera_ray: the basis, the centre
 * and corner rays against tan(fov / 2) computed here in double, symmetry,
 * and the error messages.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/raster.h"
#include "gr_test.h"

#define PI 3.14159265358979323846

static double dotd(gr_vec3 a, gr_vec3 b)
{
    return (double)a.x * (double)b.x + (double)a.y * (double)b.y + (double)a.z * (double)b.z;
}

static gr_camera_desc desc_of(gr_vec3 pos, gr_vec3 at, gr_vec3 up, float vfov)
{
    gr_camera_desc d;
    d.position = pos;
    d.look_at = at;
    d.up = up;
    d.vfov = vfov;
    return d;
}

static void test_basis(void **state)
{
    gr_camera cam;
    gr_error err;
    gr_camera_desc d = desc_of(gr_v3(1.0f, 2.0f, 3.0f), gr_v3(1.0f, 2.0f, -7.0f), gr_v3(0.0f, 1.0f, 0.0f), 60.0f);
    gr_vec3 c;
    (void)state;
    assert_int_equal(gr_camera_init(&cam, &d, 64, 48, &err), GR_OK);
    /* Looking down -z with y up: right is +x, up is +y. */
    gr_test_assert_near((double)cam.fwd.z, -1.0, 1e-7);
    gr_test_assert_near((double)cam.right.x, 1.0, 1e-7);
    gr_test_assert_near((double)cam.up.y, 1.0, 1e-7);
    gr_test_assert_near((double)cam.aspect, 64.0 / 48.0, 1e-7);
    gr_test_assert_near((double)cam.tan_half_h, tan(30.0 * PI / 180.0), 1e-6);

    /* A skewed camera: orthonormal and right-handed, right = fwd x up. */
    d = desc_of(gr_v3(0.5f, 3.0f, 2.0f), gr_v3(-4.0f, -1.0f, -9.0f), gr_v3(0.3f, 1.0f, 0.2f), 45.0f);
    assert_int_equal(gr_camera_init(&cam, &d, 10, 10, &err), GR_OK);
    gr_test_assert_near(dotd(cam.fwd, cam.fwd), 1.0, 1e-6);
    gr_test_assert_near(dotd(cam.right, cam.right), 1.0, 1e-6);
    gr_test_assert_near(dotd(cam.up, cam.up), 1.0, 1e-6);
    gr_test_assert_near(dotd(cam.fwd, cam.right), 0.0, 1e-6);
    gr_test_assert_near(dotd(cam.fwd, cam.up), 0.0, 1e-6);
    gr_test_assert_near(dotd(cam.right, cam.up), 0.0, 1e-6);
    c = gr_v3_cross(cam.fwd, cam.up);
    gr_test_assert_near(dotd(c, cam.right), 1.0, 1e-6);
    /* up leans toward the world up. */
    assert_true(dotd(cam.up, d.up) > 0.0);
}

static void test_centre_and_corners(void **state)
{
    gr_camera cam;
    gr_camera_desc d = desc_of(gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, -1.0f), gr_v3(0.0f, 1.0f, 0.0f), 50.0f);
    const int W = 101, H = 61;
    double th = tan(25.0 * PI / 180.0), aspect = (double)W / H;
    gr_ray r;
    (void)state;
    assert_int_equal(gr_camera_init(&cam, &d, W, H, NULL), GR_OK);

    /* The centre pixel of an odd-sized image looks straight ahead. */
    r = gr_camera_ray(&cam, (float)(W / 2) + 0.5f, (float)(H / 2) + 0.5f);
    gr_test_assert_near((double)r.dir.x, 0.0, 1e-6);
    gr_test_assert_near((double)r.dir.y, 0.0, 1e-6);
    gr_test_assert_near((double)r.dir.z, -1.0, 1e-7);
    assert_true(r.org.x == 0.0f && r.org.y == 0.0f && r.org.z == 0.0f);
    assert_true(r.tmin == 0.0f);
    assert_true(isinf(r.tmax) && r.tmax > 0.0f);

    /* Image corners: top-left (0, 0) is up-left. */
    r = gr_camera_ray(&cam, 0.0f, 0.0f);
    gr_test_assert_near((double)(r.dir.x / -r.dir.z), -aspect * th, 1e-5);
    gr_test_assert_near((double)(r.dir.y / -r.dir.z), th, 1e-5);
    r = gr_camera_ray(&cam, (float)W, (float)H);
    gr_test_assert_near((double)(r.dir.x / -r.dir.z), aspect * th, 1e-5);
    gr_test_assert_near((double)(r.dir.y / -r.dir.z), -th, 1e-5);
    /* Top edge centre: exactly half the vertical fov above the axis. */
    r = gr_camera_ray(&cam, (float)W * 0.5f, 0.0f);
    gr_test_assert_near(acos(-(double)r.dir.z) * 180.0 / PI, 25.0, 1e-3);
    assert_true(r.dir.y > 0.0f);
    /* Pixel (i, j) ray goes through its centre. */
    {
        int i = 7, j = 13;
        r = gr_camera_ray(&cam, (float)i + 0.5f, (float)j + 0.5f);
        gr_test_assert_near((double)(r.dir.x / -r.dir.z), (2.0 * (i + 0.5) / W - 1.0) * aspect * th, 1e-5);
        gr_test_assert_near((double)(r.dir.y / -r.dir.z), (1.0 - 2.0 * (j + 0.5) / H) * th, 1e-5);
    }
}

static void test_symmetry_and_unit(void **state)
{
    gr_camera cam;
    gr_camera_desc d = desc_of(gr_v3(2.0f, 1.0f, 5.0f), gr_v3(0.0f, 0.5f, 0.0f), gr_v3(0.0f, 1.0f, 0.0f), 70.0f);
    const int W = 40, H = 30;
    int i, j;
    (void)state;
    assert_int_equal(gr_camera_init(&cam, &d, W, H, NULL), GR_OK);
    for (j = 0; j < H; j += 3) {
        for (i = 0; i < W; i += 3) {
            gr_ray a = gr_camera_ray(&cam, (float)i + 0.5f, (float)j + 0.5f);
            gr_ray b = gr_camera_ray(&cam, (float)(W - 1 - i) + 0.5f, (float)j + 0.5f);
            gr_ray c = gr_camera_ray(&cam, (float)i + 0.5f, (float)(H - 1 - j) + 0.5f);
            gr_test_assert_near(dotd(a.dir, a.dir), 1.0, 1e-6);
            /* Mirror in the column: same fwd and up parts, opposite right. */
            gr_test_assert_near(dotd(a.dir, cam.fwd), dotd(b.dir, cam.fwd), 1e-6);
            gr_test_assert_near(dotd(a.dir, cam.up), dotd(b.dir, cam.up), 1e-6);
            gr_test_assert_near(dotd(a.dir, cam.right), -dotd(b.dir, cam.right), 1e-6);
            /* Mirror in the row. */
            gr_test_assert_near(dotd(a.dir, cam.right), dotd(c.dir, cam.right), 1e-6);
            gr_test_assert_near(dotd(a.dir, cam.up), -dotd(c.dir, cam.up), 1e-6);
        }
    }
    /* 1 x 1 image: the only pixel looks ahead. */
    assert_int_equal(gr_camera_init(&cam, &d, 1, 1, NULL), GR_OK);
    {
        gr_ray r = gr_camera_ray(&cam, 0.5f, 0.5f);
        gr_test_assert_near(dotd(r.dir, cam.fwd), 1.0, 1e-6);
    }
}

static void expect_error(gr_camera_desc d, int w, int h, const char *key)
{
    gr_camera cam;
    gr_error err;
    memset(&err, 0, sizeof err);
    assert_int_equal(gr_camera_init(&cam, &d, w, h, &err), GR_EINVAL);
    assert_int_equal(err.code, GR_EINVAL);
    if (strstr(err.msg, key) == NULL) {
        fail_msg("message \"%s\" does not name %s", err.msg, key);
    }
    /* NULL err is accepted. */
    assert_int_equal(gr_camera_init(&cam, &d, w, h, NULL), GR_EINVAL);
}

static void test_errors(void **state)
{
    gr_vec3 o = gr_v3(0.0f, 0.0f, 0.0f), up = gr_v3(0.0f, 1.0f, 0.0f);
    gr_vec3 ahead = gr_v3(0.0f, 0.0f, -1.0f);
    (void)state;
    expect_error(desc_of(o, o, up, 60.0f), 8, 8, "camera.look_at");
    expect_error(desc_of(o, gr_v3(0.0f, 5.0f, 0.0f), up, 60.0f), 8, 8, "camera.up is parallel to the view direction");
    expect_error(desc_of(o, gr_v3(0.0f, -5.0f, 0.0f), up, 60.0f), 8, 8, "camera.up is parallel");
    expect_error(desc_of(o, ahead, gr_v3(0.0f, 0.0f, 0.0f), 60.0f), 8, 8, "camera.up");
    expect_error(desc_of(o, ahead, up, 0.0f), 8, 8, "camera.vfov");
    expect_error(desc_of(o, ahead, up, -10.0f), 8, 8, "camera.vfov");
    expect_error(desc_of(o, ahead, up, 179.5f), 8, 8, "camera.vfov");
    expect_error(desc_of(o, ahead, up, (float)NAN), 8, 8, "camera.vfov");
    expect_error(desc_of(o, ahead, up, 60.0f), 0, 8, "image.width");
    expect_error(desc_of(o, ahead, up, 60.0f), 8, -1, "image.height");
    expect_error(desc_of(gr_v3((float)NAN, 0.0f, 0.0f), ahead, up, 60.0f), 8, 8, "camera.position");
    {
        gr_camera cam;
        assert_int_equal(gr_camera_init(&cam, &(gr_camera_desc){ o, ahead, up, 179.0f }, 8, 8, NULL), GR_OK);
        assert_true(cam.tan_half_h > 100.0f);
        /* Nearly (but not) parallel up is fine. */
        assert_int_equal(gr_camera_init(&cam, &(gr_camera_desc){ o, gr_v3(0.01f, 1.0f, 0.0f), up, 60.0f }, 8, 8, NULL), GR_OK);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_basis),
        cmocka_unit_test(test_centre_and_corners),
        cmocka_unit_test(test_symmetry_and_unit),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
