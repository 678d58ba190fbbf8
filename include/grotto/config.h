/*
 * grotto/config.h - build switches, each 0 or 1.
 *
 * Every switch has an #ifndef default here and is tested only with #if, and
 * the build uses -Wundef, so a misspelt switch fails the build instead of
 * silently taking a default. The Makefile passes them as -D flags.
 */
#ifndef GROTTO_CONFIG_H
#define GROTTO_CONFIG_H

/* GR_FIXED: 1 is the fixed-point build (for targets without an FPU): frames
 * are rendered by the integer per-frame path of grotto/fixed.h (the CLI's
 * --arithmetic defaults to fixed; demos/board.c renders through it). The
 * set-up and the precompute stay in float, which a board may do once or
 * take precomputed from a host (docs/fixed.md). */
#ifndef GR_FIXED
#define GR_FIXED 0
#endif

/* GR_OPENMP: 1 parallelises the per-row loops with OpenMP. Output is
 * bit-identical with 0: rows are independent and no reduction depends on the
 * thread count. */
#ifndef GR_OPENMP
#define GR_OPENMP 0
#endif

/* GR_HW_SQRT: 1 uses the compiler's sqrt builtin, which is the correctly
 * rounded IEEE 754 operation (one instruction on x86-64, AArch64, ARMv7 with
 * VFP, RISC-V with F/D). 0 uses a portable bit-by-bit software square root
 * that gives the same correctly rounded result; use it where the builtin
 * would become a call into libm (soft-float targets). */
#ifndef GR_HW_SQRT
#define GR_HW_SQRT 1
#endif

/* GR_DEBUG: 1 turns GR_ASSERT on. */
#ifndef GR_DEBUG
#define GR_DEBUG 0
#endif

#if (GR_FIXED != 0 && GR_FIXED != 1) || (GR_OPENMP != 0 && GR_OPENMP != 1) \
    || (GR_HW_SQRT != 0 && GR_HW_SQRT != 1) || (GR_DEBUG != 0 && GR_DEBUG != 1)
#error "grotto: every GR_ switch must be 0 or 1"
#endif

/* Bit-identical output across compilers and architectures needs every
 * float operation rounded to float. Where the compiler evaluates float in
 * wider precision (FLT_EVAL_METHOD 1 or 2: i686 with x87, s390x under
 * -std=c99) 10 of 12 golden images came out different, silently; so such a
 * build is refused (tests/check_float_eval.sh). */
#include <float.h>
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "grotto: this compiler evaluates float in wider precision (FLT_EVAL_METHOD != 0), so results would differ from every other build; make it round to float (i686: -msse2 -mfpmath=sse)"
#endif

/* -ffast-math (or -Ofast) lets the compiler reassociate sums, drop NaN and
 * infinity checks and use approximate reciprocals: other bits on every
 * compiler, and the robustness checks (non-finite inputs) gone. Refused;
 * -ffp-contract=off, which the Makefile always passes last, already
 * overrides a -ffp-contract=fast in CFLAGS. */
#if defined(__FAST_MATH__)
#error "grotto: built with -ffast-math (or -Ofast), which reorders float arithmetic: results would differ from every other build; leave it out"
#endif

#endif /* GROTTO_CONFIG_H */
