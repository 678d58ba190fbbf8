/*
 * envmap_file.c - environment map readers: PFM and Radiance RGBE (.hdr).
 *
 * PFM (Paul Debevec, https://www.pauldebevec.com/Research/HDR/PFM/):
 *   "PF" (3 channels) or "Pf" (1 channel, expanded here to grey RGB),
 *   whitespace, width, whitespace, height, whitespace, a scale factor, one
 *   whitespace byte (normally '\n'), then width * height * channels 32-bit
 *   IEEE floats, rows BOTTOM to top. A negative scale means little-endian
 *   data, positive big-endian; zero is an error. The scale's magnitude is
 *   ignored (grotto's own writer puts -1, and readers disagree on what
 *   else it would mean). Bytes after the pixels are ignored.
 *
 * Radiance .hdr (Greg Ward, "Real Pixels", Graphics Gems II, 1991, and the
 *   Radiance file format notes, https://radsite.lbl.gov/radiance/refer/
 *   filefmts.pdf): a magic line "#?RADIANCE" or "#?RGBE", header lines up
 *   to an empty line, a resolution line, then scanlines of 4-byte RGBE
 *   pixels. Supported: FORMAT=32-bit_rle_rgbe (XYZE is refused), the
 *   standard orientation "-Y H +X W" (first scanline at the top), flat
 *   scanlines and new-style run-length scanlines (2, 2, width hi, width lo,
 *   then each of the 4 components run-length coded: a count byte > 128 is
 *   a run of count - 128 copies of the next byte, else count literal
 *   bytes). Old-style RLE (a pixel 1,1,1,n repeating the previous one) is
 *   refused with its own message.
 *   Decoding follows Radiance's colr_color(): e == 0 is black, otherwise
 *   channel = (m + 0.5) * 2^(e - 136). Every such value is exactly
 *   representable as a float, so it is built exactly from bits.
 *   EXPOSURE=: Radiance says each one is a multiplier already applied to
 *   the pixels, cumulative, and dividing by their product restores the
 *   radiance; this reader does divide (one rounding per channel).
 *   COLORCORR, PRIMARIES and the rest are ignored.
 *
 * Both readers return rows top to bottom (the zenith first, as grotto/sky.h
 * wants), allocate exactly 3 * width * height floats through the caller's
 * allocator, and reject non-finite or negative texels. Sizes are limited to
 * 32768 x 32768 and every product is overflow-checked. The map is allocated
 * only once the input is known to hold all of its pixels (PFM: the byte
 * count; .hdr: a first pass over the scanlines), so a short file cannot
 * cause a large allocation.
 * Number parsing uses strtod, which assumes the "C" LC_NUMERIC locale
 * (grotto never calls setlocale).
 */
#include "grotto/io.h"
#include "io_int.h"

#include <stdlib.h>
#include <string.h>

#define MAX_SIDE 32768

static const char *nm(const char *name)
{
    return (name != NULL) ? name : "(envmap)";
}

