/*
 * osmesa_anchor.c - Mesa's llvmpipe through OSMesa as the rasterizer anchor
 * of `grotto bench raster` (bench/raster_anchor.h): legacy OpenGL 1.x
 * client vertex arrays drawing the very triangles our rasterizer gets,
 * through the same projection, into a 640 x 480 RGBA + 24-bit depth buffer
 * in memory. Compiled into the CLI only (GR_OSMESA=1 when the Makefile
 * finds <GL/osmesa.h> and -lOSMesa); with GR_OSMESA=0 a stub that reports
 * it as not installed. The library never links it.
 */
/* setenv (LP_NUM_THREADS) is POSIX, not C99. */
#define _POSIX_C_SOURCE 200112L

#include "raster_anchor.h"

#include <stddef.h>

#ifndef GR_OSMESA
#define GR_OSMESA 0
#endif

#if GR_OSMESA

#include <stdio.h>
#include <stdlib.h>
/* Mesa's headers are not written for -Wpedantic -Wstrict-prototypes; keep
 * their warnings out of ours. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wstrict-prototypes"
#include <GL/gl.h>
#include <GL/osmesa.h>
#pragma GCC diagnostic pop

struct gl_anchor {
    OSMesaContext ctx;
    int width, height;
    unsigned char *rgba; /* width * height * 4 */
};

static char gl_name[160] = "OSMesa";

int gl_anchor_available(void) { return 1; }

const char *gl_anchor_name(void) { return gl_name; }

gl_anchor *gl_anchor_create(int width, int height, int threads)
{
    gl_anchor *a = (gl_anchor *)calloc(1, sizeof *a);
    const char *renderer, *version;
    if (a == NULL) {
        return NULL;
    }
    if (threads > 0 && getenv("LP_NUM_THREADS") == NULL) {
        /* llvmpipe reads this when it creates its screen: as many
         * rasterizer threads as our all-threads run uses. */
        char buf[16];
        snprintf(buf, sizeof buf, "%d", threads);
        (void)setenv("LP_NUM_THREADS", buf, 0);
    }
    a->width = width;
    a->height = height;
    a->rgba = (unsigned char *)malloc((size_t)width * (size_t)height * 4u);
    a->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (a->rgba == NULL || a->ctx == NULL
        || !OSMesaMakeCurrent(a->ctx, a->rgba, GL_UNSIGNED_BYTE, width, height)) {
        gl_anchor_free(a);
        return NULL;
    }
    renderer = (const char *)glGetString(GL_RENDERER);
    version = (const char *)glGetString(GL_VERSION);
    snprintf(gl_name, sizeof gl_name, "%s, GL %s", (renderer != NULL) ? renderer : "OSMesa",
             (version != NULL) ? version : "?");
    glViewport(0, 0, width, height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE); /* double-sided, as ours */
    glDisable(GL_LIGHTING);
    glDisable(GL_DITHER);
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClearDepth(1.0);
    glColor4f(1.0f, 1.0f, 1.0f, 1.0f);
    glEnableClientState(GL_VERTEX_ARRAY);
    return a;
}

void gl_anchor_matrices(gl_anchor *a, const float proj[16], const float view[16])
{
    (void)a;
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(proj);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixf(view);
}

void gl_anchor_draw(gl_anchor *a, const gr_mesh *meshes, int n)
{
    int k;
    (void)a;
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    for (k = 0; k < n; k++) {
        /* gr_vec3 is three packed floats. */
        glVertexPointer(3, GL_FLOAT, (GLsizei)sizeof(gr_vec3), meshes[k].verts);
        glDrawElements(GL_TRIANGLES, (GLsizei)(3u * meshes[k].n_tris), GL_UNSIGNED_INT,
                       meshes[k].idx);
    }
    glFinish();
}

long gl_anchor_covered(gl_anchor *a)
{
    long n = 0;
    size_t i, m = (size_t)a->width * (size_t)a->height;
    for (i = 0; i < m; i++) {
        n += a->rgba[(4u * i) + 3u] != 0;
    }
    return n;
}

void gl_anchor_free(gl_anchor *a)
{
    if (a == NULL) {
        return;
    }
    if (a->ctx != NULL) {
        OSMesaDestroyContext(a->ctx);
    }
    free(a->rgba);
    free(a);
}

#else /* GR_OSMESA */

int gl_anchor_available(void) { return 0; }

const char *gl_anchor_name(void) { return "llvmpipe: not installed (apt-get install libosmesa6-dev)"; }

gl_anchor *gl_anchor_create(int width, int height, int threads)
{
    (void)width;
    (void)height;
    (void)threads;
    return NULL;
}

void gl_anchor_matrices(gl_anchor *a, const float proj[16], const float view[16])
{
    (void)a;
    (void)proj;
    (void)view;
}

void gl_anchor_draw(gl_anchor *a, const gr_mesh *meshes, int n)
{
    (void)a;
    (void)meshes;
    (void)n;
}

long gl_anchor_covered(gl_anchor *a)
{
    (void)a;
    return 0;
}

void gl_anchor_free(gl_anchor *a) { (void)a; }

#endif /* GR_OSMESA */
