/*
 * bench_glow.c - `grotto bench glow`: the fast path's multiple scattering
 * (the glow) against the reference's, region by region.
 *
 * Both methods render the scene with render.scattering = multiple (the
 * reference with two seeds, so that its own noise is printed beside
 * every ratio). The water pixels are split by where their point on the
 * surface is: under the rock far from the open sky (the dark water under
 * the vault, more than GLOW_NEAR metres from the nearest surface point
 * with open sky above), under the rock near it (the water by the
 * openings), and under the open sky; the rock pixels are the walls. For
 * each region: the mean of the multiply scattered part and of the whole
 * transmitted light per channel, fast / reference, and the second seed /
 * the first; then the relative RMSE over the water pixels per part, and
 * the glow's factor: the transmitted light with multiple scattering over
 * the transmitted light with single, under the vault.
 */
#include "bench_int.h"

#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GLOW_NEAR 8.0f /* m */
#define GLOW_REGIONS 4

static const char *const glow_names[GLOW_REGIONS] = {"vault, deep", "vault, near opening",
                                                     "open water", "walls (rock seen)"};

void cli_help_bench_glow(void)
{
    printf("usage: grotto bench glow [SCENE] [--spp N] [--size WxH] [--set KEY=VALUE]...\n"
           "\n"
           "The fast path's multiple scattering against the reference's (both with\n"
           "render.scattering = multiple; the reference at two seeds): per region - the\n"
           "water under the rock more than 8 m from open sky (the dark water under the\n"
           "vault), under the rock within 8 m of it (by the openings), under the open\n"
           "sky, and the rock seen directly (the walls) - the mean of the multiply\n"
           "scattered light and of the whole transmitted light per channel, fast /\n"
           "reference and the reference's second seed / its first (its noise); the\n"
           "relative RMSE over the water pixels per part; and the glow's factor under\n"
           "the vault (transmitted light, multiple over single scattering).\n"
           "\n"
           "  --spp N     the reference's paths a pixel (default 1024)\n"
           "  --size WxH  the image (default 80x60)\n");
}

/* Region of each pixel: 0..2 for water (see above), 3 for rock seen
 * directly, -1 otherwise. */
static void regions(const gr_scene *s, const cli_world *world, const gr_shader_pixel *px, int w,
                    int h, signed char *reg)
{
    gr_camera cam;
    gr_error err;
    int x = 0, y = 0;
    int have = (gr_camera_init(&cam, &s->camera, w, h, &err) == GR_OK);
    for (y = 0; y < h; y++) {
        for (x = 0; x < w; x++) {
            size_t i = ((size_t)y * (size_t)w) + (size_t)x;
            gr_ray r;
            reg[i] = -1;
            if (!px[i].water) {
                if (px[i].rock.x > 0.0f || px[i].rock.y > 0.0f || px[i].rock.z > 0.0f) {
                    reg[i] = 3;
                }
                continue;
            }
            reg[i] = 2;
            if (!have || world->bvh == NULL || world->mesh.n_tris == 0) {
                continue;
            }
            r = gr_camera_ray(&cam, (gr_real)x + GR_R(0.5), (gr_real)y + GR_R(0.5));
            if (r.dir.y < GR_R(0.0) && r.org.y > GR_R(0.0)) {
                gr_real t = -r.org.y / r.dir.y;
                gr_vec3 p = gr_v3(r.org.x + (t * r.dir.x), GR_R(1e-3), r.org.z + (t * r.dir.z));
                gr_ray up;
                int k = 0, near = 0;
                up.dir = gr_v3(0.0f, 1.0f, 0.0f);
                up.tmin = GR_R(0.0);
                up.tmax = FLT_MAX;
                up.org = p;
                if (!gr_bvh_occluded(world->bvh, &up)) {
                    continue;
                }
                /* under the rock: open sky within GLOW_NEAR? (rings of 1 m,
                 * 16 azimuths; the cosines by the rotation recurrence) */
                for (k = 1; k <= (int)GLOW_NEAR && !near; k++) {
                    gr_real c = GR_R(1.0), sn = GR_R(0.0);
                    const gr_real c16 = GR_R(0.92387953), s16 = GR_R(0.38268343);
                    int a = 0;
                    for (a = 0; a < 16 && !near; a++) {
                        gr_real nc = (c * c16) - (sn * s16);
                        up.org = gr_v3(p.x + ((gr_real)k * c), p.y, p.z + ((gr_real)k * sn));
                        near = !gr_bvh_occluded(world->bvh, &up);
                        sn = (sn * c16) + (c * s16);
                        c = nc;
                    }
                }
                reg[i] = (signed char)(near ? 1 : 0);
            }
        }
    }
}

