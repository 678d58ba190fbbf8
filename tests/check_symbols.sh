#!/bin/sh
# The library must not need libm, and only io/ may use stdio: lists the
# undefined symbols of libgrotto.a and fails on any that libm defines, and
# on any stdio/stdlib call from an object outside io/.
set -eu
BUILD=${BUILD:-build}
LIB=$BUILD/libgrotto.a
NM=${NM:-nm}
fail=0

# Every function libm exports that the C library itself does not (glibc
# keeps a few, like frexp, in both; those are not libm dependencies).
libm=$(ls /lib/*/libm.so.6 /usr/lib/*/libm.so.6 2>/dev/null | head -n 1 || true)
libc=$(ls /lib/*/libc.so.6 /usr/lib/*/libc.so.6 2>/dev/null | head -n 1 || true)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
$NM -u "$LIB" | awk '{print $NF}' | sed 's/@.*//' | sort -u > "$tmp/undef"
if [ -n "$libm" ]; then
    $NM -D --defined-only "$libm" | awk '{print $NF}' | sed 's/@.*//' | sort -u > "$tmp/m"
    $NM -D --defined-only "$libc" | awk '{print $NF}' | sed 's/@.*//' | sort -u > "$tmp/c"
    comm -23 "$tmp/m" "$tmp/c" > "$tmp/monly"
else
    printf '%s\n' sin cos tan exp log pow sqrt atan2 asin acos atan sinf cosf tanf expf \
        logf powf sqrtf atan2f asinf acosf atanf floor floorf ceil ceilf fabs fabsf \
        fmod ldexp frexp | sort -u > "$tmp/monly"
fi
bad=$(comm -12 "$tmp/undef" "$tmp/monly" | tr '\n' ' ')
if [ -n "$bad" ]; then
    echo "check-symbols: FAIL: libgrotto.a needs libm: $bad"
    fail=1
fi
# Outside io/ only memory and string functions (and the OpenMP runtime).
for o in $(find "$BUILD/obj/src" -name '*.o' ! -path '*/src/io/*' ! -path '*/src/cli/*'); do
    u=$($NM -u "$o" | awk '{print $NF}' | grep -v -E '^(gr_.*|memcpy|memset|memmove|memcmp|GOMP_.*|omp_.*|_GLOBAL_OFFSET_TABLE_|__stack_chk_fail)$' || true)
    if [ -n "$u" ]; then
        echo "check-symbols: FAIL: $o uses outside functions: $(echo $u)"
        fail=1
    fi
done
[ $fail -eq 0 ] && echo "check-symbols: libgrotto.a needs no libm; core objects call only memory functions"
exit $fail
