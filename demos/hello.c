/*
 * hello.c - the smallest program built on the installed library: renders
 * the built-in Blue Grotto by the default model (the paper's precomputed
 * fields of transmitted light and occluded reflection, and the glow's grid
 * of multiple scattering) at 160x120 through the whole-pipeline API of
 * grotto/render.h, and writes it as a PPM exposed as the scene says (by
 * default automatically, from the image itself).
 *
 *   cc hello.c $(pkg-config --cflags --libs grotto) -o hello && ./hello out.ppm
 */
#include <grotto/io.h>
#include <grotto/render.h>

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    gr_scene scene;
    gr_renderer_desc desc = {0};
    gr_renderer r;
    gr_image img;
    gr_error err;
    size_t bytes = 0;
    void *mem = NULL;
    float stops = 0.0f;
    int code = 1;

    if (argc != 2) {
        fprintf(stderr, "usage: hello OUT.ppm\n");
        return 2;
    }
    gr_scene_default(&scene); /* render.method = fast: the paper's */
    scene.image.width = 160;
    scene.image.height = 120;
    desc.scene = &scene; /* the built-in cave, one thread */
    img.width = scene.image.width;
    img.height = scene.image.height;
    img.rgb = malloc(sizeof *img.rgb * 3 * (size_t)img.width * (size_t)img.height);
    if (gr_renderer_size(&desc, &bytes, &err) != GR_OK) {
        goto fail;
    }
    mem = malloc(bytes);
    if (mem == NULL || img.rgb == NULL) {
        fprintf(stderr, "hello: out of memory (%zu bytes)\n", bytes);
        goto done;
    }
    /* The precompute runs in the first frame (gr_renderer_precompute and
     * gr_renderer_load_fields let a program do it, or skip it, itself). */
    if (gr_renderer_init(&r, &desc, mem, bytes, &err) != GR_OK ||
        gr_renderer_frame(&r, 0.0, &img, &err) != GR_OK) {
        goto fail;
    }
    stops = scene.image.exposure;
    if (scene.image.exposure_auto) {
        (void)gr_image_auto_exposure(&img, &stops); /* log-average as middle grey */
    }
    if (gr_image_write_tone(argv[1], &img, stops, (gr_tone)scene.image.tone, &err) != GR_OK) {
        goto fail;
    }
    printf("hello: wrote %s (%dx%d, %zu bytes of renderer, exposure %.2f stops)\n", argv[1],
           img.width, img.height, bytes, (double)stops);
    code = 0;
    goto done;
fail:
    fprintf(stderr, "hello: %s\n", err.msg);
done:
    free(mem);
    free(img.rgb);
    return code;
}
