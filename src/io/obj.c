/*
 * obj.c - Wavefront OBJ geometry: a reader for the polygonal subset and a
 * writer of v/f lines.
 *
 * Format: "Object Files (.obj)", Appendix B1 of the Wavefront Advanced
 * Visualizer manual (http://paulbourke.net/dataformats/obj/). One statement
 * a line; '#' starts a comment; a backslash at the end of a line continues
 * the statement on the next (errors name the line the statement starts on);
 * CRLF line ends are accepted.
 *  - v x y z [w]: a vertex (w ignored). "v x y z r g b", the vertex-colour
 *    extension of MeshLab and others, is accepted too (colour ignored).
 *    Every number must parse and be finite.
 *  - f c1 c2 c3 ...: a polygon of 3 or more corners, fan-triangulated as
 *    (c1, c2, c3), (c1, c3, c4), ... . A corner is v, v/vt, v//vn or
 *    v/vt/vn; only v is used, but vt and vn must be non-zero integers.
 *    Indices are 1-based; a negative index counts back from the last vertex
 *    defined so far (-1 = the latest). Positive indices may refer forward
 *    to vertices defined later in the file (most readers allow it), so they
 *    are checked once the whole file has been read; the error still names
 *    the first face line with a bad index (found by a second pass over the
 *    text, only in that case).
 *  - vt, vn, o, g, s, usemtl, mtllib, l, p: accepted and ignored.
 *  - anything else is an error naming its line.
 * A file with no faces is an error ("NAME: no faces"): legal OBJ, but no
 * use as a cave. Limits: 2^28 vertices and 2^28 triangles. All memory goes
 * through the caller's allocator; on any failure nothing is kept.
 * Numbers are read with strtof, which assumes the "C" LC_NUMERIC locale
 * (grotto never calls setlocale).
 */
#include "grotto/io.h"
#include "io_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define OBJ_LIMIT ((size_t)1 << 28)

typedef struct objp {
    const char *s;
    size_t len, pos;
    unsigned long line; /* physical line at pos, from 1 */
    const char *name;
    const gr_allocator *a;
    gr_error *err;
    gr_vec3 *v;
    size_t nv, capv;
    uint32_t *ix; /* 3 per triangle */
    size_t nt, capt;
    /* The first statement with a forward (positive, not yet defined)
     * index, and the largest positive index seen. */
    int have_fwd;
    size_t fwd_pos;
    unsigned long fwd_line;
    uint32_t max_pos; /* largest positive index, 1-based */
} objp;

static const char *nm(const objp *p)
{
    return (p->name != NULL) ? p->name : "(obj)";
}

/* ---- tokens --------------------------------------------------------------- */

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/* Skips blanks and backslash-newline continuations (not the '\n' ending
 * the statement). */
static void skip_blanks(objp *p)
{
    while (p->pos < p->len) {
        char c = p->s[p->pos];
        if (is_blank(c)) {
            p->pos++;
        } else if (c == '\\' && p->pos + 1 < p->len && p->s[p->pos + 1] == '\n') {
            p->pos += 2;
            p->line++;
        } else if (c == '\\' && p->pos + 2 < p->len && p->s[p->pos + 1] == '\r' &&
                   p->s[p->pos + 2] == '\n') {
            p->pos += 3;
            p->line++;
        } else {
            break;
        }
    }
}

/* The next token of the current statement, or 0 at its end (newline,
 * comment or end of text). */
static int next_token(objp *p, const char **tok, size_t *n)
{
    size_t start = 0;
    skip_blanks(p);
    if (p->pos >= p->len || p->s[p->pos] == '\n' || p->s[p->pos] == '#') {
        return 0;
    }
    start = p->pos;
    while (p->pos < p->len) {
        char c = p->s[p->pos];
        if (is_blank(c) || c == '\n' || c == '#') {
            break;
        }
        if (c == '\\' && p->pos + 1 < p->len &&
            (p->s[p->pos + 1] == '\n' ||
             (p->s[p->pos + 1] == '\r' && p->pos + 2 < p->len && p->s[p->pos + 2] == '\n'))) {
            break;
        }
        p->pos++;
    }
    *tok = p->s + start;
    *n = p->pos - start;
    return 1;
}

/* Past the '\n' that ends the statement (and any comment before it). */
static void end_line(objp *p)
{
    while (p->pos < p->len && p->s[p->pos] != '\n') {
        p->pos++;
    }
    if (p->pos < p->len) {
        p->pos++;
        p->line++;
    }
}

