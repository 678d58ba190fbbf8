#!/bin/sh
# The build refuses a compiler that evaluates float in wider precision
# (include/grotto/config.h): such a build would silently give other
# results than every other one. Checked by compiling the public header as
# if FLT_EVAL_METHOD were 2 (the x87's), and 0. Also -ffast-math must stop
# with its own message, and FIXED=1 (the fixed-point build) must compile.
set -u
CC=${CC:-cc}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
printf '#include "grotto/core.h"\nint main(void) { return 0; }\n' >"$T/a.c"
fail=0
if ! $CC -std=c99 -Iinclude -c "$T/a.c" -o "$T/a.o" 2>"$T/err0"; then
    echo "check-float-eval: FAIL: the header does not compile as it is: $(head -c 300 "$T/err0")"
    fail=1
fi
if $CC -std=c99 -Iinclude -U__FLT_EVAL_METHOD__ -D__FLT_EVAL_METHOD__=2 -c "$T/a.c" -o "$T/b.o" \
    2>"$T/err2"; then
    echo "check-float-eval: FAIL: a build with FLT_EVAL_METHOD 2 was not refused"
    fail=1
elif ! grep -q 'wider precision (FLT_EVAL_METHOD' "$T/err2"; then
    echo "check-float-eval: FAIL: the refusal does not say why: $(head -c 300 "$T/err2")"
    fail=1
fi
if ! $CC -std=c99 -Iinclude -DGR_FIXED=1 -c "$T/a.c" -o "$T/c.o" 2>"$T/errf"; then
    echo "check-float-eval: FAIL: GR_FIXED=1 does not compile: $(head -c 300 "$T/errf")"
    fail=1
fi
if $CC -std=c99 -Iinclude -ffast-math -c "$T/a.c" -o "$T/d.o" 2>"$T/errm"; then
    echo "check-float-eval: FAIL: a build with -ffast-math was not refused"
    fail=1
elif ! grep -q 'built with -ffast-math' "$T/errm"; then
    echo "check-float-eval: FAIL: the -ffast-math refusal does not say why: $(head -c 300 "$T/errm")"
    fail=1
fi
[ $fail -eq 0 ] && echo "check-float-eval: wider float evaluation and -ffast-math are refused with their reasons; FIXED=1 compiles"
exit $fail
