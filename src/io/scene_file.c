/*
 * scene_file.c - scene files: parse, load, --set overrides, print back,
 * resolve the paths a scene names. The format is documented in
 * docs/scene.md; in short:
 *
 *   # a comment              [section]              key = value  # comment
 *
 * Lines: at most 4096 bytes (line ending not counted), LF or CRLF, no NUL
 * bytes; a UTF-8 byte-order mark at the very start is skipped. A '#' starts
 * a comment at the start of a line or after a space or tab, outside double
 * quotes (so "a#b.obj" is a path, "a #b" is "a"). Surrounding whitespace is
 * ignored. Values: numbers (decimal, strtof; NaN, infinities, overflow and
 * trailing garbage rejected), vectors of three numbers separated by
 * whitespace and/or single commas (for RGB keys one number means grey),
 * integers (decimal digits only), enum names, and paths (the rest of the
 * line, optionally in double quotes; paths cannot contain '"').
 *
 * Algorithm: one table, `keys`, lists every key with its section, kind,
 * place in gr_scene and range; parsing a line finds the row and
 * apply_value converts, range checks and stores. The file parser and
 * gr_scene_set share apply_value, so both accept exactly the same values.
 *
 * Invariants: the parsers work on a copy and store it only on success, so
 * on any error *s is unchanged. Errors are one line "NAME:LINE: message"
 * (files) or "--set ASSIGNMENT: message" (overrides). Within one file a key
 * may appear once, and the sun takes either `direction` or
 * `elevation`/`azimuth`, never both. gr_scene_format prints every key so
 * that gr_scene_parse reads back the identical struct: floats use the
 * shortest %.Ng (N <= 9) that strtof reads back to the same bits, and a
 * direction that is already unit length is stored as written, not
 * renormalised.
 */
#include "grotto/io.h"
#include "grotto/optics.h"
#include "io_int.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LINE_LIMIT 4096 /* bytes per line, without the line ending */
#define DEG2RAD (GR_PIF / 180.0f)

#if defined(__GNUC__) || defined(__clang__)
#define PRINTF_LIKE(f, a) __attribute__((format(printf, f, a)))
#else
#define PRINTF_LIKE(f, a)
#endif

/* ---- the key table -------------------------------------------------------- */

typedef enum vkind {
    V_REAL, /* one float */
    V_VEC3, /* three floats */
    V_DIR,  /* three floats, not all zero; stored as a unit vector */
    V_RGB,  /* three floats, or one for grey */
    V_INT,  /* one int */
    V_INT2, /* two ints */
    V_INT3, /* three ints */
    V_U32,  /* one uint32_t */
    V_REAL4, /* four floats */
    V_ENUM, /* a name; stored by the special handler */
    V_PATH, /* a string; stored by the special handler */
    V_WAVES /* waves.gerstner: ';'-separated 5-tuples, or none */
} vkind;

/* Keys whose storage is more than "write the numbers at off". */
typedef enum special {
    SP_NONE = 0,
    SP_SUN_DIR,
    SP_SUN_ELEV,
    SP_SUN_AZIM,
    SP_SKY_MODEL,
    SP_ENVMAP,
    SP_WAVES_MODEL,
    SP_SPECTRUM,
    SP_POW2,     /* an int that must be a power of two */
    SP_MINMAX,   /* a V_REAL4 box: xmin zmin xmax zmax, min <= max */
    SP_MESH,
    SP_METHOD,
    SP_EXTENT,    /* render.extent: auto, or a box with min < max */
    SP_INTERFACE,
    SP_OCCLUSION,
    SP_OCC_REFL,
    SP_WATER_TYPE, /* water.type: a named preset of sigma_a, sigma_s, g */
    SP_SUN_VIS,
    SP_SCATTER_SKY,
    SP_INTERP,
    SP_SCATTERING,
    SP_EXPOSURE, /* image.exposure: auto, or a number of stops */
    SP_TONE
} special;

typedef struct key_def {
    const char *section, *name;
    vkind kind;
    special sp;
    size_t off;            /* offsetof(gr_scene, ...) for the numeric kinds */
    float lo, hi;          /* float range, each component */
    int lo_open, hi_open;  /* 1: the bound itself is excluded */
    long long ilo, ihi;    /* integer range, each component */
    const char *names;     /* enum names, for messages */
} key_def;

#define OFF(f) offsetof(gr_scene, f)
#define KREAL(sec, key, kind, sp, f, lo, hi, lop, hop) \
    {sec, key, kind, sp, OFF(f), lo, hi, lop, hop, 0, 0, NULL}
#define KINT(sec, key, kind, f, lo, hi) {sec, key, kind, SP_NONE, OFF(f), 0.0f, 0.0f, 0, 0, lo, hi, NULL}
#define KENUM(sec, key, sp, names) {sec, key, V_ENUM, sp, 0, 0.0f, 0.0f, 0, 0, 0, 0, names}
#define KPATH(sec, key, sp) {sec, key, V_PATH, sp, 0, 0.0f, 0.0f, 0, 0, 0, 0, NULL}

/* Ranges: docs/scene.md has the same table; keep them in step. Upper bounds
 * such as 1e9 only keep the arithmetic finite. */