/* Per region and channel: the mean of part k (7 the multiple part, 1 the
 * transmitted light, -1 the water's whole radiance, reflection and
 * transmission) or of the rock seen directly (region 3). */
static void region_means(const gr_shader_pixel *px, const signed char *reg, size_t n, int k,
                         double out[GLOW_REGIONS][3], size_t cnt[GLOW_REGIONS])
{
    size_t i = 0;
    int r = 0, c = 0;
    for (r = 0; r < GLOW_REGIONS; r++) {
        cnt[r] = 0;
        for (c = 0; c < 3; c++) {
            out[r][c] = 0.0;
        }
    }
    for (i = 0; i < n; i++) {
        gr_vec3 v;
        if (reg[i] < 0) {
            continue;
        }
        v = (reg[i] == 3) ? px[i].rock
            : (k < 0)     ? gr_v3_add(bt_part(&px[i], 0), bt_part(&px[i], 1))
                          : bt_part(&px[i], k);
        out[reg[i]][0] += (double)v.x;
        out[reg[i]][1] += (double)v.y;
        out[reg[i]][2] += (double)v.z;
        cnt[reg[i]]++;
    }
    for (r = 0; r < GLOW_REGIONS; r++) {
        for (c = 0; c < 3 && cnt[r] > 0; c++) {
            out[r][c] /= (double)cnt[r];
        }
    }
}

static double ratio(double a, double b) { return (b > 0.0) ? a / b : 0.0; }

