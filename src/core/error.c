/*
 * error.c - status names and the core's tiny message formatter.
 *
 * The core has no stdio, so gr_error_set formats by hand: only the
 * conversions messages need: %s %c %% and d u x with the length l, ll
 * or z (u and x only) and a zero-padded width (%08x, %016llx); no other
 * flags, widths or precision.
 * Output is always NUL-terminated and silently truncated to fit.
 */
#include "grotto/core.h"
#include <stdarg.h>

const char *gr_status_name(gr_status s)
{
    switch (s) {
    case GR_OK: return "ok";
    case GR_EINVAL: return "invalid input";
    case GR_ENOMEM: return "out of memory";
    case GR_EIO: return "input/output error";
    case GR_EFORMAT: return "malformed file";
    case GR_ERANGE: return "out of range";
    }
    return "unknown status";
}

typedef struct out {
    char *buf;
    size_t cap, len;
} out;

static void put_char(out *o, char c)
{
    if (o->len + 1 < o->cap) {
        o->buf[o->len++] = c;
    }
}

static void put_str(out *o, const char *s)
{
    if (s == NULL) {
        s = "(null)";
    }
    while (*s != '\0') {
        put_char(o, *s++);
    }
}

/* v in base, at least width digits (zero-padded). */
static void put_unsigned(out *o, unsigned long long v, unsigned base, int width)
{
    char tmp[32];
    int n = 0;
    do {
        unsigned d = (unsigned)(v % base);
        tmp[n++] = (char)((d < 10) ? ('0' + d) : ('a' + d - 10));
        v /= base;
    } while (v != 0 && n < 32);
    while (n < width && n < 32) {
        tmp[n++] = '0';
    }
    while (n > 0) {
        put_char(o, tmp[--n]);
    }
}

static void put_signed(out *o, long long v, int width)
{
    if (v < 0) {
        put_char(o, '-');
        put_unsigned(o, (unsigned long long)(-(v + 1)) + 1u, 10, width);
    } else {
        put_unsigned(o, (unsigned long long)v, 10, width);
    }
}

/* A conversion's length modifier: none, l, ll or z. */
enum { LEN_INT, LEN_LONG, LEN_LLONG, LEN_SIZE };

gr_status gr_error_set(gr_error *err, gr_status code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    (void)gr_error_vset(err, code, fmt, ap);
    va_end(ap);
    return code;
}

gr_status gr_error_vset(gr_error *err, gr_status code, const char *fmt, va_list ap)
{
    out o;
    if (err == NULL) {
        return code;
    }
    err->code = code;
    o.buf = err->msg;
    o.cap = sizeof err->msg;
    o.len = 0;
    while (*fmt != '\0') {
        const char *spec = fmt;
        char c = *fmt++;
        int width = 0, len = LEN_INT;
        if (c != '%') {
            put_char(&o, c);
            continue;
        }
        /* Only the zero flag with a width (%08x), as the PRIx32/PRIx64
         * forms of the cache's messages need. */
        if (*fmt == '0') {
            fmt++;
            while (*fmt >= '0' && *fmt <= '9' && width < 30) {
                width = (width * 10) + (*fmt++ - '0');
            }
        }
        if (fmt[0] == 'l' && fmt[1] == 'l') {
            len = LEN_LLONG;
            fmt += 2;
        } else if (fmt[0] == 'l') {
            len = LEN_LONG;
            fmt++;
        } else if (fmt[0] == 'z') {
            len = LEN_SIZE;
            fmt++;
        }
        c = *fmt++;
        if (c == 's' && len == LEN_INT) {
            put_str(&o, va_arg(ap, const char *));
        } else if (c == 'c' && len == LEN_INT) {
            put_char(&o, (char)va_arg(ap, int));
        } else if (c == '%' && len == LEN_INT) {
            put_char(&o, '%');
        } else if (c == 'd' && len != LEN_SIZE) {
            long long v = (len == LEN_INT) ? (long long)va_arg(ap, int)
                          : (len == LEN_LONG) ? (long long)va_arg(ap, long)
                                              : va_arg(ap, long long);
            put_signed(&o, v, width);
        } else if (c == 'u' || c == 'x') {
            unsigned long long v = (len == LEN_INT) ? (unsigned long long)va_arg(ap, unsigned)
                                   : (len == LEN_LONG) ? (unsigned long long)va_arg(ap, unsigned long)
                                   : (len == LEN_SIZE) ? (unsigned long long)va_arg(ap, size_t)
                                                       : va_arg(ap, unsigned long long);
            put_unsigned(&o, v, (c == 'u') ? 10u : 16u, width);
        } else {
            /* An unknown conversion is printed as written; never reached
             * by grotto's own messages. */
            while (spec < fmt && *spec != '\0') {
                put_char(&o, *spec++);
            }
            if (c == '\0') {
                break;
            }
        }
    }
    o.buf[o.len] = '\0';
    return code;
}

void gr_error_clear(gr_error *err)
{
    if (err != NULL) {
        err->code = GR_OK;
        err->msg[0] = '\0';
    }
}