static const key_def keys[] = {
    KREAL("camera", "position", V_VEC3, SP_NONE, camera.position, -1e6f, 1e6f, 0, 0),
    KREAL("camera", "look_at", V_VEC3, SP_NONE, camera.look_at, -1e6f, 1e6f, 0, 0),
    KREAL("camera", "up", V_DIR, SP_NONE, camera.up, -1e6f, 1e6f, 0, 0),
    KREAL("camera", "vfov", V_REAL, SP_NONE, camera.vfov, 0.0f, 179.0f, 1, 0),

    /* 16384 x 16384 = 2^28, so each side's limit also bounds the pixel
     * count to 2^28 (the documented limit) without a cross-key check. */
    KINT("image", "width", V_INT, image.width, 1, 16384),
    KINT("image", "height", V_INT, image.height, 1, 16384),
    KREAL("image", "exposure", V_REAL, SP_EXPOSURE, image.exposure, -64.0f, 64.0f, 0, 0),
    KENUM("image", "tone", SP_TONE, "clamp, filmic"),

    KREAL("sun", "direction", V_DIR, SP_SUN_DIR, sun.direction, -1e6f, 1e6f, 0, 0),
    KREAL("sun", "elevation", V_REAL, SP_SUN_ELEV, sun.elevation, -90.0f, 90.0f, 0, 0),
    KREAL("sun", "azimuth", V_REAL, SP_SUN_AZIM, sun.azimuth, -360.0f, 360.0f, 0, 0),
    KREAL("sun", "radiance", V_RGB, SP_NONE, sun.radiance, 0.0f, 1e9f, 0, 0),
    KREAL("sun", "angular_radius", V_REAL, SP_NONE, sun.angular_radius, 0.0f, 5.0f, 0, 0),

    KENUM("sky", "model", SP_SKY_MODEL, "analytic, constant, envmap"),
    KREAL("sky", "color", V_RGB, SP_NONE, sky.color, 0.0f, 1e9f, 0, 0),
    KREAL("sky", "turbidity", V_REAL, SP_NONE, sky.turbidity, 1.7f, 10.0f, 0, 0),
    KREAL("sky", "intensity", V_REAL, SP_NONE, sky.intensity, 0.0f, 1e9f, 0, 0),
    KPATH("sky", "envmap", SP_ENVMAP),

    KENUM("water", "type", SP_WATER_TYPE,
          "pure, clear-ocean, jerlov-I, jerlov-IA, jerlov-IB, jerlov-II, jerlov-III, jerlov-1C, "
          "jerlov-3C, jerlov-5C, jerlov-7C, jerlov-9C"),
    KREAL("water", "ior", V_REAL, SP_NONE, water.ior, 1.0f, 2.0f, 0, 0),
    KREAL("water", "sigma_a", V_RGB, SP_NONE, water.sigma_a, 0.0f, 1e6f, 0, 0),
    KREAL("water", "sigma_s", V_RGB, SP_NONE, water.sigma_s, 0.0f, 1e6f, 0, 0),
    KREAL("water", "g", V_REAL, SP_NONE, water.g, -1.0f, 1.0f, 1, 1),
    KREAL("water", "depth", V_REAL, SP_NONE, water.depth, 0.0f, 10000.0f, 1, 0),
    KREAL("water", "floor_albedo", V_RGB, SP_NONE, water.floor_albedo, 0.0f, 1.0f, 0, 0),

    KENUM("waves", "model", SP_WAVES_MODEL, "flat, gerstner, spectrum"),
    KINT("waves", "grid", V_INT, waves.grid, 2, 4096),
    {"waves", "gerstner", V_WAVES, SP_NONE, 0, 0.0f, 0.0f, 0, 0, 0, 0, NULL},
    KENUM("waves", "spectrum", SP_SPECTRUM, "phillips, jonswap"),
    KREAL("waves", "wind_speed", V_REAL, SP_NONE, waves.wind_speed, 0.0f, 50.0f, 1, 0),
    KREAL("waves", "wind_direction", V_REAL, SP_NONE, waves.wind_direction, -360.0f, 360.0f, 0, 0),
    KREAL("waves", "fetch", V_REAL, SP_NONE, waves.fetch, 1.0f, 1e7f, 0, 0),
    KREAL("waves", "patch", V_REAL, SP_NONE, waves.patch, 0.0f, 100000.0f, 1, 0),
    {"waves", "resolution", V_INT, SP_POW2, OFF(waves.resolution), 0.0f, 0.0f, 0, 0, 4, 1024, NULL},
    KREAL("waves", "choppy", V_REAL, SP_NONE, waves.choppy, 0.0f, 4.0f, 0, 0),
    KREAL("waves", "calm", V_REAL, SP_NONE, waves.calm, 0.0f, 1.0f, 0, 0),
    KREAL("waves", "calm_box", V_REAL4, SP_MINMAX, waves.calm_box, -1e6f, 1e6f, 0, 0),
    KREAL("waves", "calm_blend", V_REAL, SP_NONE, waves.calm_blend, 0.0f, 1000.0f, 0, 0),

    KPATH("cave", "mesh", SP_MESH),
    KREAL("cave", "albedo", V_RGB, SP_NONE, cave.albedo, 0.0f, 1.0f, 0, 0),
    KREAL("cave", "ambient", V_RGB, SP_NONE, cave.ambient, 0.0f, 1e9f, 0, 0),

    KENUM("render", "method", SP_METHOD, "fast, reference, first_light"),
    KINT("render", "threads", V_INT, render.threads, 0, 256),
    KINT("render", "seed", V_U32, render.seed, 0, 4294967295LL),
    KINT("render", "floor_grid", V_INT2, render.floor_grid, 2, 1024),
    KINT("render", "volume_grid", V_INT3, render.volume_grid, 2, 1024),
    KINT("render", "rays", V_INT, render.rays, 1, 1048576),
    KINT("render", "ms_grid", V_INT3, render.ms_grid, 2, 256),
    KINT("render", "ms_orders", V_INT, render.ms_orders, 1, 64),
    KINT("render", "ms_steps", V_INT, render.ms_steps, 1, 4096),
    KINT("render", "sh_bands", V_INT, render.sh_bands, 1, 8),
    KINT("render", "steps", V_INT, render.steps, 1, 4096),
    KINT("render", "spp", V_INT, render.spp, 1, 1048576),
    KINT("render", "samples", V_INT, render.samples, 1, GR_SAMPLES_MAX),
    KREAL("render", "extent", V_REAL4, SP_EXTENT, render.extent, -1e6f, 1e6f, 0, 0),
    KENUM("render", "interface", SP_INTERFACE, "physical, paper"),
    KENUM("render", "occlusion", SP_OCCLUSION, "full, above_water"),
    KENUM("render", "occluded_reflection", SP_OCC_REFL, "rock, black"),
    KENUM("render", "sun_visibility", SP_SUN_VIS, "map, traced, grid"),
    KENUM("render", "scatter_sky", SP_SCATTER_SKY, "table, triple"),
    KENUM("render", "scattering", SP_SCATTERING, "single, multiple"),
    KENUM("render", "interpolation", SP_INTERP, "walls, linear"),
    KREAL("render", "transmission_tol", V_REAL, SP_NONE, render.transmission_tol, 0.0f, 1.0f, 0, 0),
};
#define N_KEYS ((int)(sizeof keys / sizeof keys[0]))

static const char *const sections[] = {"camera", "image", "sun", "sky",
                                       "water", "waves", "cave", "render"};
#define N_SECTIONS ((int)(sizeof sections / sizeof sections[0]))
#define KNOWN_SECTIONS "camera, image, sun, sky, water, waves, cave, render"

/* ---- small helpers -------------------------------------------------------- */

static gr_status fail(gr_error *err, gr_status code, const char *fmt, ...) PRINTF_LIKE(3, 4);
static gr_status fail(gr_error *err, gr_status code, const char *fmt, ...)
{
    va_list ap;
    if (err == NULL) {
        return code;
    }
    err->code = code;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return code;
}

/* A value-level problem, before the caller adds "FILE:LINE: key" or
 * "--set ASSIGNMENT". with_value: the caller shows "key = value". */
typedef struct vmsg {
    gr_status code;
    int with_value;
    char text[224];
} vmsg;

static gr_status vfail(vmsg *m, gr_status code, int with_value, const char *fmt, ...)
    PRINTF_LIKE(4, 5);
static gr_status vfail(vmsg *m, gr_status code, int with_value, const char *fmt, ...)
{
    va_list ap;
    m->code = code;
    m->with_value = with_value;
    va_start(ap, fmt);
    vsnprintf(m->text, sizeof m->text, fmt, ap);
    va_end(ap);
    return code;
}

static int is_blank(char c) { return c == ' ' || c == '\t'; }

/* Trims blanks off both ends of p[0 .. *n) in place; returns the start. */
static char *trim(char *p, size_t *n)
{
    while (*n > 0 && is_blank(p[0])) {
        p++;
        (*n)--;
    }
    while (*n > 0 && is_blank(p[*n - 1])) {
        (*n)--;
    }
    p[*n] = '\0';
    return p;
}

static int find_section(const char *name)
{
    int i = 0;
    for (i = 0; i < N_SECTIONS; i++) {
        if (strcmp(sections[i], name) == 0) {
            return i;
        }
    }
    return -1;
}

static int find_key(int section, const char *name)
{
    int i = 0;
    for (i = 0; i < N_KEYS; i++) {
        if (strcmp(keys[i].section, sections[section]) == 0 && strcmp(keys[i].name, name) == 0) {
            return i;
        }
    }
    return -1;
}

/* "ior, sigma_a, ..." for the keys of a section, in cap bytes (cap >= 1):
 * when they do not all fit, the keys that do, then ", ...". */