static int is_space(unsigned char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Allocates the 3 w h floats of out (w, h already within MAX_SIDE). */
static gr_status alloc_map(const char *name, int w, int h, const gr_allocator *a, float **rgb,
                           gr_error *err)
{
    size_t n = (size_t)w * (size_t)h;
    if (n > SIZE_MAX / 3u / sizeof(float)) {
        return gr_error_set(err, GR_ERANGE, "%s: %dx%d texels do not fit in memory", nm(name), w,
                            h);
    }
    *rgb = (float *)gr__alloc(a, n * 3u * sizeof(float));
    if (*rgb == NULL) {
        return gr_error_set(err, GR_ENOMEM, "%s: out of memory for %dx%d texels", nm(name), w, h);
    }
    return GR_OK;
}

static int bad_value(float v)
{
    /* NaN fails every comparison; +inf fails v - v == 0. */
    return !(v >= 0.0f) || (v - v != 0.0f);
}

/* Checks every texel of a top-down map; frees and fails on the first bad
 * one. (x, y) = (column, row counted from the top). */
static gr_status check_texels(const char *name, gr_envmap *m, const gr_allocator *a,
                              gr_error *err)
{
    size_t n = (size_t)m->width * (size_t)m->height * 3u, i = 0;
    for (i = 0; i < n; i++) {
        float v = m->rgb[i];
        if (bad_value(v)) {
            size_t t = i / 3u;
            int x = (int)(t % (size_t)m->width), y = (int)(t / (size_t)m->width);
            gr_status st = gr_error_set(err, GR_EFORMAT, "%s: texel (%d, %d) is %s", nm(name), x, y,
                                        (v < 0.0f) ? "negative" : "not finite");
            gr_envmap_free(m, a);
            return st;
        }
    }
    return GR_OK;
}

/* ---- PFM ----------------------------------------------------------------- */

/* Reads the next whitespace-separated token of the header into buf (NUL
 * terminated, at most cap - 1 bytes); 0 when there is none or it is too
 * long. */
static int pfm_token(const unsigned char *d, size_t len, size_t *pos, char *buf, size_t cap)
{
    size_t p = *pos, n = 0;
    while (p < len && is_space(d[p])) {
        p++;
    }
    while (p < len && !is_space(d[p])) {
        if (n + 1 >= cap) {
            return 0;
        }
        buf[n++] = (char)d[p++];
    }
    buf[n] = '\0';
    *pos = p;
    return n > 0;
}

/* The 1-based line of byte offset p (for messages about the text header;
 * the pixel data counts as the line after it). */
static int line_of(const unsigned char *d, size_t p)
{
    size_t i = 0;
    int line = 1;
    for (i = 0; i < p; i++) {
        line += (d[i] == '\n');
    }
    return line;
}

/* Skips whitespace so that messages name the line of the next token. */
static size_t skip_space(const unsigned char *d, size_t len, size_t p)
{
    while (p < len && is_space(d[p])) {
        p++;
    }
    return p;
}

/* A decimal integer in [1, MAX_SIDE]; -1 otherwise. */
static int parse_side(const char *s)
{
    long v = 0;
    size_t i = 0;
    if (s[0] == '\0') {
        return -1;
    }
    for (i = 0; s[i] != '\0'; i++) {
        if (s[i] < '0' || s[i] > '9') {
            return -1;
        }
        v = (v * 10) + (s[i] - '0');
        if (v > MAX_SIDE) {
            return -1;
        }
    }
    return (v >= 1) ? (int)v : -1;
}

gr_status gr_pfm_parse(const unsigned char *data, size_t len, const char *name,
                       const gr_allocator *a, gr_envmap *out, gr_error *err)
{
    char tok[64];
    size_t pos = 0, need = 0, npx = 0, i = 0;
    int ch = 0, w = 0, h = 0, little = 0, y = 0;
    double scale = 0.0;
    char *end = NULL;
    float *rgb = NULL;
    gr_status st = GR_OK;

    out->width = 0;
    out->height = 0;
    out->rgb = NULL;
    if (data == NULL || len < 2 || data[0] != 'P' || (data[1] != 'F' && data[1] != 'f') ||
        (len > 2 && !is_space(data[2]))) {
        return gr_error_set(err, GR_EFORMAT, "%s: not a PFM file (no PF or Pf magic)", nm(name));
    }
    ch = (data[1] == 'F') ? 3 : 1;
    pos = 2;
    if (!pfm_token(data, len, &pos, tok, sizeof tok) || (w = parse_side(tok)) < 0 ||
        !pfm_token(data, len, &pos, tok, sizeof tok) || (h = parse_side(tok)) < 0) {
        return gr_error_set(err, GR_EFORMAT,
                            "%s:%d: PFM header: width and height must be integers in 1..%d",
                            nm(name), line_of(data, skip_space(data, len, 2)), MAX_SIDE);
    }
    if (!pfm_token(data, len, &pos, tok, sizeof tok)) {
        return gr_error_set(err, GR_EFORMAT, "%s:%d: PFM header: missing scale", nm(name),
                            line_of(data, skip_space(data, len, pos)));
    }
    scale = strtod(tok, &end);
    if (end == tok || *end != '\0' || scale == 0.0 || scale != scale) {
        return gr_error_set(err, GR_EFORMAT,
                            "%s:%d: PFM header: bad scale '%s' (negative = little-endian, "
                            "positive = big-endian)",
                            nm(name), line_of(data, pos), tok);
    }
    little = scale < 0.0;
    /* Exactly one whitespace byte ends the header. */
    if (pos >= len || !is_space(data[pos])) {
        return gr_error_set(err, GR_EFORMAT, "%s:%d: PFM header: no whitespace after the scale",
                            nm(name), line_of(data, pos));
    }
    pos++;
    npx = (size_t)w * (size_t)h;
    if (npx > SIZE_MAX / 4u / (size_t)ch) {
        return gr_error_set(err, GR_ERANGE, "%s: %dx%d texels do not fit in memory", nm(name), w, h);
    }
    need = npx * (size_t)ch * 4u;
    if (len - pos < need) {
        return gr_error_set(err, GR_EFORMAT,
                            "%s:%d: truncated: %zu bytes of pixel data after the header, need %zu",
                            nm(name), line_of(data, pos), len - pos, need);
    }
    st = alloc_map(name, w, h, a, &rgb, err);
    if (st != GR_OK) {
        return st;
    }
    for (y = 0; y < h; y++) {
        /* File row y (from the bottom) is output row h - 1 - y. */
        const unsigned char *src = data + pos + ((size_t)y * (size_t)w * (size_t)ch * 4u);
        float *dst = rgb + ((size_t)(h - 1 - y) * (size_t)w * 3u);
        for (i = 0; i < (size_t)w * (size_t)ch; i++) {
            const unsigned char *b = src + (i * 4u);
            uint32_t u = little ? ((uint32_t)b[0] | ((uint32_t)b[1] << 8) |
                                   ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24))
                                : ((uint32_t)b[3] | ((uint32_t)b[2] << 8) |
                                   ((uint32_t)b[1] << 16) | ((uint32_t)b[0] << 24));
            float f = 0.0f;
            memcpy(&f, &u, 4);
            if (ch == 3) {
                dst[i] = f;
            } else {
                dst[(i * 3u) + 0] = f;
                dst[(i * 3u) + 1] = f;
                dst[(i * 3u) + 2] = f;
            }
        }
    }
    out->width = w;
    out->height = h;
    out->rgb = rgb;
    return check_texels(name, out, a, err);
}

