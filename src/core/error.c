/*
 * error.c - status names and the core's tiny message formatter.
 *
 * The core has no stdio, so gr_error_set formats by hand: only the
 * conversions messages need (%s %d %u %ld %lu %zu %x %c %%), no widths.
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

static void put_unsigned(out *o, unsigned long long v, unsigned base)
{
    char tmp[32];
    int n = 0;
    do {
        unsigned d = (unsigned)(v % base);
        tmp[n++] = (char)((d < 10) ? ('0' + d) : ('a' + d - 10));
        v /= base;
    } while (v != 0 && n < 32);
    while (n > 0) {
        put_char(o, tmp[--n]);
    }
}

static void put_signed(out *o, long long v)
{
    if (v < 0) {
        put_char(o, '-');
        put_unsigned(o, (unsigned long long)(-(v + 1)) + 1u, 10);
    } else {
        put_unsigned(o, (unsigned long long)v, 10);
    }
}

gr_status gr_error_set(gr_error *err, gr_status code, const char *fmt, ...)
{
    va_list ap;
    out o;
    if (err == NULL) {
        return code;
    }
    err->code = code;
    o.buf = err->msg;
    o.cap = sizeof err->msg;
    o.len = 0;
    va_start(ap, fmt);
    while (*fmt != '\0') {
        char c = *fmt++;
        if (c != '%') {
            put_char(&o, c);
            continue;
        }
        c = *fmt++;
        if (c == 's') {
            put_str(&o, va_arg(ap, const char *));
        } else if (c == 'd') {
            put_signed(&o, va_arg(ap, int));
        } else if (c == 'u') {
            put_unsigned(&o, va_arg(ap, unsigned), 10);
        } else if (c == 'x') {
            put_unsigned(&o, va_arg(ap, unsigned), 16);
        } else if (c == 'c') {
            put_char(&o, (char)va_arg(ap, int));
        } else if (c == 'l' && *fmt == 'd') {
            fmt++;
            put_signed(&o, va_arg(ap, long));
        } else if (c == 'l' && *fmt == 'u') {
            fmt++;
            put_unsigned(&o, va_arg(ap, unsigned long), 10);
        } else if (c == 'z' && *fmt == 'u') {
            fmt++;
            put_unsigned(&o, va_arg(ap, size_t), 10);
        } else if (c == '%') {
            put_char(&o, '%');
        } else {
            /* An unknown conversion is printed as written; never reached
             * by grotto's own messages. */
            put_char(&o, '%');
            if (c == '\0') {
                break;
            }
            put_char(&o, c);
        }
    }
    va_end(ap);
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