static void known_keys(int section, char *buf, size_t cap)
{
    char all[512];
    size_t len = 0, cut = 0;
    int i = 0;
    all[0] = '\0';
    for (i = 0; i < N_KEYS; i++) {
        if (strcmp(keys[i].section, sections[section]) == 0) {
            int n = snprintf(all + len, sizeof all - len, "%s%s", (len > 0) ? ", " : "",
                             keys[i].name);
            if (n < 0 || (size_t)n >= sizeof all - len) {
                break;
            }
            len += (size_t)n;
        }
    }
    if (cap == 0) {
        return;
    }
    if (len < cap) {
        memcpy(buf, all, len + 1);
        return;
    }
    /* Too long for the line: the keys that fit, then ", ...". */
    for (i = 0; (size_t)i + 1 < len; i++) {
        if (all[i] == ',' && (size_t)i + sizeof ", ..." <= cap) {
            cut = (size_t)i;
        }
    }
    if (cut > 0) {
        memcpy(buf, all, cut);
        memcpy(buf + cut, ", ...", sizeof ", ...");
    } else {
        snprintf(buf, cap, "...");
    }
}

/* "HEAD (known: KEYS)" for an unknown key of section: the list cut at a
 * key, ending in ", ...", where the whole line would not fit in a
 * gr_error. */
static gr_status unknown_key(gr_error *err, const char *head, int section)
{
    char known[sizeof(((gr_error *)0)->msg)];
    size_t used = strlen(head) + sizeof " (known: )";
    known_keys(section, known, (used < sizeof known) ? sizeof known - used : 1);
    return fail(err, GR_EFORMAT, "%s (known: %s)", head, known);
}

/* The documented range of a key: "[1, 2]", "(0, 179]", "[1, 16384]". */
static void range_text(const key_def *k, char *buf, size_t cap)
{
    if (k->kind == V_INT || k->kind == V_INT2 || k->kind == V_INT3 || k->kind == V_U32) {
        snprintf(buf, cap, "[%lld, %lld]", k->ilo, k->ihi);
    } else {
        snprintf(buf, cap, "%c%g, %g%c", k->lo_open ? '(' : '[', (double)k->lo, (double)k->hi,
                 k->hi_open ? ')' : ']');
    }
}

/* ---- values --------------------------------------------------------------- */

/* Splits v in place into at most max tokens separated by blanks and/or
 * single commas; *count gets the number found (even beyond max). */
static gr_status split_tokens(char *v, char **toks, int max, int *count, vmsg *m)
{
    size_t i = 0;
    int n = 0, comma = 0;
    for (;;) {
        while (is_blank(v[i])) {
            i++;
        }
        if (v[i] == '\0') {
            break;
        }
        if (v[i] == ',') {
            if (n == 0 || comma) {
                return vfail(m, GR_EFORMAT, 1, "misplaced ','");
            }
            comma = 1;
            i++;
            continue;
        }
        if (n < max) {
            toks[n] = &v[i];
        }
        n++;
        comma = 0;
        while (v[i] != '\0' && !is_blank(v[i]) && v[i] != ',') {
            i++;
        }
        if (v[i] == ',') {
            v[i++] = '\0';
            comma = 1;
        } else if (v[i] != '\0') {
            v[i++] = '\0';
        }
    }
    if (comma) {
        return vfail(m, GR_EFORMAT, 1, "misplaced ','");
    }
    *count = n;
    return GR_OK;
}

static int lower_equal(const char *a, const char *b)
{
    for (; *a != '\0' && *b != '\0'; a++, b++) {
        char c = *a;
        if (c >= 'A' && c <= 'Z') {
            c = (char)(c - 'A' + 'a');
        }
        if (c != *b) {
            return 0;
        }
    }
    return *a == *b;
}

/* A decimal float: strtof, so the value is the correctly rounded float, the
 * same bits a C compiler gives the literal. */
static gr_status parse_real(const char *tok, float *out, vmsg *m)
{
    const char *p = tok;
    char *end = NULL;
    float v = 0.0f;
    if (*p == '+' || *p == '-') {
        p++;
    }
    if (lower_equal(p, "nan") || lower_equal(p, "inf") || lower_equal(p, "infinity") ||
        (strncmp(p, "nan(", 4) == 0) || (strncmp(p, "NAN(", 4) == 0)) {
        return vfail(m, GR_EFORMAT, 0, "'%s' is not a finite number", tok);
    }
    /* Decimal only: strtof would also take hexadecimal floats. */
    if (!((*p >= '0' && *p <= '9') || *p == '.') || strpbrk(p, "xXpP") != NULL) {
        return vfail(m, GR_EFORMAT, 0, "'%s' is not a number", tok);
    }
    errno = 0;
    v = strtof(tok, &end);
    if (end == tok || *end != '\0') {
        return vfail(m, GR_EFORMAT, 0, "'%s' is not a number", tok);
    }
    if (errno == ERANGE && (v > FLT_MAX || v < -FLT_MAX)) {
        return vfail(m, GR_ERANGE, 0, "'%s' is too large for a float", tok);
    }
    if (v != v || v > FLT_MAX || v < -FLT_MAX) {
        return vfail(m, GR_EFORMAT, 0, "'%s' is not a finite number", tok);
    }
    /* Underflow to a denormal or zero is accepted: it is the nearest float. */
    *out = v;
    return GR_OK;
}

/* Decimal digits with an optional sign; saturates far outside every range
 * so an overflowing number is reported as out of range. */
static gr_status parse_int(const char *tok, long long *out, vmsg *m)
{
    const char *p = tok;
    long long v = 0;
    int neg = 0;
    if (*p == '+' || *p == '-') {
        neg = (*p == '-');
        p++;
    }
    if (*p == '\0') {
        return vfail(m, GR_EFORMAT, 0, "'%s' is not an integer", tok);
    }
    for (; *p != '\0'; p++) {
        if (*p < '0' || *p > '9') {
            return vfail(m, GR_EFORMAT, 0, "'%s' is not an integer", tok);
        }
        if (v < 1000000000000000LL) {
            v = (v * 10) + (*p - '0');
        }
    }
    *out = neg ? -v : v;
    return GR_OK;
}

static int real_in_range(const key_def *k, float v)
{
    if (k->lo_open ? !(v > k->lo) : !(v >= k->lo)) {
        return 0;
    }
    if (k->hi_open ? !(v < k->hi) : !(v <= k->hi)) {
        return 0;
    }
    return 1;
}

static gr_status out_of_range(const key_def *k, vmsg *m)
{
    char r[64];
    range_text(k, r, sizeof r);
    return vfail(m, GR_ERANGE, 1, "out of range %s", r);
}

/* A path value: the whole value, or the text between double quotes. */
static gr_status parse_string(char *v, const char **out, int *quoted, vmsg *m)
{
    *quoted = 0;
    if (v[0] == '"') {
        char *q = strchr(v + 1, '"');
        if (q == NULL) {
            return vfail(m, GR_EFORMAT, 0, "missing closing '\"'");
        }
        if (q[1] != '\0') {
            return vfail(m, GR_EFORMAT, 0, "text after the closing '\"'");
        }
        *q = '\0';
        v++;
        *quoted = 1;
    } else if (strchr(v, '"') != NULL) {
        return vfail(m, GR_EFORMAT, 0, "'\"' inside a value (paths cannot contain '\"')");
    }
    if (strlen(v) >= GR_PATH_MAX) {
        return vfail(m, GR_ERANGE, 0, "path longer than %d bytes", GR_PATH_MAX - 1);
    }
    *out = v;
    return GR_OK;
}

/* The sun's elevation and azimuth (degrees) of a unit direction: the inverse
 * of gr_sun_direction_from_angles, so either form can be switched to. */
