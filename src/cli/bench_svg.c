/*
 * bench_svg.c - the benchmarks' charts (bench_int.h): a log-log scatter
 * plot in SVG 1.1, one series a colour, each point with a tooltip, the
 * Pareto front drawn as a dashed staircase through its points. Written by
 * hand (no library) so that it reads the same in a browser and on GitHub:
 * only <svg>, <g>, <line>, <polyline>, <circle>, <text> and <title>, no
 * scripts, no CSS beyond presentation attributes.
 */
#include "bench_int.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SVG_W 760
#define SVG_H 480
#define SVG_L 84  /* margins: left (the y labels), right (the legend), top, bottom */
#define SVG_R 200
#define SVG_T 44
#define SVG_B 64

/* 14 colours: a sweep with the glow's knobs has 12 series */
static const char *const svg_colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                          "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
                                          "#000080", "#b8860b", "#006400", "#ff00ff"};
#define SVG_N_COLOURS (int)(sizeof svg_colours / sizeof svg_colours[0])

void bench_put(bench_buf *b, const char *fmt, ...)
{
    va_list ap;
    int n = 0;
    if (b->overflow) {
        return;
    }
    va_start(ap, fmt);
    n = vsnprintf(b->p + b->len, b->cap - b->len, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= b->cap - b->len) {
        b->overflow = 1;
        return;
    }
    b->len += (size_t)n;
}

#define put bench_put

/* Text with &, < and > escaped. */
static void put_text(bench_buf *b, const char *s)
{
    for (; *s != '\0'; s++) {
        if (*s == '&') {
            put(b, "&amp;");
        } else if (*s == '<') {
            put(b, "&lt;");
        } else if (*s == '>') {
            put(b, "&gt;");
        } else {
            put(b, "%c", *s);
        }
    }
}

static double log10d(double v) { return gr_log(v) / gr_log(10.0); }

/* 10^k for an integer k, exactly where doubles can. */
static double pow10i(int k)
{
    double v = 1.0;
    int i = 0;
    for (i = 0; i < (k < 0 ? -k : k); i++) {
        v *= 10.0;
    }
    return (k < 0) ? 1.0 / v : v;
}

/* The whole decades [*lo, *hi] about the positive values. */
static void decades(const bench_series *s, int ns, int axis, int *lo, int *hi)
{
    double mn = 0, mx = 0;
    int i = 0, j = 0, any = 0;
    for (i = 0; i < ns; i++) {
        for (j = 0; j < s[i].n; j++) {
            double v = (axis == 0) ? s[i].x[j] : s[i].y[j];
            if (v > 0.0) {
                if (!any || v < mn) {
                    mn = v;
                }
                if (!any || v > mx) {
                    mx = v;
                }
                any = 1;
            }
        }
    }
    if (!any) {
        *lo = 0;
        *hi = 1;
        return;
    }
    *lo = (int)gr_floor(log10d(mn));
    *hi = -(int)gr_floor(-log10d(mx));
    if (*hi <= *lo) {
        *hi = *lo + 1;
    }
}