/* ---- Radiance .hdr -------------------------------------------------------- */

/* 2^n for n in [-149, 127], exact, from the bit pattern. */
static float pow2f(int n)
{
    uint32_t u = (n >= -126) ? ((uint32_t)(n + 127) << 23) : ((uint32_t)1 << (n + 149));
    float f = 0.0f;
    memcpy(&f, &u, 4);
    return f;
}

/* Radiance's colr_color(): (m + 0.5) 2^(e - 136), i.e. (2m + 1) 2^(e - 137).
 * 2m + 1 < 2^9 and e - 137 >= -136 > -149: the product is exact. */
static void rgbe_to_float(const unsigned char *p, float inv_exposure, float *dst)
{
    int c = 0;
    if (p[3] == 0) {
        dst[0] = dst[1] = dst[2] = 0.0f;
        return;
    }
    for (c = 0; c < 3; c++) {
        float v = (float)((2 * (int)p[c]) + 1) * pow2f((int)p[3] - 137);
        dst[c] = (inv_exposure == 1.0f) ? v : v * inv_exposure;
    }
}

/* One header line [*pos, eol) -> line (NUL-terminated, truncated to cap);
 * advances past the '\n'. 0 if the data ends before a '\n'. */
static int hdr_line(const unsigned char *d, size_t len, size_t *pos, char *line, size_t cap)
{
    size_t p = *pos, n = 0;
    while (p < len && d[p] != '\n') {
        if (n + 1 < cap) {
            line[n++] = (char)d[p];
        }
        p++;
    }
    if (p >= len) {
        return 0;
    }
    if (n > 0 && line[n - 1] == '\r') {
        n--; /* tolerate CRLF headers */
    }
    line[n] = '\0';
    *pos = p + 1;
    return 1;
}