static void angles_from_direction(gr_vec3 d, gr_real *elevation, gr_real *azimuth)
{
    gr_real y = gr_clampr(d.y, -1.0f, 1.0f);
    *elevation = gr_asinf(y) / DEG2RAD;
    *azimuth = gr_atan2f(d.x, -d.z) / DEG2RAD;
}

static gr_status set_enum(gr_scene *s, const key_def *k, const char *v, vmsg *m)
{
    int ok = 1;
    switch (k->sp) {
    case SP_SKY_MODEL:
        if (strcmp(v, "analytic") == 0) {
            s->sky.kind = GR_SKY_ANALYTIC;
        } else if (strcmp(v, "constant") == 0) {
            s->sky.kind = GR_SKY_CONSTANT;
        } else if (strcmp(v, "envmap") == 0) {
            s->sky.kind = GR_SKY_ENVMAP;
        } else {
            ok = 0;
        }
        break;
    case SP_WAVES_MODEL:
        if (strcmp(v, "flat") == 0) {
            s->waves.model = GR_WAVES_FLAT;
        } else if (strcmp(v, "gerstner") == 0) {
            s->waves.model = GR_WAVES_GERSTNER;
        } else if (strcmp(v, "spectrum") == 0) {
            s->waves.model = GR_WAVES_SPECTRUM;
        } else {
            ok = 0;
        }
        break;
    case SP_SPECTRUM:
        if (strcmp(v, "phillips") == 0) {
            s->waves.spectrum = GR_SPECTRUM_PHILLIPS;
        } else if (strcmp(v, "jonswap") == 0) {
            s->waves.spectrum = GR_SPECTRUM_JONSWAP;
        } else {
            ok = 0;
        }
        break;
    case SP_METHOD:
        if (strcmp(v, "first_light") == 0) {
            s->render.method = GR_METHOD_FIRST_LIGHT;
        } else if (strcmp(v, "fast") == 0) {
            s->render.method = GR_METHOD_FAST;
        } else if (strcmp(v, "reference") == 0) {
            s->render.method = GR_METHOD_REFERENCE;
        } else {
            ok = 0;
        }
        break;
    case SP_INTERFACE:
        ok = (strcmp(v, "physical") == 0 || strcmp(v, "paper") == 0);
        s->render.paper_interface = (strcmp(v, "paper") == 0);
        break;
    case SP_OCCLUSION:
        ok = (strcmp(v, "full") == 0 || strcmp(v, "above_water") == 0);
        s->render.above_water_only = (strcmp(v, "above_water") == 0);
        break;
    case SP_WATER_TYPE: {
        gr_water_optics w;
        ok = (gr_water_preset(v, &w, NULL) == GR_OK);
        if (ok) {
            s->water.sigma_a = w.sigma_a;
            s->water.sigma_s = w.sigma_s;
            s->water.g = w.g;
        }
        break;
    }
    case SP_SCATTER_SKY:
        ok = (strcmp(v, "table") == 0 || strcmp(v, "triple") == 0);
        s->render.scatter_triple = (strcmp(v, "triple") == 0);
        break;
    case SP_SCATTERING:
        ok = (strcmp(v, "single") == 0 || strcmp(v, "multiple") == 0);
        s->render.multiple = (strcmp(v, "multiple") == 0);
        break;
    case SP_INTERP:
        ok = (strcmp(v, "walls") == 0 || strcmp(v, "linear") == 0);
        s->render.linear_reads = (strcmp(v, "linear") == 0);
        break;
    case SP_SUN_VIS:
        ok = (strcmp(v, "traced") == 0 || strcmp(v, "grid") == 0 || strcmp(v, "map") == 0);
        s->render.sun_grid = (strcmp(v, "grid") == 0);
        s->render.sun_map = (strcmp(v, "map") == 0);
        break;
    case SP_OCC_REFL:
        ok = (strcmp(v, "rock") == 0 || strcmp(v, "black") == 0);
        s->render.black_reflection = (strcmp(v, "black") == 0);
        break;
    case SP_TONE:
        ok = (strcmp(v, "clamp") == 0 || strcmp(v, "filmic") == 0);
        s->image.tone = (strcmp(v, "filmic") == 0) ? GR_TONE_FILMIC : GR_TONE_CLAMP;
        break;
    default:
        ok = 0;
        break;
    }
    if (!ok) {
        return vfail(m, GR_EFORMAT, 0, "unknown value '%s' (known: %s)", v, k->names);
    }
    return GR_OK;
}

/* waves.gerstner: "none", or up to GR_GERSTNER_MAX tuples "direction
 * wavelength amplitude steepness phase" separated by ';'. All or nothing:
 * the components replace the previous ones only when every tuple is good. */
static gr_status set_gerstner(gr_scene *s, char *v, vmsg *m)
{
    static const char *const field[5] = {"direction", "wavelength", "amplitude", "steepness",
                                         "phase"};
    static const float lo[5] = {-360.0f, 0.0f, 0.0f, 0.0f, -360.0f};
    static const float hi[5] = {360.0f, 10000.0f, 100.0f, 1.0f, 360.0f};
    static const int lo_open[5] = {0, 1, 0, 0, 0};
    gr_gerstner_wave w[GR_GERSTNER_MAX];
    int count = 0, i = 0;
    char *p = v;
    memset(w, 0, sizeof w);
    if (strcmp(v, "none") != 0) {
        for (;;) {
            char *semi = strchr(p, ';'), *toks[5];
            size_t tn = 0;
            int n = 0;
            float r[5];
            if (semi != NULL) {
                *semi = '\0';
            }
            tn = strlen(p);
            p = trim(p, &tn);
            if (tn == 0) {
                return vfail(m, GR_EFORMAT, 1, "empty component (before or after a ';')");
            }
            if (count == GR_GERSTNER_MAX) {
                return vfail(m, GR_ERANGE, 1, "more than %d components", GR_GERSTNER_MAX);
            }
            if (split_tokens(p, toks, 5, &n, m) != GR_OK) {
                return m->code;
            }
            if (n != 5) {
                return vfail(m, GR_EFORMAT, 1,
                             "component %d: expected 5 numbers (direction wavelength amplitude "
                             "steepness phase), got %d",
                             count + 1, n);
            }
            for (i = 0; i < 5; i++) {
                if (parse_real(toks[i], &r[i], m) != GR_OK) {
                    return m->code;
                }
                if ((lo_open[i] ? !(r[i] > lo[i]) : !(r[i] >= lo[i])) || !(r[i] <= hi[i])) {
                    return vfail(m, GR_ERANGE, 1, "component %d: %s out of range %c%g, %g]",
                                 count + 1, field[i], lo_open[i] ? '(' : '[', (double)lo[i],
                                 (double)hi[i]);
                }
            }
            w[count].direction = r[0];
            w[count].wavelength = r[1];
            w[count].amplitude = r[2];
            w[count].steepness = r[3];
            w[count].phase = r[4];
            count++;
            if (semi == NULL) {
                break;
            }
            p = semi + 1;
        }
    }
    s->waves.n_gerstner = count;
    memcpy(s->waves.gerstner, w, sizeof w);
    return GR_OK;
}

/* Converts, checks and stores one value (trimmed, non-empty) into *s.
 * line: the file line, or -1 for gr_scene_set (kept for the path keys). */