gr_status bench_svg_chart(const char *path, const char *title, const char *xlabel,
                          const char *ylabel, const bench_series *s, int ns,
                          const unsigned char *front, double floor_y, const char *floor_name,
                          gr_error *err)
{
    bench_buf b;
    int i = 0, j = 0, k = 0, xlo = 0, xhi = 0, ylo = 0, yhi = 0, total = 0, nf = 0;
    double pw = SVG_W - SVG_L - SVG_R, ph = SVG_H - SVG_T - SVG_B;
    double *fx = NULL, *fy = NULL;
    gr_status st = GR_OK;
    for (i = 0; i < ns; i++) {
        total += s[i].n;
    }
    b.cap = 8192u + (size_t)total * 512u + (size_t)ns * 512u;
    b.len = 0;
    b.overflow = 0;
    b.p = (char *)cli_malloc(b.cap);
    fx = (double *)cli_malloc(sizeof(double) * ((size_t)total + 1u));
    fy = (double *)cli_malloc(sizeof(double) * ((size_t)total + 1u));
    if (b.p == NULL || fx == NULL || fy == NULL) {
        free(b.p);
        free(fx);
        free(fy);
        return gr_error_set(err, GR_ENOMEM, "out of memory for the chart %s", path);
    }
    decades(s, ns, 0, &xlo, &xhi);
    decades(s, ns, 1, &ylo, &yhi);
    if (floor_y > 0.0 && floor_name != NULL && (int)gr_floor(log10d(floor_y)) < ylo) {
        ylo = (int)gr_floor(log10d(floor_y));
    }
#define PX(v) (SVG_L + pw * (log10d(v) - (double)xlo) / (double)(xhi - xlo))
#define PY(v) (SVG_T + ph * (1.0 - (log10d(v) - (double)ylo) / (double)(yhi - ylo)))
    put(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    put(&b,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%d\" height=\"%d\" "
        "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"12\">\n",
        SVG_W, SVG_H, SVG_W, SVG_H);
    put(&b, "<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" fill=\"white\"/>\n", SVG_W, SVG_H);
    put(&b, "<text x=\"%d\" y=\"24\" font-size=\"15\" font-weight=\"bold\">", SVG_L);
    put_text(&b, title);
    put(&b, "</text>\n");
    /* the decades: grid lines (fainter at 2 .. 9 times each) and labels */
    put(&b, "<g stroke=\"#f0f0f0\" stroke-width=\"1\">\n");
    for (k = xlo; k < xhi; k++) {
        for (j = 2; j < 10; j++) {
            double x = PX(pow10i(k) * (double)j);
            put(&b, "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\"/>\n", x, SVG_T, x,
                SVG_H - SVG_B);
        }
    }
    for (k = ylo; k < yhi; k++) {
        for (j = 2; j < 10; j++) {
            double y = PY(pow10i(k) * (double)j);
            put(&b, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\"/>\n", SVG_L, y,
                SVG_W - SVG_R, y);
        }
    }
    put(&b, "</g>\n<g stroke=\"#cccccc\" stroke-width=\"1\">\n");
    for (k = xlo; k <= xhi; k++) {
        double x = PX(pow10i(k));
        put(&b, "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\"/>\n", x, SVG_T, x,
            SVG_H - SVG_B);
    }
    for (k = ylo; k <= yhi; k++) {
        double y = PY(pow10i(k));
        put(&b, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\"/>\n", SVG_L, y, SVG_W - SVG_R,
            y);
    }
    put(&b, "</g>\n<g fill=\"#333333\">\n");
    for (k = xlo; k <= xhi; k++) {
        put(&b, "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%g</text>\n", PX(pow10i(k)),
            SVG_H - SVG_B + 18, pow10i(k));
    }
    for (k = ylo; k <= yhi; k++) {
        put(&b, "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n", SVG_L - 6,
            PY(pow10i(k)) + 4.0, pow10i(k));
    }
    put(&b, "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">", SVG_L + pw / 2.0, SVG_H - 18);
    put_text(&b, xlabel);
    put(&b, "</text>\n<text transform=\"translate(20 %.1f) rotate(-90)\" text-anchor=\"middle\">",
        SVG_T + ph / 2.0);
    put_text(&b, ylabel);
    put(&b, "</text>\n</g>\n");
    put(&b, "<rect x=\"%d\" y=\"%d\" width=\"%.0f\" height=\"%.0f\" fill=\"none\" "
            "stroke=\"#333333\"/>\n",
        SVG_L, SVG_T, pw, ph);
    /* the floor: a dotted level, labelled at its right end */
    if (floor_y > 0.0 && floor_name != NULL && log10d(floor_y) <= (double)yhi) {
        put(&b, "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#888888\" "
                "stroke-dasharray=\"2 3\"/>\n",
            SVG_L, PY(floor_y), SVG_W - SVG_R, PY(floor_y));
        double ly = PY(floor_y) + 13.0; /* under the line, or over it near the axis */
        if (ly > (double)(SVG_H - SVG_B) - 2.0) {
            ly = PY(floor_y) - 4.0;
        }
        put(&b, "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\" fill=\"#666666\" "
                "font-size=\"11\">",
            SVG_W - SVG_R - 4, ly);
        put_text(&b, floor_name);
        put(&b, "</text>\n");
    }
    /* the Pareto front: a staircase through its points, by time */
    for (i = 0, k = 0; i < ns; i++) {
        for (j = 0; j < s[i].n; j++, k++) {
            if (front != NULL && front[k] && s[i].x[j] > 0.0 && s[i].y[j] > 0.0) {
                int m = nf++;
                while (m > 0 && fx[m - 1] > s[i].x[j]) {
                    fx[m] = fx[m - 1];
                    fy[m] = fy[m - 1];
                    m--;
                }
                fx[m] = s[i].x[j];
                fy[m] = s[i].y[j];
            }
        }
    }
    if (nf > 0) {
        put(&b, "<polyline fill=\"none\" stroke=\"black\" stroke-width=\"1.5\" "
                "stroke-dasharray=\"5 3\" points=\"");
        for (i = 0; i < nf; i++) {
            if (i > 0) {
                put(&b, "%.1f,%.1f ", PX(fx[i]), PY(fy[i - 1]));
            }
            put(&b, "%.1f,%.1f ", PX(fx[i]), PY(fy[i]));
        }
        put(&b, "\"/>\n");
    }
    /* the series: a thin line in sweep order, a dot a point (ringed on
     * the front), a tooltip each */
    for (i = 0, k = 0; i < ns; i++) {
        const char *c = svg_colours[i % SVG_N_COLOURS];
        int first = 1;
        put(&b, "<g>\n<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1\" points=\"", c);
        for (j = 0; j < s[i].n; j++) {
            if (s[i].x[j] > 0.0 && s[i].y[j] > 0.0) {
                put(&b, "%s%.1f,%.1f", first ? "" : " ", PX(s[i].x[j]), PY(s[i].y[j]));
                first = 0;
            }
        }
        put(&b, "\"/>\n");
        for (j = 0; j < s[i].n; j++, k++) {
            if (!(s[i].x[j] > 0.0 && s[i].y[j] > 0.0)) {
                continue;
            }
            put(&b, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"%s\"", PX(s[i].x[j]),
                PY(s[i].y[j]), c);
            if (front != NULL && front[k]) {
                put(&b, " stroke=\"black\" stroke-width=\"1.5\"");
            }
            put(&b, "><title>");
            put_text(&b, s[i].name);
            put(&b, ": ");
            put_text(&b, (s[i].labels != NULL) ? s[i].labels[j] : "");
            put(&b, " (%.4g, %.4g)</title></circle>\n", s[i].x[j], s[i].y[j]);
        }
        /* its legend entry */
        put(&b, "<circle cx=\"%d\" cy=\"%d\" r=\"4\" fill=\"%s\"/>\n", SVG_W - SVG_R + 16,
            SVG_T + 8 + 18 * i, c);
        put(&b, "<text x=\"%d\" y=\"%d\">", SVG_W - SVG_R + 26, SVG_T + 12 + 18 * i);
        put_text(&b, s[i].name);
        put(&b, "</text>\n</g>\n");
    }
    if (front != NULL) {
        put(&b, "<polyline fill=\"none\" stroke=\"black\" stroke-width=\"1.5\" "
                "stroke-dasharray=\"5 3\" points=\"%d,%d %d,%d\"/>\n",
            SVG_W - SVG_R + 8, SVG_T + 4 + 18 * ns, SVG_W - SVG_R + 24, SVG_T + 4 + 18 * ns);
        put(&b, "<text x=\"%d\" y=\"%d\">Pareto front</text>\n", SVG_W - SVG_R + 30,
            SVG_T + 8 + 18 * ns);
    }
    put(&b, "</svg>\n");
#undef PX
#undef PY
    if (b.overflow) {
        st = gr_error_set(err, GR_ENOMEM, "%s: the chart outgrew its buffer", path);
    } else {
        st = gr_write_file_atomic(path, b.p, b.len, err);
    }
    free(b.p);
    free(fx);
    free(fy);
    return st;
}

void bench_pareto_front(const double *x, const double *y, int n, unsigned char *front)
{
    int i = 0, j = 0;
    for (i = 0; i < n; i++) {
        front[i] = (x[i] > 0.0 && y[i] > 0.0);
        for (j = 0; j < n && front[i]; j++) {
            /* j dominates i: no worse in both, better in one */
            if (j != i && x[j] > 0.0 && y[j] > 0.0 && x[j] <= x[i] && y[j] <= y[i] &&
                (x[j] < x[i] || y[j] < y[i])) {
                front[i] = 0;
            }
        }
    }
}