static int tok_is(const char *t, size_t n, const char *w)
{
    return strlen(w) == n && memcmp(t, w, n) == 0;
}

/* A token for a message: at most 32 bytes, unprintable bytes as '?'. */
static void shown(char *buf, const char *t, size_t n)
{
    size_t i = 0, m = (n > 32) ? 32 : n;
    for (i = 0; i < m; i++) {
        unsigned char c = (unsigned char)t[i];
        buf[i] = (c >= 0x20 && c < 0x7f) ? (char)c : '?';
    }
    if (n > m) {
        memcpy(buf + m, "...", 3);
        m += 3;
    }
    buf[m] = '\0';
}

static gr_status fail(objp *p, unsigned long line, gr_status code, const char *what,
                      const char *t, size_t n)
{
    char b[40];
    shown(b, t, n);
    return gr_error_set(p->err, code, "%s:%lu: %s '%s'", nm(p), line, what, b);
}

/* ---- numbers ---------------------------------------------------------------- */

static gr_status parse_float(objp *p, unsigned long line, const char *t, size_t n, float *out)
{
    char buf[64];
    char *end = NULL;
    float f = 0.0f;
    if (n >= sizeof buf) {
        return fail(p, line, GR_EFORMAT, "bad number", t, n);
    }
    memcpy(buf, t, n);
    buf[n] = '\0';
    f = strtof(buf, &end);
    if (end != buf + n) {
        return fail(p, line, GR_EFORMAT, "bad number", t, n);
    }
    if (!(f - f == 0.0f)) {
        char b[40];
        shown(b, t, n);
        return gr_error_set(p->err, GR_EFORMAT, "%s:%lu: number '%s' is not finite", nm(p), line,
                            b);
    }
    *out = f;
    return GR_OK;
}

/* A signed decimal integer [+-]digits in t[0 .. n); 0 = not one, 2 = too
 * large for 32 bits, 1 = ok. */
static int parse_int(const char *t, size_t n, long long *out)
{
    size_t i = 0;
    int neg = 0;
    long long v = 0;
    if (n > 0 && (t[0] == '-' || t[0] == '+')) {
        neg = (t[0] == '-');
        i = 1;
    }
    if (i >= n) {
        return 0;
    }
    for (; i < n; i++) {
        if (t[i] < '0' || t[i] > '9') {
            return 0;
        }
        if (v <= 0xffffffffLL) {
            v = (v * 10) + (t[i] - '0');
        }
    }
    *out = neg ? -v : v;
    return (v > 0xffffffffLL) ? 2 : 1;
}

/* ---- arrays ---------------------------------------------------------------- */

/* Grows *arr (elements of size el, capacity *cap) to hold one more than
 * n, doubling up to limit. */
static int grow(const gr_allocator *a, void **arr, size_t *cap, size_t n, size_t el, size_t limit)
{
    size_t ncap = 0;
    void *nb = NULL;
    if (n < *cap) {
        return 1;
    }
    ncap = (*cap == 0) ? 256 : *cap * 2;
    if (ncap > limit) {
        ncap = limit;
    }
    if (ncap <= n || ncap > SIZE_MAX / el) {
        return 0;
    }
    nb = gr__realloc(a, *arr, *cap * el, ncap * el);
    if (nb == NULL) {
        return 0;
    }
    *arr = nb;
    *cap = ncap;
    return 1;
}

static gr_status oom(objp *p, unsigned long line)
{
    return gr_error_set(p->err, GR_ENOMEM, "%s:%lu: out of memory (%zu vertices, %zu triangles)",
                        nm(p), line, p->nv, p->nt);
}

/* ---- statements ------------------------------------------------------------- */

static gr_status st_vertex(objp *p, unsigned long line)
{
    float c[7];
    int k = 0;
    const char *t = NULL;
    size_t n = 0;
    gr_status st = GR_OK;
    while (next_token(p, &t, &n)) {
        if (k == 7) {
            return gr_error_set(p->err, GR_EFORMAT,
                                "%s:%lu: too many numbers in v (x y z [w] or x y z r g b)", nm(p),
                                line);
        }
        st = parse_float(p, line, t, n, &c[k]);
        if (st != GR_OK) {
            return st;
        }
        k++;
    }
    if (k != 3 && k != 4 && k != 6) {
        return gr_error_set(p->err, GR_EFORMAT,
                            "%s:%lu: v has %d numbers (x y z [w] or x y z r g b)", nm(p), line, k);
    }
    if (p->nv >= OBJ_LIMIT) {
        return gr_error_set(p->err, GR_ERANGE, "%s:%lu: more than %zu vertices", nm(p), line,
                            OBJ_LIMIT);
    }
    if (!grow(p->a, (void **)&p->v, &p->capv, p->nv, sizeof(gr_vec3), OBJ_LIMIT)) {
        return oom(p, line);
    }
    p->v[p->nv++] = gr_v3(c[0], c[1], c[2]);
    return GR_OK;
}