static gr_status apply_one(gr_scene *s, const key_def *k, const char *value, int line, vmsg *m)
{
    char buf[LINE_LIMIT + 1];
    char *toks[4];
    int n = 0, want = 0, i = 0;
    float r[4];
    long long iv[3];

    if (strlen(value) > LINE_LIMIT) {
        return vfail(m, GR_ERANGE, 0, "value longer than %d bytes", LINE_LIMIT);
    }
    strcpy(buf, value);

    if (k->kind == V_ENUM) {
        return set_enum(s, k, buf, m);
    }
    if (k->kind == V_WAVES) {
        return set_gerstner(s, buf, m);
    }
    if (k->kind == V_PATH) {
        const char *path = NULL;
        int quoted = 0;
        if (parse_string(buf, &path, &quoted, m) != GR_OK) {
            return m->code;
        }
        if (k->sp == SP_ENVMAP) {
            gr_scene_copy_path(s->sky.envmap, path);
            s->sky.envmap_line = line;
        } else if (!quoted && strcmp(path, "builtin") == 0) {
            s->cave.builtin = 1;
            s->cave.none = 0;
            gr_scene_copy_path(s->cave.obj, "");
            s->cave.obj_line = line;
        } else if (!quoted && strcmp(path, "none") == 0) {
            s->cave.builtin = 0;
            s->cave.none = 1;
            gr_scene_copy_path(s->cave.obj, "");
            s->cave.obj_line = line;
        } else if (path[0] == '\0') {
            return vfail(m, GR_EFORMAT, 0, "empty path (use builtin or none)");
        } else {
            s->cave.builtin = 0;
            s->cave.none = 0;
            gr_scene_copy_path(s->cave.obj, path);
            s->cave.obj_line = line;
        }
        return GR_OK;
    }

    if (k->sp == SP_EXTENT && strcmp(buf, "auto") == 0) {
        s->render.extent_auto = 1;
        return GR_OK;
    }
    if (k->sp == SP_EXPOSURE && strcmp(buf, "auto") == 0) {
        /* The number is unused while auto; 0 keeps the struct canonical
         * (the printed scene reads back to the same bits). */
        s->image.exposure_auto = 1;
        s->image.exposure = 0.0f;
        return GR_OK;
    }
    if (split_tokens(buf, toks, 4, &n, m) != GR_OK) {
        return m->code;
    }
    switch (k->kind) {
    case V_VEC3:
    case V_DIR:
    case V_INT3:
        want = 3;
        break;
    case V_INT2:
        want = 2;
        break;
    case V_REAL4:
        want = 4;
        break;
    case V_RGB:
        want = (n == 1) ? 1 : 3;
        break;
    default:
        want = 1;
        break;
    }
    if (n != want) {
        const char *what = (k->kind == V_INT || k->kind == V_INT2 || k->kind == V_INT3 ||
                            k->kind == V_U32)
                               ? ((want == 1) ? "integer" : "integers")
                               : ((want == 1) ? "number" : "numbers");
        if (k->kind == V_RGB) {
            return vfail(m, GR_EFORMAT, 1, "expected 3 numbers (or 1 for grey), got %d", n);
        }
        return vfail(m, GR_EFORMAT, 1, "expected %d %s, got %d", want, what, n);
    }

    if (k->kind == V_INT || k->kind == V_INT2 || k->kind == V_INT3 || k->kind == V_U32) {
        for (i = 0; i < n; i++) {
            if (parse_int(toks[i], &iv[i], m) != GR_OK) {
                return m->code;
            }
        }
        for (i = 0; i < n; i++) {
            if (iv[i] < k->ilo || iv[i] > k->ihi) {
                return out_of_range(k, m);
            }
        }
        if (k->sp == SP_POW2 && (iv[0] & (iv[0] - 1)) != 0) {
            return vfail(m, GR_ERANGE, 1, "not a power of two");
        }
        if (k->kind == V_U32) {
            *(uint32_t *)(void *)((char *)s + k->off) = (uint32_t)iv[0];
        } else {
            int *dst = (int *)(void *)((char *)s + k->off);
            for (i = 0; i < n; i++) {
                dst[i] = (int)iv[i];
            }
        }
        return GR_OK;
    }

    for (i = 0; i < n; i++) {
        if (parse_real(toks[i], &r[i], m) != GR_OK) {
            return m->code;
        }
    }
    for (i = 0; i < n; i++) {
        if (!real_in_range(k, r[i])) {
            return out_of_range(k, m);
        }
    }
    if (k->kind == V_REAL4) {
        gr_real *dst = (gr_real *)(void *)((char *)s + k->off);
        if (k->sp == SP_MINMAX && (!(r[0] <= r[2]) || !(r[1] <= r[3]))) {
            return vfail(m, GR_ERANGE, 1, "expected xmin zmin xmax zmax with min <= max");
        }
        if (k->sp == SP_EXTENT) {
            if (!(r[0] < r[2]) || !(r[1] < r[3])) {
                return vfail(m, GR_ERANGE, 1,
                             "expected auto, or xmin zmin xmax zmax with min < max");
            }
            s->render.extent_auto = 0;
        }
        for (i = 0; i < 4; i++) {
            dst[i] = r[i];
        }
        return GR_OK;
    }
    if (k->kind == V_REAL) {
        gr_real *dst = (gr_real *)(void *)((char *)s + k->off);
        *dst = r[0];
        if (k->sp == SP_EXPOSURE) {
            s->image.exposure_auto = 0;
        }
        if (k->sp == SP_SUN_ELEV || k->sp == SP_SUN_AZIM) {
            /* Either angle switches the sun to the angle form; the other
             * angle keeps its value (derived from the direction if that
             * was the form before). */
            s->sun.from_angles = 1;
            s->sun.direction = gr_sun_direction_from_angles(s->sun.elevation, s->sun.azimuth);
        }
        return GR_OK;
    }
    {
        gr_vec3 v = (n == 1) ? gr_v3(r[0], r[0], r[0]) : gr_v3(r[0], r[1], r[2]);
        if (k->kind == V_DIR) {
            gr_real l2 = gr_v3_dot(v, v);
            if (!(l2 > 0.0f)) {
                return vfail(m, GR_ERANGE, 1, "must not be the zero vector");
            }
            /* A tiny vector (l2 near or in the subnormals, e.g. 1e-20 3e-21
             * 1e-21) first scaled by its largest component, so that the
             * normalised result is unit to float precision and prints back
             * to the same bits (found by tests/fuzz/fuzz_scene.c). Larger
             * vectors are normalised as they always were. */
            if (l2 < 1e-30f) {
                gr_real ax = (v.x < 0.0f) ? -v.x : v.x, ay = (v.y < 0.0f) ? -v.y : v.y;
                gr_real az = (v.z < 0.0f) ? -v.z : v.z;
                gr_real big = (ax > ay) ? ax : ay;
                big = (az > big) ? az : big;
                v = gr_v3(v.x / big, v.y / big, v.z / big);
                l2 = gr_v3_dot(v, v);
            }
            /* Already unit (as gr_scene_format prints one): keep the bits,
             * so the round trip is exact; otherwise normalise. */
            if (!(l2 >= 1.0f - 1e-6f && l2 <= 1.0f + 1e-6f)) {
                v = gr_v3_normalize(v);
            }
        }
        *(gr_vec3 *)(void *)((char *)s + k->off) = v;
        if (k->sp == SP_SUN_DIR) {
            s->sun.from_angles = 0;
            angles_from_direction(v, &s->sun.elevation, &s->sun.azimuth);
        }
    }
    return GR_OK;
}

