/*
 * test_scene_default.c - the built-in scene, the sun convention and
 * gr_scene_validate (src/scene/scene.c): the defaults are the documented
 * numbers and validate, the sun angles map to the documented directions,
 * and each cross-field rule fails with a message naming its keys.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/scene.h"

static void assert_near3(gr_vec3 v, double x, double y, double z, double tol)
{
    if (!(fabs((double)v.x - x) <= tol && fabs((double)v.y - y) <= tol &&
          fabs((double)v.z - z) <= tol)) {
        fail_msg("got (%.9g %.9g %.9g), want (%.9g %.9g %.9g)", (double)v.x, (double)v.y,
                 (double)v.z, x, y, z);
    }
}

static void test_defaults(void **state)
{
    gr_scene s, t;
    gr_error err;
    (void)state;
    memset(&s, 0xab, sizeof s);
    memset(&t, 0x55, sizeof t);
    gr_scene_default(&s);
    gr_scene_default(&t);
    /* Every byte defined: two default scenes are identical. */
    assert_memory_equal(&s, &t, sizeof s);
    assert_int_equal(gr_scene_validate(&s, &err), GR_OK);
    assert_int_equal(err.code, GR_OK);

    assert_true(s.camera.position.z == -24.0f && s.camera.position.y == 1.2f);
    assert_true(s.camera.vfov == 65.0f);
    assert_int_equal(s.image.width, 640);
    assert_int_equal(s.image.height, 480);
    assert_int_equal(s.sun.from_angles, 1);
    assert_true(s.sun.elevation == 55.0f && s.sun.azimuth == 180.0f);
    /* The sun stands over the open sea (z > 0) in front of the cliff. */
    assert_true(s.sun.direction.z > 0.0f);
    assert_true(s.sun.angular_radius == 0.265f);
    assert_int_equal(s.sky.kind, GR_SKY_ANALYTIC);
    assert_string_equal(s.sky.envmap, "");
    assert_true(s.water.ior == 1.34f);
    /* Jerlov IB (docs/optics.md) */
    assert_true(s.water.sigma_a.x == 0.2278f && s.water.sigma_a.y == 0.0623f &&
                s.water.sigma_a.z == 0.0235f);
    assert_true(s.water.depth == 16.0f);
    assert_int_equal(s.cave.builtin, 1);
    assert_int_equal(s.cave.none, 0);
    assert_int_equal(s.render.method, GR_METHOD_FAST);
    assert_int_equal(s.render.spp, 64);
    assert_int_equal(s.render.samples, 1);
    assert_int_equal(s.render.extent_auto, 1);
    assert_int_equal(s.render.paper_interface, 0);
    assert_int_equal(s.render.above_water_only, 0);
    assert_int_equal(s.render.floor_grid[0], 32);
    assert_int_equal(s.render.volume_grid[2], 8);
    assert_int_equal(s.render.rays, 3072);
    assert_int_equal(s.render.sh_bands, 4);
    assert_int_equal(s.render.steps, 32);
    assert_string_equal(s.base_dir, "");
    assert_string_equal(s.source, "");
    assert_int_equal(s.cave.obj_line, 0);
    assert_int_equal(s.sky.envmap_line, 0);
}

static void test_sun_angles(void **state)
{
    gr_vec3 d;
    double c = cos(55.0 * 3.14159265358979323846 / 180.0);
    double sn = sin(55.0 * 3.14159265358979323846 / 180.0);
    (void)state;
    /* direction = (cos e sin a, sin e, -cos e cos a) */
    assert_near3(gr_sun_direction_from_angles(0.0f, 0.0f), 0.0, 0.0, -1.0, 1e-6);
    assert_near3(gr_sun_direction_from_angles(0.0f, 90.0f), 1.0, 0.0, 0.0, 1e-6);
    assert_near3(gr_sun_direction_from_angles(0.0f, 180.0f), 0.0, 0.0, 1.0, 1e-6);
    assert_near3(gr_sun_direction_from_angles(0.0f, -90.0f), -1.0, 0.0, 0.0, 1e-6);
    assert_near3(gr_sun_direction_from_angles(90.0f, 37.0f), 0.0, 1.0, 0.0, 1e-6);
    assert_near3(gr_sun_direction_from_angles(55.0f, 180.0f), 0.0, sn, c, 1e-6);
    d = gr_sun_direction_from_angles(-30.0f, 45.0f);
    assert_true(d.y < 0.0f);
    assert_true(fabs(sqrt((double)(d.x * d.x + d.y * d.y + d.z * d.z)) - 1.0) < 1e-6);
}

static void expect_invalid(const gr_scene *s, const char *needle)
{
    gr_error err;
    assert_int_equal(gr_scene_validate(s, &err), GR_EINVAL);
    if (strstr(err.msg, needle) == NULL) {
        fail_msg("message '%s' does not name '%s'", err.msg, needle);
    }
}

static void test_validate(void **state)
{
    gr_scene s;
    (void)state;
    gr_scene_default(&s);
    s.camera.look_at = s.camera.position;
    expect_invalid(&s, "camera.look_at equals camera.position");

    gr_scene_default(&s);
    s.camera.position.y = 0.0f;
    expect_invalid(&s, "camera.position is not above the water");
    s.camera.position.y = -2.0f;
    expect_invalid(&s, "camera.position is not above the water");

    gr_scene_default(&s);
    s.camera.position = gr_v3(0.0f, 1.0f, 0.0f);
    s.camera.look_at = gr_v3(0.0f, 6.0f, 0.0f);
    expect_invalid(&s, "camera.up");
    s.camera.up = gr_v3(0.0f, -3.0f, 0.0f);
    expect_invalid(&s, "camera.up");
    s.camera.up = gr_v3(0.0f, 0.0f, 0.0f);
    expect_invalid(&s, "camera.up");
    s.camera.up = gr_v3(0.0f, 0.0f, 1.0f);
    assert_int_equal(gr_scene_validate(&s, NULL), GR_OK);

    gr_scene_default(&s);
    s.sun.direction = gr_v3(0.0f, 0.0f, 0.0f);
    expect_invalid(&s, "sun.direction");

    gr_scene_default(&s);
    s.sky.kind = GR_SKY_ENVMAP;
    expect_invalid(&s, "sky.envmap");
    s.sky.envmap[0] = 'a';
    assert_int_equal(gr_scene_validate(&s, NULL), GR_OK);

    gr_scene_default(&s);
    s.cave.builtin = 0;
    expect_invalid(&s, "cave.mesh");

    assert_int_equal(gr_scene_validate(NULL, NULL), GR_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_sun_angles),
        cmocka_unit_test(test_validate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