/* Parses one corner "v[/vt[/vn]]" or "v//vn" into a 0-based index (or,
 * for a positive index not yet defined, the index as read minus one:
 * checked at the end). */
static gr_status corner(objp *p, unsigned long line, const char *t, size_t n, uint32_t *out)
{
    size_t s1 = n, s2 = n, i = 0;
    long long v = 0, o = 0;
    int r = 0;
    char b[40];
    for (i = 0; i < n; i++) {
        if (t[i] == '/') {
            if (s1 == n) {
                s1 = i;
            } else if (s2 == n) {
                s2 = i;
            } else {
                return fail(p, line, GR_EFORMAT, "bad face corner", t, n);
            }
        }
    }
    /* vt: between s1 and s2 (may be empty only when vn follows: v//vn). */
    if (s1 < n) {
        size_t e = (s2 < n) ? s2 : n;
        if (e == s1 + 1 && s2 == n) {
            return fail(p, line, GR_EFORMAT, "bad face corner", t, n); /* "v/" */
        }
        if (e > s1 + 1 && (parse_int(t + s1 + 1, e - s1 - 1, &o) != 1 || o == 0)) {
            return fail(p, line, GR_EFORMAT, "bad texture index in face corner", t, n);
        }
        if (s2 < n && (parse_int(t + s2 + 1, n - s2 - 1, &o) != 1 || o == 0)) {
            return fail(p, line, GR_EFORMAT, "bad normal index in face corner", t, n);
        }
    }
    r = parse_int(t, s1, &v);
    if (r == 0) {
        return fail(p, line, GR_EFORMAT, "bad face corner", t, n);
    }
    shown(b, t, s1);
    if (r == 2) {
        return gr_error_set(p->err, GR_ERANGE, "%s:%lu: face index %s is too large", nm(p), line,
                            b);
    }
    if (v == 0) {
        return gr_error_set(p->err, GR_EFORMAT,
                            "%s:%lu: face index 0 is invalid (OBJ indices start at 1)", nm(p),
                            line);
    }
    if (v < 0) {
        if ((unsigned long long)(-v) > (unsigned long long)p->nv) {
            return gr_error_set(p->err, GR_EFORMAT,
                                "%s:%lu: face index %s out of range (%zu vertices defined so far)",
                                nm(p), line, b, p->nv);
        }
        *out = (uint32_t)((long long)p->nv + v);
        return GR_OK;
    }
    if ((unsigned long long)v > (unsigned long long)p->nv && !p->have_fwd) {
        p->have_fwd = 1;
        p->fwd_line = line;
    }
    if ((uint32_t)v > p->max_pos) {
        p->max_pos = (uint32_t)v;
    }
    *out = (uint32_t)(v - 1);
    return GR_OK;
}

static gr_status st_face(objp *p, unsigned long line, size_t stmt_pos)
{
    const char *t = NULL;
    size_t n = 0;
    int k = 0;
    uint32_t first = 0, prev = 0, cur = 0;
    int had_fwd = p->have_fwd;
    gr_status st = GR_OK;
    while (next_token(p, &t, &n)) {
        st = corner(p, line, t, n, &cur);
        if (st != GR_OK) {
            return st;
        }
        if (k == 0) {
            first = cur;
        } else if (k >= 2) {
            if (p->nt >= OBJ_LIMIT) {
                return gr_error_set(p->err, GR_ERANGE, "%s:%lu: more than %zu triangles", nm(p),
                                    line, OBJ_LIMIT);
            }
            if (!grow(p->a, (void **)&p->ix, &p->capt, p->nt, 3 * sizeof(uint32_t), OBJ_LIMIT)) {
                return oom(p, line);
            }
            p->ix[(3 * p->nt) + 0] = first;
            p->ix[(3 * p->nt) + 1] = prev;
            p->ix[(3 * p->nt) + 2] = cur;
            p->nt++;
        }
        prev = cur;
        k++;
    }
    if (k < 3) {
        return gr_error_set(p->err, GR_EFORMAT, "%s:%lu: face has %d corners (needs at least 3)",
                            nm(p), line, k);
    }
    if (!had_fwd && p->have_fwd) {
        p->fwd_pos = stmt_pos;
    }
    return GR_OK;
}