static gr_status hdr_header(const unsigned char *d, size_t len, const char *name, size_t *pos,
                            int *w, int *h, float *inv_exposure, gr_error *err)
{
    char line[256];
    int lineno = 1;
    double exposure = 1.0;
    char ax1[8], ax2[8];
    char *p = NULL, *end = NULL;
    long v1 = 0, v2 = 0;

    *pos = 0;
    if (!hdr_line(d, len, pos, line, sizeof line) ||
        (strcmp(line, "#?RADIANCE") != 0 && strcmp(line, "#?RGBE") != 0)) {
        return gr_error_set(err, GR_EFORMAT, "%s:1: not a Radiance .hdr file (no #?RADIANCE or #?RGBE)",
                            nm(name));
    }
    for (;;) {
        lineno++;
        if (!hdr_line(d, len, pos, line, sizeof line)) {
            return gr_error_set(err, GR_EFORMAT,
                                "%s:%d: header ends without the empty line before the resolution",
                                nm(name), lineno);
        }
        if (line[0] == '\0') {
            break;
        }
        if (strncmp(line, "FORMAT=", 7) == 0) {
            if (strcmp(line + 7, "32-bit_rle_rgbe") == 0) {
                continue;
            }
            if (strcmp(line + 7, "32-bit_rle_xyze") == 0) {
                return gr_error_set(err, GR_EFORMAT,
                                    "%s:%d: XYZE .hdr files are not supported "
                                    "(need FORMAT=32-bit_rle_rgbe)",
                                    nm(name), lineno);
            }
            return gr_error_set(err, GR_EFORMAT,
                                "%s:%d: unknown FORMAT '%s' (need 32-bit_rle_rgbe)", nm(name),
                                lineno, line + 7);
        }
        if (strncmp(line, "EXPOSURE=", 9) == 0) {
            double e = strtod(line + 9, &end);
            while (*end == ' ' || *end == '\t') {
                end++;
            }
            if (end == line + 9 || *end != '\0' || !(e > 0.0) || e - e != 0.0) {
                return gr_error_set(err, GR_EFORMAT,
                                    "%s:%d: EXPOSURE must be a positive number", nm(name), lineno);
            }
            exposure *= e;
            if (!(exposure > 1e-30 && exposure < 1e30)) {
                return gr_error_set(err, GR_EFORMAT, "%s:%d: EXPOSURE product out of range",
                                    nm(name), lineno);
            }
        }
        /* Anything else (comments, SOFTWARE=, PRIMARIES=, ...) is ignored. */
    }
    lineno++;
    if (!hdr_line(d, len, pos, line, sizeof line)) {
        return gr_error_set(err, GR_EFORMAT, "%s:%d: missing resolution line", nm(name), lineno);
    }
    /* "-Y H +X W": axis, number, axis, number, whitespace-separated. */
    p = line;
    {
        int k = 0;
        for (k = 0; k < 2; k++) {
            char *ax = (k == 0) ? ax1 : ax2;
            size_t n = 0;
            long *val = (k == 0) ? &v1 : &v2;
            while (*p == ' ' || *p == '\t') {
                p++;
            }
            while (*p != '\0' && *p != ' ' && *p != '\t' && n < 7) {
                ax[n++] = *p++;
            }
            ax[n] = '\0';
            while (*p == ' ' || *p == '\t') {
                p++;
            }
            *val = 0;
            if (*p < '0' || *p > '9') {
                *val = -1;
            }
            while (*p >= '0' && *p <= '9') {
                if (*val <= MAX_SIDE) {
                    *val = (*val * 10) + (*p - '0');
                }
                p++;
            }
        }
        while (*p == ' ' || *p == '\t') {
            p++;
        }
    }
    if (*p != '\0' || v1 < 0 || v2 < 0 || !((ax1[0] == '-' || ax1[0] == '+') &&
                                            (ax1[1] == 'X' || ax1[1] == 'Y') && ax1[2] == '\0' &&
                                            (ax2[0] == '-' || ax2[0] == '+') &&
                                            (ax2[1] == 'X' || ax2[1] == 'Y') && ax2[2] == '\0')) {
        return gr_error_set(err, GR_EFORMAT, "%s:%d: bad resolution line '%s'", nm(name), lineno,
                            line);
    }
    if (strcmp(ax1, "-Y") != 0 || strcmp(ax2, "+X") != 0) {
        return gr_error_set(err, GR_EFORMAT,
                            "%s:%d: orientation '%s ... %s' is not supported (only the "
                            "standard '-Y H +X W')",
                            nm(name), lineno, ax1, ax2);
    }
    if (v1 < 1 || v1 > MAX_SIDE || v2 < 1 || v2 > MAX_SIDE) {
        return gr_error_set(err, GR_ERANGE, "%s:%d: size out of range (1..%d each) in '%s'",
                            nm(name), lineno, MAX_SIDE, line);
    }
    *h = (int)v1;
    *w = (int)v2;
    *inv_exposure = (exposure == 1.0) ? 1.0f : (float)(1.0 / exposure);
    return GR_OK;
}