int cli_bench_glow(int argc, char **argv)
{
    cli_scene_opts o;
    gr_scene s;
    cli_world world;
    gr_error err;
    gr_status st = GR_OK;
    int i = 0, all = 0, spp = 1024, aw = 80, ah = 60, k = 0, r = 0, c = 0;
    gr_shader_pixel *ref = NULL, *ref2 = NULL, *fast = NULL, *single = NULL;
    signed char *reg = NULL;
    double t_ref = 0, t_fast = 0;
    memset(&o, 0, sizeof o);
    gr_error_clear(&err);
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            cli_help_bench_glow();
            return 0;
        } else if (strcmp(a, "--spp") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[++i], 1, 1 << 20, &spp)) {
                return cli_usage("--spp '%s': expected an integer in [1, 1048576]", argv[i]);
            }
        } else if (strcmp(a, "--size") == 0 && i + 1 < argc) {
            if (sscanf(argv[i + 1], "%dx%d", &aw, &ah) != 2 || aw < 1 || ah < 1 || aw > 4096 ||
                ah > 4096) {
                return cli_usage("--size '%s': expected WIDTHxHEIGHT up to 4096x4096", argv[i + 1]);
            }
            i++;
        } else if (strcmp(a, "--set") == 0 && i + 1 < argc) {
            if (o.n_sets >= 255) {
                return cli_usage("too many --set options%s", "");
            }
            o.sets[o.n_sets++] = argv[++i];
        } else if (a[0] != '-' && o.path == NULL) {
            o.path = a;
        } else {
            return cli_usage("unknown argument '%s' for bench glow", a);
        }
    }
    o.sets[o.n_sets++] = "render.scattering=multiple";
    st = bt_load(&o, &s, &world, &all, &err);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    {
        gr_scene t = s;
        t.render.method = GR_METHOD_REFERENCE;
        t.render.spp = spp;
        ref = bt_render(&t, &world, aw, ah, all, &t_ref, &err);
        t.render.seed = s.render.seed + 7919u;
        ref2 = (ref != NULL) ? bt_render(&t, &world, aw, ah, all, NULL, &err) : NULL;
        t = s;
        t.render.method = GR_METHOD_FAST;
        fast = (ref2 != NULL) ? bt_render(&t, &world, aw, ah, all, &t_fast, &err) : NULL;
        t.render.multiple = 0;
        single = (fast != NULL) ? bt_render(&t, &world, aw, ah, all, NULL, &err) : NULL;
        reg = (single != NULL) ? (signed char *)malloc((size_t)aw * (size_t)ah) : NULL;
        if (reg == NULL) {
            st = (err.code != GR_OK) ? err.code : gr_error_set(&err, GR_ENOMEM, "out of memory");
        }
    }
    if (st == GR_OK) {
        size_t n = (size_t)aw * (size_t)ah, cnt[GLOW_REGIONS];
        double mf[GLOW_REGIONS][3], mr[GLOW_REGIONS][3], mr2[GLOW_REGIONS][3];
        static const int parts[2] = {7, 1};
        static const char *const pn[2] = {"multiple", "transmission"};
        regions(&s, &world, ref, aw, ah, reg);
        printf("grotto bench glow: %dx%d, reference %d spp x 2 seeds (%.1f s each), fast %.2f s, "
               "%d threads\n",
               aw, ah, spp, t_ref, t_fast, all);
        printf("  region means per channel (R G B): fast / reference   [reference seed 2 / seed 1]\n");
        for (k = 0; k < 2; k++) {
            region_means(fast, reg, n, parts[k], mf, cnt);
            region_means(ref, reg, n, parts[k], mr, cnt);
            region_means(ref2, reg, n, parts[k], mr2, cnt);
            printf("  %s:\n", pn[k]);
            for (r = 0; r < GLOW_REGIONS; r++) {
                if (cnt[r] == 0 || (r == 3 && k == 1)) {
                    continue;
                }
                printf("    %-20s %5lu px  ", glow_names[r], (unsigned long)cnt[r]);
                for (c = 0; c < 3; c++) {
                    printf(" %6.3f", ratio(mf[r][c], 0.5 * (mr[r][c] + mr2[r][c])));
                }
                printf("   [");
                for (c = 0; c < 3; c++) {
                    printf(" %5.2f", ratio(mr2[r][c], mr[r][c]));
                }
                printf(" ]   reference blue %.3g\n", 0.5 * (mr[r][2] + mr2[r][2]));
            }
        }
        printf("  relative RMSE over the water pixels, fast against reference [reference noise]:\n");
        for (k = 1; k < BT_N_PARTS; k++) {
            printf("    %-13s %8.4f  [%.4f]\n", bt_part_names[k], bt_rel_rmse(fast, ref, n, k),
                   bt_rel_rmse(ref2, ref, n, k) / gr_sqrt(2.0));
        }
        printf("  the glow, fast path: with multiple / with single scattering\n");
        for (k = 0; k < 2; k++) {
            region_means(fast, reg, n, (k == 0) ? 1 : -1, mf, cnt);
            region_means(single, reg, n, (k == 0) ? 1 : -1, mr, cnt);
            for (r = 0; r < 3; r++) {
                if (cnt[r] > 0) {
                    printf("    %-13s %-20s R %6.2f  G %6.2f  B %6.2f\n",
                           (k == 0) ? "transmitted" : "water pixel", glow_names[r],
                           ratio(mf[r][0], mr[r][0]), ratio(mf[r][1], mr[r][1]),
                           ratio(mf[r][2], mr[r][2]));
                }
            }
        }
    }
    free(ref);
    free(ref2);
    free(fast);
    free(single);
    free(reg);
    cli_free_world(&world);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    return 0;
}