static gr_status apply_value(gr_scene *s, const key_def *k, const char *value, int line, vmsg *m)
{
    gr_status st = apply_one(s, k, value, line, m);
    if (st == GR_EFORMAT && k->sp == SP_EXPOSURE) {
        /* Not a number (a name, two numbers, nan, ...): say what is
         * accepted, auto being the other form. */
        return vfail(m, GR_EFORMAT, 0, "'%.64s' is not auto or a number of stops in [-64, 64]",
                     value);
    }
    return st;
}

/* ---- the file parser ------------------------------------------------------ */

typedef struct pstate {
    const char *name;
    int section;         /* index into sections, -1 before the first */
    int line_of[N_KEYS]; /* line where each key was given, 0 if not */
} pstate;

/* Cuts the comment off a line: a '#' at the start or after a blank, outside
 * double quotes. */
static void strip_comment(char *p, size_t *n)
{
    size_t i = 0;
    int quoted = 0;
    for (i = 0; i < *n; i++) {
        if (p[i] == '"') {
            quoted = !quoted;
        } else if (p[i] == '#' && !quoted && (i == 0 || is_blank(p[i - 1]))) {
            *n = i;
            p[i] = '\0';
            return;
        }
    }
}

static gr_status parse_line(gr_scene *s, pstate *ps, char *raw, size_t n, int line, gr_error *err)
{
    char *p = NULL, *eq = NULL, *key = NULL, *value = NULL;
    size_t kn = 0, vn = 0;
    int ki = 0;
    vmsg m;
    const key_def *k = NULL;

    strip_comment(raw, &n);
    p = trim(raw, &n);
    if (n == 0) {
        return GR_OK;
    }
    if (p[0] == '[') {
        char *inner = p + 1;
        size_t in = 0;
        int sec = 0;
        if (n < 2 || p[n - 1] != ']') {
            return fail(err, GR_EFORMAT, "%s:%d: malformed section header (expected '[name]')",
                        ps->name, line);
        }
        in = n - 2;
        inner = trim(inner, &in);
        sec = find_section(inner);
        if (sec < 0) {
            return fail(err, GR_EFORMAT, "%s:%d: unknown section [%s] (known: %s)", ps->name, line,
                        inner, KNOWN_SECTIONS);
        }
        ps->section = sec;
        return GR_OK;
    }
    eq = strchr(p, '=');
    if (eq == NULL) {
        return fail(err, GR_EFORMAT, "%s:%d: expected 'key = value' or '[section]'", ps->name,
                    line);
    }
    if (ps->section < 0) {
        return fail(err, GR_EFORMAT, "%s:%d: key outside any section", ps->name, line);
    }
    kn = (size_t)(eq - p);
    vn = n - kn - 1;
    value = trim(eq + 1, &vn);
    key = trim(p, &kn);
    if (kn == 0) {
        return fail(err, GR_EFORMAT, "%s:%d: missing key before '='", ps->name, line);
    }
    ki = find_key(ps->section, key);
    if (ki < 0) {
        char head[sizeof(((gr_error *)0)->msg)];
        /* cut at the message's length, as every message is (the return
         * value is looked at, so gcc -O3 does not call it a mistake) */
        if (snprintf(head, sizeof head, "%s:%d: unknown key '%s' in [%s]", ps->name, line, key,
                     sections[ps->section]) < 0) {
            head[0] = '\0';
        }
        return unknown_key(err, head, ps->section);
    }
    k = &keys[ki];
    if (vn == 0) {
        return fail(err, GR_EFORMAT, "%s:%d: %s.%s: missing value", ps->name, line, k->section,
                    k->name);
    }
    if (ps->line_of[ki] != 0) {
        return fail(err, GR_EFORMAT, "%s:%d: duplicate key %s.%s (first given on line %d)",
                    ps->name, line, k->section, k->name, ps->line_of[ki]);
    }
    if (k->sp == SP_SUN_DIR || k->sp == SP_SUN_ELEV || k->sp == SP_SUN_AZIM) {
        int other = -1, j = 0;
        for (j = 0; j < N_KEYS && other < 0; j++) {
            int is_dir = (keys[j].sp == SP_SUN_DIR);
            int is_angle = (keys[j].sp == SP_SUN_ELEV || keys[j].sp == SP_SUN_AZIM);
            if (ps->line_of[j] != 0 && ((k->sp == SP_SUN_DIR) ? is_angle : is_dir)) {
                other = j;
            }
        }
        if (other >= 0) {
            return fail(err, GR_EFORMAT,
                        "%s:%d: sun.%s: sun.%s was given on line %d; give either direction or "
                        "elevation/azimuth, not both",
                        ps->name, line, k->name, keys[other].name, ps->line_of[other]);
        }
    }
    if (apply_value(s, k, value, line, &m) != GR_OK) {
        if (m.with_value) {
            return fail(err, m.code, "%s:%d: %s.%s = %s: %s", ps->name, line, k->section, k->name,
                        value, m.text);
        }
        return fail(err, m.code, "%s:%d: %s.%s: %s", ps->name, line, k->section, k->name, m.text);
    }
    ps->line_of[ki] = line;
    return GR_OK;
}

gr_status gr_scene_parse(const char *text, size_t len, const char *name, gr_scene *s,
                         gr_error *err)
{
    gr_scene tmp;
    pstate ps;
    char buf[LINE_LIMIT + 1];
    size_t pos = 0;
    int line = 0;

    if (name == NULL) {
        name = "(scene)";
    }
    if (s == NULL || (text == NULL && len > 0)) {
        return fail(err, GR_EINVAL, "%s: no scene or no text to parse", name);
    }
    memset(&ps, 0, sizeof ps);
    ps.name = name;
    ps.section = -1;
    tmp = *s;
    /* Lines recorded against another file no longer name a line of this
     * one: forget them (0 = unknown). */
    if (strncmp(tmp.source, name, GR_PATH_MAX - 1) != 0) {
        gr_scene_copy_path(tmp.source, name);
        if (tmp.cave.obj_line > 0) {
            tmp.cave.obj_line = 0;
        }
        if (tmp.sky.envmap_line > 0) {
            tmp.sky.envmap_line = 0;
        }
    }
    /* A UTF-8 byte-order mark, as some editors write. */
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) {
        pos = 3;
    }
    while (pos < len) {
        size_t start = pos, end = 0, n = 0;
        gr_status st = GR_OK;
        line++;
        while (pos < len && text[pos] != '\n') {
            if (text[pos] == '\0') {
                return fail(err, GR_EFORMAT, "%s:%d: NUL byte in the text", name, line);
            }
            pos++;
        }
        end = pos;
        if (pos < len) {
            pos++; /* the '\n' */
        }
        if (end > start && text[end - 1] == '\r') {
            end--;
        }
        n = end - start;
        if (n > LINE_LIMIT) {
            return fail(err, GR_EFORMAT, "%s:%d: line longer than %d bytes", name, line,
                        LINE_LIMIT);
        }
        memcpy(buf, text + start, n);
        buf[n] = '\0';
        st = parse_line(&tmp, &ps, buf, n, line, err);
        if (st != GR_OK) {
            return st;
        }
    }
    *s = tmp;
    gr_error_clear(err);
    return GR_OK;
}

