#!/bin/sh
# The per-frame path of the fixed-point build (src/fixed/ but prepare.c,
# docs/fixed.md) must hold no floating point: built for Cortex-M0+ (no FPU,
# soft float), its objects may call nothing but each other, the memory
# functions and libgcc's integer helpers (64-bit multiply, shifts and
# division, which the M0+ lacks), and their disassembly must hold no FPU
# instruction. The check is shown to fail on prepare.c, which uses float.
# Needs arm-none-eabi-gcc (apt-get install gcc-arm-none-eabi); skips
# without it.
set -u
CC=arm-none-eabi-gcc
if ! command -v $CC >/dev/null 2>&1; then
    echo "check-fixed-nofloat: skipped: no arm-none-eabi-gcc (apt-get install gcc-arm-none-eabi)"
    exit 0
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
FLAGS="-std=c99 -O2 -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft -ffreestanding -ffp-contract=off -Wall -Wextra -Wpedantic -Werror -Iinclude"
PATH_OBJS=
for src in src/fixed/*.c; do
    f=$(basename "$src" .c)
    if ! $CC $FLAGS -c "$src" -o "$T/$f.o" 2>"$T/$f.err"; then
        echo "check-fixed-nofloat: FAIL: $src does not build for Cortex-M0+: $(head -c 300 "$T/$f.err")"
        exit 1
    fi
    [ "$f" = prepare ] || PATH_OBJS="$PATH_OBJS $T/$f.o"
done
ALLOWED='^(gr__fx_[a-z0-9_]+|memset|memcpy|__aeabi_(lmul|llsl|llsr|lasr|ldivmod|uldivmod|idiv|uidiv|idivmod|uidivmod|memset[48]?|memcpy[48]?|memclr[48]?)|__(clz|ctz)[sd]i2)$'
# names the objects call that are not allowed
bad() {
    arm-none-eabi-nm -u "$@" | awk '{print $2}' | sort -u | grep -Ev "$ALLOWED"
}
# FPU instructions (VFP: v-prefixed data and transfer ops on s/d registers)
fpu() {
    arm-none-eabi-objdump -d "$@" | grep -E '\s(vadd|vsub|vmul|vdiv|vmla|vmls|vneg|vabs|vsqrt|vcvt|vcmp|vmov|vldr|vstr|vpush|vpop|vldm|vstm)' | head -3
}
b=$(bad $PATH_OBJS)
if [ -n "$b" ]; then
    echo "check-fixed-nofloat: FAIL: the per-frame path calls outside integer arithmetic:" $b
    exit 1
fi
v=$(fpu $PATH_OBJS)
if [ -n "$v" ]; then
    echo "check-fixed-nofloat: FAIL: FPU instructions in the per-frame path: $v"
    exit 1
fi
# the control: prepare.c converts floats, so the same check must see it
if ! bad "$T/prepare.o" | grep -q '__aeabi_f'; then
    echo "check-fixed-nofloat: FAIL: the check did not see prepare.c's soft float (is it checking anything?)"
    exit 1
fi
calls=$(arm-none-eabi-nm -u $PATH_OBJS | awk '{print $2}' | grep '^__aeabi' | sort -u | tr '\n' ' ')
echo "check-fixed-nofloat: src/fixed/ (the per-frame path:$(echo " $PATH_OBJS" | sed "s| $T/| |g")) built for Cortex-M0+ holds no float: no soft-float helper, no FPU instruction (libgcc's integer helpers only: $calls; prepare.c's float is seen by the same check)"