/* Decodes the h scanlines at data[pos ..) through line (4 w bytes) into rgb
 * (3 w h floats), or, with rgb NULL, only checks them: gr_hdr_parse runs it
 * dry first, so the map is allocated only for data that holds every
 * scanline (a header alone may claim 32768 x 32768 texels, 12 GiB). Both
 * runs report the same first error. */
static gr_status hdr_scanlines(const unsigned char *data, size_t len, size_t pos, const char *name,
                               int w, int h, float inv_exp, unsigned char *line, float *rgb,
                               gr_error *err)
{
    int y = 0, x = 0, c = 0;
#define FAIL(...) return gr_error_set(err, GR_EFORMAT, __VA_ARGS__)
    for (y = 0; y < h; y++) {
        size_t start = pos;
        if (len - pos < 4) {
            FAIL("%s: scanline %d (byte %zu): data ends early", nm(name), y, start);
        }
        if (w >= 8 && w <= 0x7fff && data[pos] == 2 && data[pos + 1] == 2 &&
            (data[pos + 2] & 0x80) == 0) {
            /* New-style RLE, component by component. */
            int rw = ((int)data[pos + 2] << 8) | (int)data[pos + 3];
            if (rw != w) {
                FAIL("%s: scanline %d (byte %zu): RLE width %d does not match the image width %d",
                     nm(name), y, start, rw, w);
            }
            pos += 4;
            for (c = 0; c < 4; c++) {
                x = 0;
                while (x < w) {
                    unsigned cnt = 0;
                    if (pos >= len) {
                        FAIL("%s: scanline %d (byte %zu): data ends early", nm(name), y, pos);
                    }
                    cnt = data[pos++];
                    if (cnt > 128) {
                        cnt -= 128;
                        if (cnt > (unsigned)(w - x)) {
                            FAIL("%s: scanline %d (byte %zu): run overflows the row", nm(name),
                                 y, pos - 1);
                        }
                        if (pos >= len) {
                            FAIL("%s: scanline %d (byte %zu): data ends early", nm(name), y, pos);
                        }
                        while (cnt-- > 0) {
                            line[((size_t)x++ * 4u) + (size_t)c] = data[pos];
                        }
                        pos++;
                    } else {
                        if (cnt > (unsigned)(w - x)) {
                            FAIL("%s: scanline %d (byte %zu): run overflows the row", nm(name),
                                 y, pos - 1);
                        }
                        if (len - pos < cnt) {
                            FAIL("%s: scanline %d (byte %zu): data ends early", nm(name), y, pos);
                        }
                        while (cnt-- > 0) {
                            line[((size_t)x++ * 4u) + (size_t)c] = data[pos++];
                        }
                    }
                }
            }
        } else {
            /* Flat: w pixels of 4 bytes. */
            if ((len - pos) / 4u < (size_t)w) {
                FAIL("%s: scanline %d (byte %zu): data ends early", nm(name), y, start);
            }
            memcpy(line, data + pos, (size_t)w * 4u);
            for (x = 0; x < w; x++) {
                const unsigned char *p = line + ((size_t)x * 4u);
                if (p[0] == 1 && p[1] == 1 && p[2] == 1) {
                    FAIL("%s: scanline %d (byte %zu): old-style run-length encoding is not "
                         "supported (re-save the file with a current Radiance or other tool)",
                         nm(name), y, pos + ((size_t)x * 4u));
                }
            }
            pos += (size_t)w * 4u;
        }
        if (rgb != NULL) {
            for (x = 0; x < w; x++) {
                rgbe_to_float(line + ((size_t)x * 4u), inv_exp,
                              rgb + (((size_t)y * (size_t)w + (size_t)x) * 3u));
            }
        }
    }
#undef FAIL
    return GR_OK;
}