gr_status gr_scene_load(const char *path, gr_scene *s, gr_error *err)
{
    gr_scene tmp;
    char *text = NULL;
    size_t size = 0, plen = 0;
    const char *slash = NULL;
    gr_status st = GR_OK;

    if (path == NULL || s == NULL) {
        return fail(err, GR_EINVAL, "gr_scene_load: no path or no scene");
    }
    plen = strlen(path);
    if (plen >= GR_PATH_MAX) {
        return fail(err, GR_ERANGE, "%.64s...: path longer than %d bytes", path, GR_PATH_MAX - 1);
    }
    st = gr_read_file(path, NULL, &text, &size, err);
    if (st != GR_OK) {
        return st;
    }
    gr_scene_default(&tmp);
    st = gr_scene_parse(text, size, path, &tmp, err);
    gr__free(NULL, text, size + 1);
    if (st != GR_OK) {
        return st;
    }
    /* base_dir: the path up to and including its last '/'. */
    slash = strrchr(path, '/');
    memset(tmp.base_dir, 0, sizeof tmp.base_dir);
    if (slash != NULL) {
        memcpy(tmp.base_dir, path, (size_t)(slash - path) + 1);
    }
    *s = tmp;
    return GR_OK;
}

gr_status gr_scene_set(gr_scene *s, const char *assignment, gr_error *err)
{
    gr_scene tmp;
    char buf[LINE_LIMIT + 1];
    char *eq = NULL, *dot = NULL, *left = NULL, *key = NULL, *value = NULL;
    size_t n = 0, ln = 0, vn = 0, kn = 0;
    int sec = 0, ki = 0;
    vmsg m;

    if (s == NULL || assignment == NULL) {
        return fail(err, GR_EINVAL, "--set: no scene or no assignment");
    }
    n = strlen(assignment);
    if (n > LINE_LIMIT) {
        return fail(err, GR_ERANGE, "--set %.40s...: longer than %d bytes", assignment,
                    LINE_LIMIT);
    }
    if (strpbrk(assignment, "\r\n") != NULL) {
        return fail(err, GR_EFORMAT, "--set %s: contains a line break", assignment);
    }
    memcpy(buf, assignment, n + 1);
    eq = strchr(buf, '=');
    if (eq == NULL) {
        return fail(err, GR_EFORMAT, "--set %s: expected section.key=value", assignment);
    }
    *eq = '\0';
    ln = (size_t)(eq - buf);
    left = trim(buf, &ln);
    dot = strchr(left, '.');
    if (dot == NULL) {
        return fail(err, GR_EFORMAT, "--set %s: expected section.key=value", assignment);
    }
    *dot = '\0';
    ln = (size_t)(dot - left);
    left = trim(left, &ln);
    kn = strlen(dot + 1);
    key = trim(dot + 1, &kn);
    vn = strlen(eq + 1);
    value = trim(eq + 1, &vn);
    sec = find_section(left);
    if (sec < 0) {
        return fail(err, GR_EFORMAT, "--set %s: unknown section [%s] (known: %s)", assignment,
                    left, KNOWN_SECTIONS);
    }
    ki = find_key(sec, key);
    if (ki < 0) {
        char head[sizeof(((gr_error *)0)->msg)];
        if (snprintf(head, sizeof head, "--set %s: unknown key '%s' in [%s]", assignment, key,
                     sections[sec]) < 0) {
            head[0] = '\0';
        }
        return unknown_key(err, head, sec);
    }
    if (vn == 0) {
        return fail(err, GR_EFORMAT, "--set %s: missing value", assignment);
    }
    tmp = *s;
    if (apply_value(&tmp, &keys[ki], value, -1, &m) != GR_OK) {
        return fail(err, m.code, "--set %s: %s", assignment, m.text);
    }
    *s = tmp;
    gr_error_clear(err);
    return GR_OK;
}

/* ---- printing -------------------------------------------------------------- */

typedef struct sbuf {
    char *buf;
    size_t cap, len;
} sbuf;

static void put(sbuf *b, const char *fmt, ...) PRINTF_LIKE(2, 3);
static void put(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    int n = 0;
    va_start(ap, fmt);
    if (b->buf != NULL && b->len < b->cap) {
        n = vsnprintf(b->buf + b->len, b->cap - b->len, fmt, ap);
    } else {
        n = vsnprintf(NULL, 0, fmt, ap);
    }
    va_end(ap);
    if (n > 0) {
        b->len += (size_t)n;
    }
}

/* The shortest %.Ng (N <= 9) that strtof reads back to the same bits, but
 * with at least every digit before the point (so 180, not 1.8e+02). */
static void real_text(float v, char *out, size_t cap)
{
    int prec = 1, digits = 1;
    float a = (v < 0.0f) ? -v : v;
    double p10 = 10.0;
    while (digits < 9 && (double)a >= p10) {
        digits++;
        p10 *= 10.0;
    }
    for (prec = digits; prec <= 9; prec++) {
        float back = 0.0f;
        snprintf(out, cap, "%.*g", prec, (double)v);
        back = strtof(out, NULL);
        if (memcmp(&back, &v, sizeof v) == 0) {
            return;
        }
    }
    snprintf(out, cap, "%.9g", (double)v);
}

static void put_real(sbuf *b, const char *key, gr_real v)
{
    char t[32];
    real_text(v, t, sizeof t);
    put(b, "%s = %s\n", key, t);
}

static void put_vec(sbuf *b, const char *key, gr_vec3 v)
{
    char x[32], y[32], z[32];
    real_text(v.x, x, sizeof x);
    real_text(v.y, y, sizeof y);
    real_text(v.z, z, sizeof z);
    put(b, "%s = %s %s %s\n", key, x, y, z);
}