/* Second pass, only when some positive index exceeds the final vertex
 * count: finds the first face line with such an index. The first pass
 * already validated the syntax from fwd_pos on. */
static gr_status report_forward(objp *p)
{
    const char *t = NULL;
    size_t n = 0;
    p->pos = p->fwd_pos;
    p->line = p->fwd_line;
    while (p->pos < p->len) {
        unsigned long line = p->line;
        if (next_token(p, &t, &n) && tok_is(t, n, "f")) {
            while (next_token(p, &t, &n)) {
                size_t e = 0;
                long long v = 0;
                while (e < n && t[e] != '/') {
                    e++;
                }
                if (parse_int(t, e, &v) == 1 && v > 0 && (unsigned long long)v > p->nv) {
                    char b[40];
                    shown(b, t, e);
                    return gr_error_set(p->err, GR_EFORMAT,
                                        "%s:%lu: face index %s out of range (mesh has %zu vertices)",
                                        nm(p), line, b, p->nv);
                }
            }
        } else {
            while (next_token(p, &t, &n)) {
            }
        }
        end_line(p);
    }
    /* Not reached: max_pos > nv means some face holds it. */
    return gr_error_set(p->err, GR_EFORMAT, "%s: face index %u out of range (mesh has %zu vertices)",
                        nm(p), (unsigned)p->max_pos, p->nv);
}

static gr_status parse_all(objp *p)
{
    const char *t = NULL;
    size_t n = 0;
    gr_status st = GR_OK;
    while (p->pos < p->len) {
        unsigned long line = p->line;
        size_t stmt_pos = p->pos;
        if (next_token(p, &t, &n)) {
            if (tok_is(t, n, "v")) {
                st = st_vertex(p, line);
            } else if (tok_is(t, n, "f")) {
                st = st_face(p, line, stmt_pos);
            } else if (tok_is(t, n, "vt") || tok_is(t, n, "vn") || tok_is(t, n, "o") ||
                       tok_is(t, n, "g") || tok_is(t, n, "s") || tok_is(t, n, "usemtl") ||
                       tok_is(t, n, "mtllib") || tok_is(t, n, "l") || tok_is(t, n, "p")) {
                while (next_token(p, &t, &n)) {
                }
            } else {
                st = fail(p, line, GR_EFORMAT, "unknown statement", t, n);
            }
            if (st != GR_OK) {
                return st;
            }
        }
        end_line(p);
    }
    if (p->nt == 0) {
        return gr_error_set(p->err, GR_EFORMAT, "%s: no faces", nm(p));
    }
    if ((size_t)p->max_pos > p->nv) {
        return report_forward(p);
    }
    return GR_OK;
}

gr_status gr_obj_parse(const char *text, size_t len, const char *name, const gr_allocator *a,
                       gr_mesh_data *out, gr_error *err)
{
    objp p;
    gr_status st = GR_OK;

    memset(out, 0, sizeof *out);
    memset(&p, 0, sizeof p);
    p.s = (text != NULL) ? text : "";
    p.len = (text != NULL) ? len : 0;
    p.line = 1;
    p.name = name;
    p.a = a;
    p.err = err;
    st = parse_all(&p);
    if (st == GR_OK) {
        /* Shrink to the exact sizes gr_mesh_data_free will pass. */
        void *nv = gr__realloc(a, p.v, p.capv * sizeof(gr_vec3), p.nv * sizeof(gr_vec3));
        if (nv != NULL) {
            p.v = (gr_vec3 *)nv;
            p.capv = p.nv;
            nv = gr__realloc(a, p.ix, p.capt * 3 * sizeof(uint32_t), p.nt * 3 * sizeof(uint32_t));
            if (nv != NULL) {
                p.ix = (uint32_t *)nv;
                p.capt = p.nt;
            }
        }
        if (nv == NULL) {
            st = gr_error_set(err, GR_ENOMEM, "%s: out of memory", nm(&p));
        }
    }
    if (st != GR_OK) {
        gr__free(a, p.v, p.capv * sizeof(gr_vec3));
        gr__free(a, p.ix, p.capt * 3 * sizeof(uint32_t));
        return st;
    }
    out->verts = p.v;
    out->idx = p.ix;
    out->n_verts = (uint32_t)p.nv;
    out->n_tris = (uint32_t)p.nt;
    out->alloc = a;
    return GR_OK;
}

