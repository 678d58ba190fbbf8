/*
 * hello.c - the smallest program built on the installed library: renders
 * the built-in Blue Grotto scene at 160x120 and writes it as a PPM, exposed
 * as the scene says (by default automatically, from the image itself).
 *
 *   cc hello.c $(pkg-config --cflags --libs grotto) -o hello && ./hello out.ppm
 */
#include <grotto/geom.h>
#include <grotto/io.h>
#include <grotto/scene.h>
#include <grotto/shade.h>
#include <grotto/sky.h>

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    gr_scene scene;
    gr_sky sky;
    gr_first_light fl;
    gr_image img;
    gr_mesh mesh;
    gr_error err;
    uint32_t nv = 0, nt = 0;
    gr_vec3 *verts = NULL, *normals = NULL;
    uint32_t *idx = NULL;
    gr_real *skyvis = NULL;
    int code = 1;
    float stops = 0.0f;

    if (argc != 2) {
        fprintf(stderr, "usage: hello OUT.ppm\n");
        return 2;
    }
    gr_scene_default(&scene);
    scene.image.width = 160;
    scene.image.height = 120;
    gr_cave_builtin_counts(&nv, &nt);
    verts = malloc(sizeof *verts * nv);
    idx = malloc(sizeof *idx * 3 * nt);
    normals = malloc(sizeof *normals * nv);
    skyvis = malloc(sizeof *skyvis * 6 * nv);
    img.width = scene.image.width;
    img.height = scene.image.height;
    img.rgb = malloc(sizeof *img.rgb * 3 * (size_t)img.width * (size_t)img.height);
    if (verts == NULL || idx == NULL || normals == NULL || skyvis == NULL || img.rgb == NULL) {
        fprintf(stderr, "hello: out of memory\n");
        goto done;
    }
    gr_cave_builtin_build(verts, idx, &mesh);
    if (gr_sky_init(&sky, &scene.sky, &scene.sun, NULL, &err) != GR_OK ||
        gr_fl_init(&fl, &scene, &mesh, NULL /* no BVH: the exhaustive loop */, &sky, img.width,
                   img.height, normals, skyvis, &err) !=
            GR_OK) {
        fprintf(stderr, "hello: %s\n", err.msg);
        goto done;
    }
    gr_fl_prepare_range(&fl, 0, mesh.n_verts);
    gr_fl_render_rows(&fl, 0, img.height, &img);
    /* image.exposure = auto (the default): the exposure that shows the
     * image's log-average luminance as middle grey. */
    stops = scene.image.exposure;
    if (scene.image.exposure_auto) {
        (void)gr_image_auto_exposure(&img, &stops);
    }
    if (gr_image_write_tone(argv[1], &img, stops, (gr_tone)scene.image.tone, &err) != GR_OK) {
        fprintf(stderr, "hello: %s\n", err.msg);
        goto done;
    }
    printf("hello: wrote %s (%dx%d, exposure %.2f stops)\n", argv[1], img.width, img.height,
           (double)stops);
    code = 0;
done:
    free(verts);
    free(idx);
    free(normals);
    free(skyvis);
    free(img.rgb);
    return code;
}