size_t gr_scene_format(const gr_scene *s, char *buf, size_t cap)
{
    sbuf b;
    const char *sky_model = "analytic";
    b.buf = buf;
    b.cap = (buf == NULL) ? 0 : cap;
    b.len = 0;
    if (b.cap > 0) {
        buf[0] = '\0';
    }
    if (s == NULL) {
        return 0;
    }

    put(&b, "# grotto scene file (docs/scene.md lists every key with its unit, range and\n"
            "# default). Metres, right-handed, y up, the still water surface at y = 0.\n");

    put(&b, "\n# camera: positions in metres; vfov: vertical field of view in degrees\n");
    put(&b, "[camera]\n");
    put_vec(&b, "position", s->camera.position);
    put_vec(&b, "look_at", s->camera.look_at);
    put_vec(&b, "up", s->camera.up);
    put_real(&b, "vfov", s->camera.vfov);

    put(&b, "\n# image: pixels; exposure: auto (from the image's own radiance) or stops\n"
            "# (8-bit output = radiance * 2^exposure); tone: clamp or filmic (a shoulder)\n");
    put(&b, "[image]\n");
    put(&b, "width = %d\nheight = %d\n", s->image.width, s->image.height);
    if (s->image.exposure_auto) {
        put(&b, "exposure = auto\n");
    } else {
        put_real(&b, "exposure", s->image.exposure);
    }
    put(&b, "tone = %s\n", (s->image.tone == GR_TONE_FILMIC) ? "filmic" : "clamp");

    put(&b, "\n# sun: degrees (or direction = x y z toward the sun); radiance is L^sun,\n"
            "# the irradiance normal to the beam; angular_radius 0 = a delta sun\n");
    put(&b, "[sun]\n");
    if (s->sun.from_angles) {
        put_real(&b, "elevation", s->sun.elevation);
        put_real(&b, "azimuth", s->sun.azimuth);
    } else {
        put_vec(&b, "direction", s->sun.direction);
    }
    put_vec(&b, "radiance", s->sun.radiance);
    put_real(&b, "angular_radius", s->sun.angular_radius);

    if (s->sky.kind == GR_SKY_CONSTANT) {
        sky_model = "constant";
    } else if (s->sky.kind == GR_SKY_ENVMAP) {
        sky_model = "envmap";
    }
    put(&b, "\n# sky: model analytic, constant (color) or envmap (an equirectangular\n"
            "# PFM or .hdr, relative to this file)\n");
    put(&b, "[sky]\n");
    put(&b, "model = %s\n", sky_model);
    put_vec(&b, "color", s->sky.color);
    put_real(&b, "turbidity", s->sky.turbidity);
    put_real(&b, "intensity", s->sky.intensity);
    put(&b, "envmap = \"%s\"\n", s->sky.envmap);

    put(&b, "\n# water: sigma_a, sigma_s in 1/m; depth in metres (floor at y = -depth)\n");
    put(&b, "[water]\n");
    put_real(&b, "ior", s->water.ior);
    put_vec(&b, "sigma_a", s->water.sigma_a);
    put_vec(&b, "sigma_s", s->water.sigma_s);
    put_real(&b, "g", s->water.g);
    put_real(&b, "depth", s->water.depth);
    put_vec(&b, "floor_albedo", s->water.floor_albedo);

    put(&b, "\n# waves: model flat (a still mirror), gerstner or spectrum; grid: vertices\n"
            "# per side; gerstner: direction(deg) wavelength(m) amplitude(m) steepness\n"
            "# phase(deg); ... ; wind m/s and degrees, fetch, patch, calm_box, calm_blend\n"
            "# in m (docs/scene.md)\n");
    put(&b, "[waves]\n");
    put(&b, "model = %s\n", (s->waves.model == GR_WAVES_GERSTNER)   ? "gerstner"
                             : (s->waves.model == GR_WAVES_SPECTRUM) ? "spectrum"
                                                                     : "flat");
    put(&b, "grid = %d\n", s->waves.grid);
    if (s->waves.n_gerstner <= 0) {
        put(&b, "gerstner = none\n");
    } else {
        int i = 0;
        put(&b, "gerstner =");
        for (i = 0; i < s->waves.n_gerstner && i < GR_GERSTNER_MAX; i++) {
            const gr_gerstner_wave *g = &s->waves.gerstner[i];
            char t[5][32];
            real_text(g->direction, t[0], sizeof t[0]);
            real_text(g->wavelength, t[1], sizeof t[1]);
            real_text(g->amplitude, t[2], sizeof t[2]);
            real_text(g->steepness, t[3], sizeof t[3]);
            real_text(g->phase, t[4], sizeof t[4]);
            put(&b, "%s %s %s %s %s %s", (i > 0) ? ";" : "", t[0], t[1], t[2], t[3], t[4]);
        }
        put(&b, "\n");
    }
    put(&b, "spectrum = %s\n",
        (s->waves.spectrum == GR_SPECTRUM_PHILLIPS) ? "phillips" : "jonswap");
    put_real(&b, "wind_speed", s->waves.wind_speed);
    put_real(&b, "wind_direction", s->waves.wind_direction);
    put_real(&b, "fetch", s->waves.fetch);
    put_real(&b, "patch", s->waves.patch);
    put(&b, "resolution = %d\n", s->waves.resolution);
    put_real(&b, "choppy", s->waves.choppy);
    put_real(&b, "calm", s->waves.calm);
    {
        char a[32], c[32], d[32], e[32];
        real_text(s->waves.calm_box[0], a, sizeof a);
        real_text(s->waves.calm_box[1], c, sizeof c);
        real_text(s->waves.calm_box[2], d, sizeof d);
        real_text(s->waves.calm_box[3], e, sizeof e);
        put(&b, "calm_box = %s %s %s %s\n", a, c, d, e);
    }
    put_real(&b, "calm_blend", s->waves.calm_blend);

    put(&b, "\n# cave: mesh builtin, none or an OBJ path (relative to this file)\n");
    put(&b, "[cave]\n");
    if (s->cave.builtin) {
        put(&b, "mesh = builtin\n");
    } else if (s->cave.none) {
        put(&b, "mesh = none\n");
    } else {
        put(&b, "mesh = \"%s\"\n", s->cave.obj);
    }
    put_vec(&b, "albedo", s->cave.albedo);
    put_vec(&b, "ambient", s->cave.ambient);

    put(&b, "\n# render: threads 0 = all cores; the precompute sizes N, K, M, L and steps\n");
    put(&b, "[render]\n");
    put(&b, "method = %s\n", (s->render.method == GR_METHOD_FIRST_LIGHT)
                                 ? "first_light"
                                 : ((s->render.method == GR_METHOD_REFERENCE) ? "reference" : "fast"));
    put(&b, "threads = %d\n", s->render.threads);
    put(&b, "seed = %lu\n", (unsigned long)s->render.seed);
    put(&b, "floor_grid = %d %d\n", s->render.floor_grid[0], s->render.floor_grid[1]);
    put(&b, "volume_grid = %d %d %d\n", s->render.volume_grid[0], s->render.volume_grid[1],
        s->render.volume_grid[2]);
    put(&b, "ms_grid = %d %d %d\n", s->render.ms_grid[0], s->render.ms_grid[1],
        s->render.ms_grid[2]);
    put(&b, "ms_orders = %d\n", s->render.ms_orders);
    put(&b, "ms_steps = %d\n", s->render.ms_steps);
    put(&b, "rays = %d\n", s->render.rays);
    put(&b, "sh_bands = %d\n", s->render.sh_bands);
    put(&b, "steps = %d\n", s->render.steps);
    put(&b, "spp = %d\n", s->render.spp);
    put(&b, "samples = %d\n", s->render.samples);
    if (s->render.extent_auto) {
        put(&b, "extent = auto\n");
    } else {
        char a[32], c[32], d[32], e[32];
        real_text(s->render.extent[0], a, sizeof a);
        real_text(s->render.extent[1], c, sizeof c);
        real_text(s->render.extent[2], d, sizeof d);
        real_text(s->render.extent[3], e, sizeof e);
        put(&b, "extent = %s %s %s %s\n", a, c, d, e);
    }
    put(&b, "interface = %s\n", s->render.paper_interface ? "paper" : "physical");
    put(&b, "occlusion = %s\n", s->render.above_water_only ? "above_water" : "full");
    put(&b, "occluded_reflection = %s\n", s->render.black_reflection ? "black" : "rock");
    put(&b, "sun_visibility = %s\n",
        s->render.sun_grid ? "grid" : (s->render.sun_map ? "map" : "traced"));
    put(&b, "scatter_sky = %s\n", s->render.scatter_triple ? "triple" : "table");
    put(&b, "scattering = %s\n", s->render.multiple ? "multiple" : "single");
    put(&b, "interpolation = %s\n", s->render.linear_reads ? "linear" : "walls");
    {
        char t[32];
        real_text(s->render.transmission_tol, t, sizeof t);
        put(&b, "transmission_tol = %s\n", t);
    }
    return b.len;
}

gr_status gr_scene_resolve_path(const gr_scene *s, const char *path, char *out, size_t cap,
                                gr_error *err)
{
    const char *base = "";
    size_t bl = 0, pl = 0;
    if (s == NULL || path == NULL || out == NULL) {
        return fail(err, GR_EINVAL, "gr_scene_resolve_path: no scene, path or output");
    }
    if (cap > 0) {
        out[0] = '\0';
    }
    if (path[0] == '\0') {
        return fail(err, GR_EINVAL, "empty path");
    }
    if (path[0] != '/') {
        base = s->base_dir;
    }
    bl = strlen(base);
    pl = strlen(path);
    if (bl + pl + 1 > cap) {
        return fail(err, GR_ERANGE, "%s%s: path longer than %zu bytes", base, path,
                    (cap > 0) ? cap - 1 : (size_t)0);
    }
    memcpy(out, base, bl);
    memcpy(out + bl, path, pl + 1);
    return GR_OK;
}