gr_status gr_obj_load(const char *path, const gr_allocator *a, gr_mesh_data *out, gr_error *err)
{
    char *buf = NULL;
    size_t size = 0;
    gr_status st = GR_OK;
    memset(out, 0, sizeof *out);
    st = gr_read_file(path, a, &buf, &size, err);
    if (st != GR_OK) {
        return st;
    }
    st = gr_obj_parse(buf, size, path, a, out, err);
    gr__free(a, buf, size + 1);
    return st;
}

void gr_mesh_data_free(gr_mesh_data *m)
{
    if (m == NULL) {
        return;
    }
    gr__free(m->alloc, m->verts, (size_t)m->n_verts * sizeof(gr_vec3));
    gr__free(m->alloc, m->idx, (size_t)m->n_tris * 3 * sizeof(uint32_t));
    memset(m, 0, sizeof *m);
}

gr_mesh gr_mesh_data_view(const gr_mesh_data *m)
{
    gr_mesh r;
    r.verts = m->verts;
    r.idx = m->idx;
    r.n_verts = m->n_verts;
    r.n_tris = m->n_tris;
    return r;
}

/* ---- writer ---------------------------------------------------------------- */

typedef struct sbuf {
    char *p;
    size_t n, cap;
    int failed;
} sbuf;

static void put(sbuf *b, const char *s, size_t n)
{
    if (b->failed) {
        return;
    }
    if (n > b->cap - b->n) {
        size_t ncap = (b->cap == 0) ? 65536 : b->cap;
        char *np = NULL;
        while (ncap - b->n < n) {
            if (ncap > SIZE_MAX / 2) {
                b->failed = 1;
                return;
            }
            ncap *= 2;
        }
        np = (char *)gr__realloc(NULL, b->p, b->cap, ncap);
        if (np == NULL) {
            b->failed = 1;
            return;
        }
        b->p = np;
        b->cap = ncap;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
}

gr_status gr_obj_write(const char *path, const gr_mesh *mesh, gr_error *err)
{
    sbuf b;
    char line[128];
    size_t i = 0;
    int n = 0;
    gr_status st = GR_OK;

    if (mesh == NULL || (mesh->n_verts > 0 && mesh->verts == NULL) ||
        (mesh->n_tris > 0 && mesh->idx == NULL)) {
        return gr_error_set(err, GR_EINVAL, "%s: no mesh to write", path);
    }
    for (i = 0; i < mesh->n_verts; i++) {
        gr_vec3 v = mesh->verts[i];
        if (!(v.x - v.x == 0.0f && v.y - v.y == 0.0f && v.z - v.z == 0.0f)) {
            return gr_error_set(err, GR_EINVAL, "%s: vertex %zu is not finite", path, i);
        }
    }
    for (i = 0; i < (size_t)mesh->n_tris * 3; i++) {
        if (mesh->idx[i] >= mesh->n_verts) {
            return gr_error_set(err, GR_EINVAL,
                                "%s: triangle %zu has index %u (mesh has %u vertices)", path, i / 3,
                                (unsigned)mesh->idx[i], (unsigned)mesh->n_verts);
        }
    }
    memset(&b, 0, sizeof b);
    n = snprintf(line, sizeof line, "# grotto: %lu vertices, %lu triangles\n",
                 (unsigned long)mesh->n_verts, (unsigned long)mesh->n_tris);
    put(&b, line, (size_t)n);
    /* %.9g: 9 significant digits round-trip every float exactly. */
    for (i = 0; i < mesh->n_verts; i++) {
        gr_vec3 v = mesh->verts[i];
        n = snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", (double)v.x, (double)v.y,
                     (double)v.z);
        put(&b, line, (size_t)n);
    }
    for (i = 0; i < mesh->n_tris; i++) {
        const uint32_t *t = mesh->idx + (3 * i);
        n = snprintf(line, sizeof line, "f %lu %lu %lu\n", (unsigned long)t[0] + 1,
                     (unsigned long)t[1] + 1, (unsigned long)t[2] + 1);
        put(&b, line, (size_t)n);
    }
    if (b.failed) {
        gr__free(NULL, b.p, b.cap);
        return gr_error_set(err, GR_ENOMEM, "%s: out of memory formatting the mesh", path);
    }
    st = gr_write_file_atomic(path, b.p, b.n, err);
    gr__free(NULL, b.p, b.cap);
    return st;
}