gr_status gr_hdr_parse(const unsigned char *data, size_t len, const char *name,
                       const gr_allocator *a, gr_envmap *out, gr_error *err)
{
    size_t pos = 0;
    int w = 0, h = 0;
    float inv_exp = 1.0f;
    float *rgb = NULL;
    unsigned char *line = NULL;
    gr_status st = GR_OK;

    out->width = 0;
    out->height = 0;
    out->rgb = NULL;
    if (data == NULL) {
        return gr_error_set(err, GR_EFORMAT, "%s: no data", nm(name));
    }
    st = hdr_header(data, len, name, &pos, &w, &h, &inv_exp, err);
    if (st != GR_OK) {
        return st;
    }
    /* One scanline of RGBE bytes, 4 w (w <= 32768, no overflow). */
    line = (unsigned char *)gr__alloc(a, (size_t)w * 4u);
    if (line == NULL) {
        return gr_error_set(err, GR_ENOMEM, "%s: out of memory", nm(name));
    }
    /* Every scanline checked before the map is allocated. */
    st = hdr_scanlines(data, len, pos, name, w, h, inv_exp, line, NULL, err);
    if (st == GR_OK) {
        st = alloc_map(name, w, h, a, &rgb, err);
    }
    if (st == GR_OK) {
        st = hdr_scanlines(data, len, pos, name, w, h, inv_exp, line, rgb, err);
        if (st != GR_OK) {
            gr__free(a, rgb, (size_t)w * (size_t)h * 3u * sizeof(float));
        }
    }
    gr__free(a, line, (size_t)w * 4u);
    if (st != GR_OK) {
        return st;
    }
    out->width = w;
    out->height = h;
    out->rgb = rgb;
    /* Decoded RGBE is finite and >= 0; only an EXPOSURE below 1 could
     * overflow to +inf. */
    return check_texels(name, out, a, err);
}

/* ---- by content ---------------------------------------------------------- */

gr_status gr_envmap_load(const char *path, const gr_allocator *a, gr_envmap *out, gr_error *err)
{
    char *buf = NULL;
    size_t size = 0;
    gr_status st = GR_OK;
    const unsigned char *d = NULL;

    out->width = 0;
    out->height = 0;
    out->rgb = NULL;
    st = gr_read_file(path, a, &buf, &size, err);
    if (st != GR_OK) {
        return st;
    }
    d = (const unsigned char *)buf;
    if (size >= 3 && d[0] == 'P' && (d[1] == 'F' || d[1] == 'f') && is_space(d[2])) {
        st = gr_pfm_parse(d, size, path, a, out, err);
    } else if (size >= 2 && d[0] == '#' && d[1] == '?') {
        st = gr_hdr_parse(d, size, path, a, out, err);
    } else {
        st = gr_error_set(err, GR_EFORMAT,
                          "%s: unknown environment map format (expected PFM or Radiance .hdr)",
                          path);
    }
    gr__free(a, buf, size + 1);
    return st;
}

void gr_envmap_free(gr_envmap *m, const gr_allocator *a)
{
    if (m == NULL) {
        return;
    }
    if (m->rgb != NULL && m->width > 0 && m->height > 0) {
        gr__free(a, m->rgb, (size_t)m->width * (size_t)m->height * 3u * sizeof(float));
    }
    m->width = 0;
    m->height = 0;
    m->rgb = NULL;
}
