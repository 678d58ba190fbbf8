# grotto - one GNU Makefile.
#
#   make                 build/grotto (the CLI) and build/libgrotto.a
#   make render          install what is missing, build, render grotto.png
#   make check           install what is missing, then `make test` with gcc,
#                        with clang, and without OpenMP (gcc -O3); the
#                        -O0 build, the cross builds and the board
#   make test            build and run every test (unit, golden, CLI, install)
#   make golden          regenerate tests/golden/ (say why in the commit)
#   make install PREFIX=/usr/local DESTDIR=
#   make clean
#
# Settings (override on the command line):
#   CC=cc                 any C99 compiler; gcc and clang are tested
#   CROSS_COMPILE=        a prefix such as aarch64-linux-gnu-
#   TOOLCHAIN=            a file in toolchains/ (sets CROSS_COMPILE, RUN, flags)
#   OPENMP=1|0            default 1 when the compiler accepts -fopenmp
#   HW_SQRT=1|0           0 for soft-float targets (see include/grotto/config.h)
#   DEBUG=1|0             -O0 -g and GR_ASSERT
#   FIXED=0|1             1: the fixed-point build: frames by the integer
#                         per-frame path (grotto/fixed.h, docs/fixed.md)
#   PNG=1|0               default 1 when <stb/stb_image_write.h> is present
#   EMBREE=1|0            default 1 when <embree3/rtcore.h> and -lembree3 are
#                         present (the benchmark's anchor only, bench/)
#   OSMESA=1|0            default 1 when <GL/osmesa.h> and -lOSMesa are present
#   FFTW=1|0              default 1 when <fftw3.h> and -lfftw3f are present
#                         (both anchors of `grotto bench raster` only, bench/)
#   BUILD=build           where every object and binary goes
#   CLI_ONCE=1            `make test` without the slow end-to-end scripts
#                         (kill, bad inputs, out of memory, convergence),
#                         which test the
#                         program, not the compiler: `make check` runs them
#                         once, in its gcc pass
#   RASTER_SSE=0          the rasterizer without its SSE2 path (x86-64); make
#                         check's OPENMP=0 pass uses it, so the plain C path
#                         is tested on x86-64 too (aarch64 always runs it)
#   SIMD=0|1              1: the BVH with SSE/AVX intrinsics (x86-64 with AVX2;
#                         src/geom/bvh_simd.h), same results; default 0.
#                         `make check` also runs test_bvh with SIMD=1 on x86-64;
#                         every test: make test SIMD=1 BUILD=build/simd

ifneq ($(TOOLCHAIN),)
include toolchains/$(TOOLCHAIN).mk
endif

ifneq ($(CROSS_COMPILE),)
CC := $(CROSS_COMPILE)gcc
AR := $(CROSS_COMPILE)ar
endif
AR ?= ar
NM ?= $(if $(CROSS_COMPILE),$(CROSS_COMPILE)nm,nm)
BUILD ?= build
V ?= 0
ifeq ($(V),1)
Q :=
else
Q := @
endif
PREFIX ?= /usr/local
DESTDIR ?=
RUN ?=
PKG_CONFIG ?= pkg-config
HW_SQRT ?= 1
DEBUG ?= 0
FIXED ?= 0

# Probes: does the compiler take -fopenmp; is stb_image_write installed.
OPENMP_PROBE := $(shell printf 'int main(void){return 0;}\n' | $(CC) -fopenmp -x c - -o /dev/null 2>/dev/null && echo 1 || echo 0)
OPENMP ?= $(OPENMP_PROBE)
HASH := \#
PNG_PROBE := $(shell printf '$(HASH)include <stb/stb_image_write.h>\nint main(void){return 0;}\n' | $(CC) -x c - -fsyntax-only 2>/dev/null && echo 1 || echo 0)
PNG ?= $(PNG_PROBE)
# Embree 3 is a benchmark anchor only (`grotto bench bvh`, bench/): when its
# header is found the CLI links bench/embree_anchor.c against -lembree3;
# otherwise that file is a stub saying it is not installed. The library never
# depends on it.
EMBREE_PROBE := $(shell printf '$(HASH)include <embree3/rtcore.h>\nint main(void){return 0;}\n' | $(CC) -x c - -o /dev/null -lembree3 2>/dev/null && echo 1 || echo 0)
EMBREE ?= $(EMBREE_PROBE)
ifeq ($(EMBREE),1)
EMBREE_LIBS := -lembree3
endif
# Mesa's llvmpipe (through OSMesa) and FFTW 3 are the anchors of `grotto
# bench raster` (bench/osmesa_anchor.c, bench/fftw_anchor.c), the same way:
# linked into the CLI when <GL/osmesa.h> + -lOSMesa and <fftw3.h> +
# -lfftw3f are found, stubs otherwise. They may pull in libm through their
# own libraries; the library and the anchor-less CLI still need no -lm.
OSMESA_PROBE := $(shell printf '$(HASH)include <GL/osmesa.h>\nint main(void){return OSMesaGetCurrentContext() != 0;}\n' | $(CC) -x c - -o /dev/null -lOSMesa 2>/dev/null && echo 1 || echo 0)
OSMESA ?= $(OSMESA_PROBE)
ifeq ($(OSMESA),1)
OSMESA_LIBS := -lOSMesa
endif
FFTW_PROBE := $(shell printf '$(HASH)include <fftw3.h>\nint main(void){fftwf_cleanup(); return 0;}\n' | $(CC) -x c - -o /dev/null -lfftw3f 2>/dev/null && echo 1 || echo 0)
FFTW ?= $(FFTW_PROBE)
ifeq ($(FFTW),1)
FFTW_LIBS := -lfftw3f
endif

WARN := -std=c99 -Wall -Wextra -Wpedantic -Werror -Wshadow -Wundef \
        -Wdouble-promotion -Wmissing-prototypes -Wstrict-prototypes \
        -Wold-style-definition
ifeq ($(DEBUG),1)
OPT := -O0 -g
else
OPT := -O2
endif
# -ffp-contract=off: no fused multiply-add, so results are bit-identical
# across compilers and architectures. -fno-math-errno lets the sqrt builtin
# be the bare IEEE instruction instead of a call into libm.
CFLAGS ?= $(OPT)
ALL_CFLAGS := $(WARN) $(CFLAGS) $(ARCH_CFLAGS) -ffp-contract=off -fno-math-errno \
              -Iinclude -DGR_OPENMP=$(OPENMP) -DGR_HW_SQRT=$(HW_SQRT) -DGR_DEBUG=$(DEBUG) \
              -DGR_FIXED=$(FIXED) -MMD -MP
ifeq ($(OPENMP),1)
OMP_FLAGS := -fopenmp
endif
# SIMD=1: the BVH's SIMD traversal (no -mfma: results stay bit-identical).
# With the default optimisation (no CFLAGS given, no DEBUG=1) its bvh.c is
# compiled at -O3: gcc's -O3 code for the SIMD loops is 1.02-1.06x its -O2
# code on both caves, while the portable loops at -O3 run at 0.88x
# (docs/bench.md). The same IEEE operations either way (no fast-math, no
# contraction), so the same results; the tests run this build.
SIMD ?= 0
ifeq ($(SIMD),1)
ALL_CFLAGS += -DGR_SIMD=1 -mavx2
ifeq ($(CFLAGS)$(DEBUG),-O20)
$(BUILD)/obj/src/geom/bvh.o: ALL_CFLAGS += -O3
endif
endif
# RASTER_SSE=0: the rasterizer's plain C path on x86-64 too (its SSE2 path
# is on by default where the compiler targets SSE2; same bits either way).
ifeq ($(RASTER_SSE),0)
ALL_CFLAGS += -DGR_RASTER_SSE=0
endif
LDFLAGS ?=

# Library: every src/<module>/*.c except the CLI. The pure-computation
# modules are compiled freestanding: only io/ may use the hosted C library.
IO_SRC   := $(wildcard src/io/*.c)
CORE_SRC := $(filter-out src/io/% src/cli/%,$(wildcard src/*/*.c))
CLI_SRC  := $(wildcard src/cli/*.c)
LIB_OBJ  := $(patsubst %.c,$(BUILD)/obj/%.o,$(CORE_SRC) $(IO_SRC))
CLI_OBJ  := $(patsubst %.c,$(BUILD)/obj/%.o,$(CLI_SRC))
BENCH_SRC := $(wildcard bench/*.c)
BENCH_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,$(BENCH_SRC))
LIB      := $(BUILD)/libgrotto.a
CLI      := $(BUILD)/grotto

# Tests: tests/<module>/test_<file>.c, each its own cmocka program, linked
# with the support code in tests/support/ (tests may use libm).
TEST_SRC := $(wildcard tests/*/test_*.c)
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
SUPPORT_SRC := $(wildcard tests/support/*.c)
SUPPORT_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,$(SUPPORT_SRC))

.PHONY: all test golden install uninstall clean check-install tests render check deps core cross-check
all: $(LIB) $(CLI)

# Objects depend on the flags they were built with, so switching CC, PNG or
# OPENMP rebuilds them.
FLAGS_STAMP := $(BUILD)/.flags
FLAGS_NOW := $(CC) $(ALL_CFLAGS) $(OMP_FLAGS) PNG=$(PNG) EMBREE=$(EMBREE) OSMESA=$(OSMESA) FFTW=$(FFTW)
$(shell mkdir -p $(BUILD) && (printf '%s\n' '$(FLAGS_NOW)' | cmp -s - $(FLAGS_STAMP) || printf '%s\n' '$(FLAGS_NOW)' > $(FLAGS_STAMP)))
$(LIB_OBJ) $(CLI_OBJ) $(BENCH_OBJ) $(SUPPORT_OBJ): $(FLAGS_STAMP)

# The freestanding part alone (no io/), for bare-metal targets.
core: $(BUILD)/libgrotto-core.a
$(BUILD)/libgrotto-core.a: $(patsubst %.c,$(BUILD)/obj/%.o,$(CORE_SRC))
	@rm -f $@
	@$(if $(Q),echo "  AR      $@")
	$(Q)$(AR) rcs $@ $^

deps:
	@CC=$(CC) sh tools/deps.sh build

# The README's first command: the built-in scene to grotto.png.
render: deps
	@$(MAKE) --no-print-directory all
	./$(CLI) render -o grotto.png

# The README's second command (and CI's): every test, three ways.
# Every build below compiles JOBS files at a time (make check is run as
# it is, without -j).
check:
	@CC=$(CC) sh tools/deps.sh test
	@$(MAKE) --no-print-directory -j$(JOBS) test
	@$(MAKE) --no-print-directory -j$(JOBS) test CC=clang BUILD=$(BUILD)/clang CLI_ONCE=1
	@$(MAKE) --no-print-directory -j$(JOBS) test OPENMP=0 RASTER_SSE=0 CFLAGS=-O3 BUILD=$(BUILD)/serial CLI_ONCE=1
	@$(MAKE) --no-print-directory -j$(JOBS) all DEBUG=1 BUILD=$(BUILD)/debug
	@echo "check: the DEBUG=1 (-O0) build links"
	@if command -v arm-none-eabi-gcc >/dev/null 2>&1; then \
	  $(MAKE) --no-print-directory -j$(JOBS) core $(BUILD)/m4/libgrotto.a TOOLCHAIN=arm-none-eabi \
	    BUILD=$(BUILD)/m4 && \
	  echo "check: the freestanding core and the whole library build for Cortex-M4F (arm-none-eabi)"; \
	else echo "check: skipped the Cortex-M4F core build: no arm-none-eabi-gcc (apt-get install gcc-arm-none-eabi)"; fi
	@$(MAKE) --no-print-directory board-m4
	@$(MAKE) --no-print-directory board-m0plus
	@$(MAKE) --no-print-directory -j$(JOBS) cross-check TOOLCHAIN=aarch64-linux-gnu BUILD=$(BUILD)/aarch64 CROSS_UNITS=0
	@$(MAKE) --no-print-directory -j$(JOBS) cross-check TOOLCHAIN=arm-linux-gnueabihf BUILD=$(BUILD)/armhf CROSS_UNITS=0 \
	    GOLDEN_SKIP='[a-z-]*glow|fixed/calm-grotto'
	@$(MAKE) --no-print-directory -j$(JOBS) cross-check TOOLCHAIN=riscv64-linux-gnu BUILD=$(BUILD)/riscv64 CROSS_UNITS=0 \
	    GOLDEN_SKIP='[a-z-]*glow|fixed/calm-grotto'
	@if $(CC) -dumpmachine | grep -q '^x86_64'; then \
	  $(MAKE) --no-print-directory $(BUILD)/simd/tests/geom/test_bvh SIMD=1 BUILD=$(BUILD)/simd && \
	  ./$(BUILD)/simd/tests/geom/test_bvh; fi
	@echo "check: every test passed with gcc, clang, without OpenMP and SSE; the goldens on aarch64, armhf and riscv64 (the glow's two and fixed/calm-grotto on aarch64 only); the board on Cortex-M4F and M0+"

# The CLI built for TOOLCHAIN renders the golden scenes, float and fixed
# point (under qemu), to the same bytes as the host, demos/board.c runs
# there in float and in fixed point, and, with CROSS_UNITS=1 (the default),
# the cmocka unit tests run there too when the target's libcmocka is at
# CMOCKA_ROOT: Debian's multiarch packages unpacked, not installed, by
# tools/deps.sh cross-units (installed, they bring a multiarch libc that the
# cross toolchains' loaders pick up through ld.so.cache, and every qemu run
# hangs: docs/embedded.md). Debian 12 has none for riscv64, which says so
# and skips them. make check runs the cross-checks with CROSS_UNITS=0: the
# unit tests under qemu take minutes an architecture, over CI's budget.
CROSS_UNITS ?= 1
CROSS_TRIPLE := $(patsubst %-,%,$(CROSS_COMPILE))
CMOCKA_ROOT ?= /usr/local/lib/grotto-cmocka/$(CROSS_TRIPLE)
ifneq ($(CROSS_COMPILE),)
ifneq ($(wildcard $(CMOCKA_ROOT)/usr/include/cmocka.h),)
CMOCKA_CFLAGS := -I$(CMOCKA_ROOT)/usr/include
CMOCKA_LIBS := -L$(CMOCKA_ROOT)/usr/lib/$(CROSS_TRIPLE)
CMOCKA_RUN := -E LD_LIBRARY_PATH=$(CMOCKA_ROOT)/usr/lib/$(CROSS_TRIPLE)
endif
endif
cross-check: $(CLI)
	@BUILD=$(BUILD) RUN="$(RUN)" GOLDEN_SKIP="$(GOLDEN_SKIP)" sh tests/golden_cli.sh
	@$(MAKE) --no-print-directory board-test
	@if [ "$(CROSS_UNITS)" != 1 ]; then echo "cross-check: the unit tests not run under qemu (CROSS_UNITS=0)"; \
	elif [ -z "$(CMOCKA_RUN)" ]; then \
	  echo "cross-check: skipped the unit tests: no libcmocka for $(CROSS_TRIPLE) at $(CMOCKA_ROOT) (sh tools/deps.sh cross-units; Debian 12 has none for riscv64)"; \
	else $(MAKE) --no-print-directory $(TEST_BIN) && \
	  for t in $(TEST_BIN); do $(RUN) $(CMOCKA_RUN) ./$$t >$(BUILD)/unit.log 2>&1 || \
	    { cat $(BUILD)/unit.log; echo "cross-check: FAIL: $$t under $(firstword $(RUN))"; exit 1; }; done && \
	  echo "cross-check: every unit test passed under $(firstword $(RUN))"; fi

$(BUILD)/obj/src/io/%.o: src/io/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) -DGR_PNG=$(PNG) -c $< -o $@

$(BUILD)/obj/src/cli/%.o: src/cli/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) $(OMP_FLAGS) -c $< -o $@

$(BUILD)/obj/bench/%.o: bench/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) $(OMP_FLAGS) -DGR_EMBREE=$(EMBREE) -DGR_OSMESA=$(OSMESA) \
	    -DGR_FFTW=$(FFTW) -c $< -o $@

$(BUILD)/obj/src/%.o: src/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) $(OMP_FLAGS) -ffreestanding -c $< -o $@

$(BUILD)/obj/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(ALL_CFLAGS) -Wno-missing-prototypes -Itests/support $(CMOCKA_CFLAGS) $(TEST_EXTRA_CFLAGS) -DGR_PNG=$(PNG) -c $< -o $@
# aarch64-linux-gnu-gcc 12.2 stops with an internal compiler error in its
# vectoriser (vect_transform_reduction) on this test's reduction loops
$(BUILD)/obj/tests/sh/test_basis.o: TEST_EXTRA_CFLAGS := -fno-tree-vectorize

$(LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	@rm -f $@
	@$(if $(Q),echo "  AR      $@")
	$(Q)$(AR) rcs $@ $^

# No -lm: the library and the CLI must link without libm (the anchors' own
# libraries may bring it in).
$(CLI): $(CLI_OBJ) $(BENCH_OBJ) $(LIB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(CFLAGS) $(ARCH_CFLAGS) $(LDFLAGS) $(OMP_FLAGS) $(CLI_OBJ) $(BENCH_OBJ) $(LIB) $(EMBREE_LIBS) \
	    $(OSMESA_LIBS) $(FFTW_LIBS) -o $@

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(SUPPORT_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(CFLAGS) $(ARCH_CFLAGS) $(LDFLAGS) $(OMP_FLAGS) $< $(SUPPORT_OBJ) $(LIB) $(CMOCKA_LIBS) -lcmocka -lm -o $@

tests: $(TEST_BIN) $(CLI)

# Every test: the cmocka programs (run from the repository root, so they
# find tests/golden/), then the shell checks. Stops at the first failure.
# The unit tests run JOBS at a time (each to its log, shown when it fails;
# none shares a file with another), then the scripts, one after another.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
test: tests
	@printf '%s\n' $(TEST_BIN) | xargs -P $(JOBS) -n 1 sh -c \
	  'if $(RUN) ./$$0 >$$0.log 2>&1; then echo "== $$0: $$(grep -c "^\[       OK \]" $$0.log) passed"; \
	   else cat $$0.log; echo "== $$0: FAIL"; exit 255; fi'
	@BUILD=$(BUILD) RUN="$(RUN)" sh tests/cli/run.sh
	@BUILD=$(BUILD) RUN="$(RUN)" sh tests/golden_cli.sh
	@if [ -z "$(CLI_ONCE)" ]; then BUILD=$(BUILD) RUN="$(RUN)" sh tests/kill.sh; fi
	@if [ -z "$(CLI_ONCE)" ]; then BUILD=$(BUILD) RUN="$(RUN)" sh tests/errors/run.sh; fi
	@if [ -z "$(CLI_ONCE)" ]; then BUILD=$(BUILD) RUN="$(RUN)" sh tests/oom.sh; fi
	@if [ -z "$(CLI_ONCE)" ]; then BUILD=$(BUILD) RUN="$(RUN)" sh tests/convergence.sh; fi
	@BUILD=$(BUILD) sh tests/check_symbols.sh
	@CC="$(CC)" sh tests/check_float_eval.sh
	@sh tests/check_fixed_nofloat.sh
	@$(MAKE) --no-print-directory board-test
	@$(MAKE) --no-print-directory check-install
	@echo "all tests passed"

golden: $(BUILD)/tests/shade/test_golden $(CLI)
	GR_GOLDEN_UPDATE=1 $(RUN) ./$(BUILD)/tests/shade/test_golden
	GR_GOLDEN_UPDATE=1 BUILD=$(BUILD) RUN="$(RUN)" sh tests/golden_cli.sh

# demos/board.c on the host: the fields precomputed by the CLI into a cache
# file, compiled into the binary (tools/bin2c.sh), the freestanding library
# only (no io/); its PPM must be the CLI's bytes, and board.o must call no
# allocator.
BOARD := $(BUILD)/board
.PHONY: board board-test
board: $(BOARD)/board
$(BOARD)/fields.cache $(BOARD)/cli.ppm: $(CLI) demos/board.ini
	@mkdir -p $(BOARD)
	$(Q)$(RUN) ./$(CLI) render demos/board.ini --threads 1 --quiet --cache $(BOARD)/fields.cache \
	    -o $(BOARD)/cli.ppm
# the host's fixed-point render of the board's scene (the bare-metal
# fixed-point board must give its bytes)
$(BOARD)/cli-fixed.ppm: $(CLI) demos/board.ini $(BOARD)/fields.cache
	$(Q)$(RUN) ./$(CLI) render demos/board.ini --threads 1 --quiet --cache $(BOARD)/fields.cache \
	    --arithmetic fixed -o $@
$(BOARD)/fields.c: $(BOARD)/fields.cache tools/bin2c.sh
	$(Q)sh tools/bin2c.sh $< board_fields >$@
$(BOARD)/board.o: demos/board.c $(FLAGS_STAMP) $(wildcard include/grotto/*.h)
	@mkdir -p $(BOARD)
	$(Q)$(CC) $(WARN) $(CFLAGS) $(ARCH_CFLAGS) -ffp-contract=off -Iinclude -DGR_FIXED=$(FIXED) -c $< -o $@
$(BOARD)/board-fixed.o: demos/board.c $(FLAGS_STAMP) $(wildcard include/grotto/*.h)
	@mkdir -p $(BOARD)
	$(Q)$(CC) $(WARN) $(CFLAGS) $(ARCH_CFLAGS) -ffp-contract=off -Iinclude -DGR_FIXED=1 -c $< -o $@
$(BOARD)/fields.o: $(BOARD)/fields.c
	$(Q)$(CC) -std=c99 $(CFLAGS) $(ARCH_CFLAGS) -c $< -o $@
$(BOARD)/board: $(BOARD)/board.o $(BOARD)/fields.o $(BUILD)/libgrotto-core.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(CFLAGS) $(ARCH_CFLAGS) $(LDFLAGS) $^ -o $@
$(BOARD)/board-fixed: $(BOARD)/board-fixed.o $(BOARD)/fields.o $(BUILD)/libgrotto-core.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(CFLAGS) $(ARCH_CFLAGS) $(LDFLAGS) $^ -o $@
board-test: $(BOARD)/board $(BOARD)/board-fixed $(BOARD)/cli.ppm $(BOARD)/cli-fixed.ppm
	@for o in board.o board-fixed.o; do if $(NM) -u $(BOARD)/$$o | grep -E ' (malloc|calloc|realloc|free|fopen|open)$$'; then \
	  echo "board-test: FAIL: $$o calls the allocator or opens files"; exit 1; fi; done
	@$(RUN) ./$(BOARD)/board >$(BOARD)/board.ppm
	@cmp $(BOARD)/board.ppm $(BOARD)/cli.ppm || { echo "board-test: FAIL: demos/board.c's image is not the CLI's ($(BOARD)/board.ppm, $(BOARD)/cli.ppm)"; exit 1; }
	@$(RUN) ./$(BOARD)/board-fixed >$(BOARD)/board-fixed.ppm
	@cmp $(BOARD)/board-fixed.ppm $(BOARD)/cli-fixed.ppm || { echo "board-test: FAIL: demos/board.c in fixed point is not the CLI's --arithmetic fixed ($(BOARD)/board-fixed.ppm, $(BOARD)/cli-fixed.ppm)"; exit 1; }
	@echo "board-test: demos/board.c rendered from its compiled-in fields, no heap: the CLI's bytes, in float and in fixed point"

# demos/board.c on bare metal under QEMU (make board-m4, board-m0plus): the
# core library and the board built with TOOLCHAIN=arm-none-eabi (Cortex-M4F,
# its single-precision FPU) or arm-none-eabi-m0plus (no FPU: soft float),
# linked with demos/mps2/ (start-up, memory map, semihosting), fed the
# host's fields, run on QEMU's MPS2 (mps2-an386: M4; mps2-an385: an M3
# running the M0+'s Thumb code); its PPM on stdout must be the host CLI's
# bytes. make size prints both ELFs' sizes. Skipped, saying what to
# install, without the cross compiler, newlib or qemu-system-arm.
BOARD_FIELDS ?= $(BOARD)/fields.c
.PHONY: board-m4 board-m0plus size
$(BOARD)/board.elf: demos/board.c demos/mps2/startup.c demos/mps2/mps2.ld $(BOARD_FIELDS) $(wildcard include/grotto/*.h) \
                    $(BUILD)/libgrotto-core.a
	@mkdir -p $(BOARD)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(WARN) $(CFLAGS) $(ARCH_CFLAGS) -ffp-contract=off -Iinclude -DBOARD_SEMIHOST=1 -DGR_FIXED=$(FIXED) \
	    -nostartfiles -T demos/mps2/mps2.ld -Wl,--gc-sections demos/board.c demos/mps2/startup.c \
	    $(BOARD_FIELDS) $(BUILD)/libgrotto-core.a -lc -lgcc -o $@
BARE_MISSING = $(shell command -v arm-none-eabi-gcc >/dev/null 2>&1 || echo gcc-arm-none-eabi; \
    printf '$(HASH)include <string.h>\n' | arm-none-eabi-gcc -x c -fsyntax-only - >/dev/null 2>&1 || \
    echo libnewlib-arm-none-eabi; command -v qemu-system-arm >/dev/null 2>&1 || echo qemu-system-arm)
define board_run
	@if [ -n "$(strip $(BARE_MISSING))" ]; then \
	  echo "$(1): skipped: missing $(strip $(BARE_MISSING)) (apt-get install $(strip $(BARE_MISSING)))"; \
	else \
	  $(MAKE) --no-print-directory -j$(JOBS) $(BUILD)/$(1)/board/board.elf TOOLCHAIN=$(2) BUILD=$(BUILD)/$(1) \
	      BOARD_FIELDS=$(CURDIR)/$(BOARD)/fields.c FIXED=$(4) || { echo "$(1): FAIL: the build"; exit 1; }; \
	  timeout 600 qemu-system-arm -M $(3) -nographic -monitor none -serial none \
	      -semihosting-config enable=on,target=native -kernel $(BUILD)/$(1)/board/board.elf \
	      >$(BUILD)/$(1)/board.ppm 2>$(BUILD)/$(1)/board.err; rc=$$?; \
	  if [ $$rc -ne 0 ]; then echo "$(1): FAIL: the board exited $$rc: $$(cat $(BUILD)/$(1)/board.err)"; exit 1; fi; \
	  cmp -s $(BUILD)/$(1)/board.ppm $(5) || \
	    { echo "$(1): FAIL: $(BUILD)/$(1)/board.ppm is not the host CLI's $(5)"; exit 1; }; \
	  echo "$(1): demos/board.c on $(3) under qemu-system-arm, $(6): the host CLI's bytes"; \
	fi
endef
board-m4: $(BOARD)/fields.c $(BOARD)/cli.ppm
	$(call board_run,board-m4,arm-none-eabi,mps2-an386,0,$(BOARD)/cli.ppm,float)
board-m0plus: $(BOARD)/fields.c $(BOARD)/cli-fixed.ppm
	$(call board_run,board-m0plus,arm-none-eabi-m0plus,mps2-an385,1,$(BOARD)/cli-fixed.ppm,fixed point)
size: board-m4 board-m0plus
	@for b in board-m4 board-m0plus; do \
	  [ -f $(BUILD)/$$b/board/board.elf ] && { echo "$$b: demos/board.c (text: code and read-only data, the fields' $$(wc -c <$(BOARD)/fields.cache) bytes among them; bss: the renderer's static block)"; \
	    arm-none-eabi-size $(BUILD)/$$b/board/board.elf; \
	    echo "$$b: the library alone (libgrotto-core.a, every object)"; \
	    arm-none-eabi-size -t $(BUILD)/$$b/libgrotto-core.a | tail -n 1; }; \
	done; true

# The determinism matrix (docs/embedded.md): the CLI built with gcc and
# clang at -O0, -O2 and -O3, without OpenMP, and for aarch64, armhf and
# riscv64 (under qemu-user) renders the same cases as PPM and PFM with 1, 2
# and 7 threads; tests/determinism.sh prints their CRCs side by side and
# fails on any difference. About 10 minutes on 2 cores; make check runs the
# part that fits in CI (the goldens with clang, without OpenMP, and on the
# three targets).
DET := $(BUILD)/det
.PHONY: check-determinism
check-determinism: $(CLI)
	@for v in gcc-O0:gcc:-O0 gcc-O3:gcc:-O3 clang-O0:clang:-O0 clang-O2:clang:-O2 clang-O3:clang:-O3; do \
	  n=$${v%%:*}; r=$${v#*:}; c=$${r%%:*}; o=$${r#*:}; \
	  $(MAKE) --no-print-directory $(DET)/$$n/grotto CC=$$c CFLAGS=$$o BUILD=$(DET)/$$n >/dev/null || exit 1; \
	done
	@$(MAKE) --no-print-directory $(DET)/serial/grotto OPENMP=0 BUILD=$(DET)/serial >/dev/null
	@$(MAKE) --no-print-directory $(DET)/fixed/grotto FIXED=1 BUILD=$(DET)/fixed >/dev/null
	@for t in aarch64-linux-gnu arm-linux-gnueabihf riscv64-linux-gnu; do \
	  $(MAKE) --no-print-directory $(DET)/$$t/grotto TOOLCHAIN=$$t BUILD=$(DET)/$$t >/dev/null || exit 1; \
	done
	@printf '%s\n' "gcc-O2 $(BUILD) -" "gcc-O0 $(DET)/gcc-O0 -" "gcc-O3 $(DET)/gcc-O3 -" \
	  "clang-O0 $(DET)/clang-O0 -" "clang-O2 $(DET)/clang-O2 -" "clang-O3 $(DET)/clang-O3 -" \
	  "gcc-O2-no-openmp $(DET)/serial -" "gcc-O2-FIXED=1 $(DET)/fixed -" \
	  "aarch64-gcc-O2 $(DET)/aarch64-linux-gnu qemu-aarch64 -L /usr/aarch64-linux-gnu" \
	  "armhf-gcc-O2 $(DET)/arm-linux-gnueabihf qemu-arm -L /usr/arm-linux-gnueabihf" \
	  "riscv64-gcc-O2 $(DET)/riscv64-linux-gnu qemu-riscv64 -L /usr/riscv64-linux-gnu" | \
	  sh tests/determinism.sh

# Installs into a scratch prefix and builds demos/hello.c through pkg-config.
check-install: $(LIB) $(CLI)
	@rm -rf $(BUILD)/stage
	@$(MAKE) --no-print-directory install DESTDIR=$(CURDIR)/$(BUILD)/stage PREFIX=/opt/grotto >/dev/null
	@PKG_CONFIG_SYSROOT_DIR=$(CURDIR)/$(BUILD)/stage \
	 PKG_CONFIG_LIBDIR=$(CURDIR)/$(BUILD)/stage/opt/grotto/lib/pkgconfig \
	 sh -c '$(CC) -std=c99 -Wall -Wextra -Werror demos/hello.c $$($(PKG_CONFIG) --cflags --libs --static grotto) -o $(BUILD)/hello'
	@./$(BUILD)/hello $(BUILD)/hello.ppm >/dev/null
	@echo "check-install: demos/hello.c built through pkg-config and ran"

install: $(LIB) $(CLI)
	install -d $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/grotto $(DESTDIR)$(PREFIX)/bin
	install -m 644 $(LIB) $(DESTDIR)$(PREFIX)/lib/libgrotto.a
	install -m 644 include/grotto/*.h $(DESTDIR)$(PREFIX)/include/grotto/
	install -m 755 $(CLI) $(DESTDIR)$(PREFIX)/bin/grotto
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(shell sed -n 's/.*GR_VERSION_STRING "\(.*\)"/\1/p' include/grotto/core.h)|' \
	    -e 's|@LIBS_PRIVATE@|$(OMP_FLAGS)|' grotto.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/grotto.pc

uninstall:
	rm -f $(DESTDIR)$(PREFIX)/lib/libgrotto.a $(DESTDIR)$(PREFIX)/lib/pkgconfig/grotto.pc $(DESTDIR)$(PREFIX)/bin/grotto
	rm -rf $(DESTDIR)$(PREFIX)/include/grotto

clean:
	rm -rf $(BUILD)

# ---- robustness: fuzzing, sanitizers, valgrind (docs/robustness.md) --------
#
#   make fuzz FUZZ_SECONDS=N   build the libFuzzer targets (tests/fuzz/fuzz_*.c,
#                              clang, ASan + UBSan) in $(BUILD)/fuzz and run
#                              each for N seconds on a copy of its corpus
#                              (FUZZ_TARGETS="obj hdr" picks some); fails on
#                              any crash, leaving it in $(BUILD)/fuzz/artifacts
#   make fuzz-regress          every target once over tests/fuzz/corpus/<t>/*
#                              and tests/fuzz/crashes/<t>-* (quick)
#   make sanitize              `make test` with -fsanitize=address,undefined,
#                              with gcc ($(BUILD)/asan-gcc) and with clang
#                              ($(BUILD)/asan-clang)
#   make valgrind              memcheck of two small renders (the default
#                              scene, the spectral sea) ($(BUILD)/valgrind):
#                              no error, no leak
FUZZ_CC ?= clang
FUZZ_SECONDS ?= 60
FUZZ_BUILD := $(BUILD)/fuzz
FUZZ_TARGETS ?= $(sort $(patsubst tests/fuzz/fuzz_%.c,%,$(wildcard tests/fuzz/fuzz_*.c)))
# Extra libFuzzer options for `make fuzz`, e.g. FUZZ_OPTS=-jobs=2.
FUZZ_OPTS ?=
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
           LSAN_OPTIONS=suppressions=$(CURDIR)/tests/fuzz/lsan.supp:print_suppressions=0
FUZZ_BIN := $(patsubst %,$(FUZZ_BUILD)/bin/fuzz_%,$(FUZZ_TARGETS))
VALGRIND ?= valgrind
VALGRIND_FLAGS := --error-exitcode=1 --leak-check=full --show-leak-kinds=all \
                  --errors-for-leak-kinds=all --track-origins=yes

.PHONY: fuzz fuzz-build fuzz-regress sanitize valgrind FORCE
FORCE:

# The library with the sanitizers and libFuzzer's coverage hooks, in its own
# build directory (a sub-make: its own flags stamp), then one binary per
# target linked with libFuzzer's main.
$(FUZZ_BUILD)/libgrotto.a: FORCE
	@$(MAKE) --no-print-directory $@ BUILD=$(FUZZ_BUILD) CC=$(FUZZ_CC) OPENMP=0 PNG=0 \
	    EMBREE=0 OSMESA=0 FFTW=0 CFLAGS="-O1 -g $(SAN_FLAGS) -fsanitize=fuzzer-no-link"

$(FUZZ_BUILD)/bin/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_common.h $(FUZZ_BUILD)/libgrotto.a
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  FUZZ    $@")
	$(Q)$(FUZZ_CC) $(WARN) -O1 -g $(SAN_FLAGS) -fsanitize=fuzzer -Iinclude $< \
	    $(FUZZ_BUILD)/libgrotto.a -o $@

fuzz-build: $(FUZZ_BIN)

# Each target on $(BUILD)/fuzz/corpus/<t> (the committed corpus copied over
# what earlier runs found), with its dictionary when there is one; the log in
# $(BUILD)/fuzz/logs/<t>.log, the final numbers printed.
fuzz: fuzz-build
	@fail=0; for t in $(FUZZ_TARGETS); do \
	  c=$(FUZZ_BUILD)/corpus/$$t; mkdir -p $$c $(FUZZ_BUILD)/artifacts $(FUZZ_BUILD)/logs; \
	  cp tests/fuzz/corpus/$$t/* $$c/; \
	  d=; [ -f tests/fuzz/$$t.dict ] && d=-dict=tests/fuzz/$$t.dict; \
	  echo "== fuzz $$t: $(FUZZ_SECONDS) s"; \
	  if $(SAN_ENV) ./$(FUZZ_BUILD)/bin/fuzz_$$t $$c -max_total_time=$(FUZZ_SECONDS) -timeout=20 \
	      -print_final_stats=1 -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t- $$d $(FUZZ_OPTS) \
	      >$(FUZZ_BUILD)/logs/$$t.log 2>&1; then \
	    grep -E '^#[0-9]+[[:space:]]+DONE' $(FUZZ_BUILD)/logs/$$t.log | tail -n 1; \
	    grep -E '^stat::(number_of_executed_units|peak_rss_mb)' $(FUZZ_BUILD)/logs/$$t.log; \
	    echo "   on disk: $$c, $$(ls $$c | wc -l) files, $$(cat $$c/* | wc -c) bytes"; \
	  else \
	    echo "fuzz: FAIL: $$t crashed (log $(FUZZ_BUILD)/logs/$$t.log):"; \
	    grep -E 'ERROR|SUMMARY|invariant|Test unit written' $(FUZZ_BUILD)/logs/$$t.log | head -n 5; \
	    fail=1; \
	  fi; \
	done; exit $$fail

# The corpus and the kept crash inputs, each run once: a regression test.
fuzz-regress: fuzz-build
	@fail=0; for t in $(FUZZ_TARGETS); do \
	  files=$$(ls tests/fuzz/corpus/$$t/* tests/fuzz/crashes/$$t-* 2>/dev/null); \
	  mkdir -p $(FUZZ_BUILD)/logs; \
	  if $(SAN_ENV) ./$(FUZZ_BUILD)/bin/fuzz_$$t $$files >$(FUZZ_BUILD)/logs/$$t-regress.log 2>&1; then \
	    echo "fuzz-regress: $$t: $$(echo $$files | wc -w) inputs ok"; \
	  else \
	    echo "fuzz-regress: FAIL: $$t (log $(FUZZ_BUILD)/logs/$$t-regress.log)"; \
	    grep -E 'Running:|ERROR|SUMMARY|invariant' $(FUZZ_BUILD)/logs/$$t-regress.log | tail -n 4; \
	    fail=1; \
	  fi; \
	done; exit $$fail

# The whole of `make test` under ASan + UBSan (UB is fatal, leaks are
# errors; tests/fuzz/lsan.supp names the third-party leaks, in Mesa, that the
# benchmark anchors bring), with each compiler. The flags ride in CC so that every compile and
# link gets them, check-install's demos/hello.c included. check_symbols.sh
# reads the objects through tests/fuzz/nm_nosan.sh, which drops the
# sanitizers' own runtime symbols (__asan_*, __ubsan_*, ...); every other
# check it makes still holds.
sanitize:
	$(SAN_ENV) NM=$(CURDIR)/tests/fuzz/nm_nosan.sh $(MAKE) --no-print-directory test \
	    CC="gcc $(SAN_FLAGS)" BUILD=$(BUILD)/asan-gcc CFLAGS="-O1 -g"
	$(SAN_ENV) NM=$(CURDIR)/tests/fuzz/nm_nosan.sh $(MAKE) --no-print-directory test \
	    CC="clang $(SAN_FLAGS)" BUILD=$(BUILD)/asan-clang CFLAGS="-O1 -g"
	@echo "sanitize: make test passed under ASan + UBSan with gcc and with clang"

# Two small renders under memcheck (the default scene with its transport
# precompute, and the spectral ocean of demos/rough-sea.ini): any error or
# leak (of any kind, still-reachable blocks included) fails. Built with -g in
# its own directory,
# without OpenMP and without the benchmark anchors: libgomp's worker threads
# and the anchors' libraries (Mesa's LLVM) keep blocks of their own until
# exit, which are not grotto's (memcheck runs the threads one at a time
# anyway; `make sanitize` runs the threaded code under ASan).
valgrind:
	@$(MAKE) --no-print-directory all BUILD=$(BUILD)/valgrind CFLAGS="-O2 -g" OPENMP=0 \
	    EMBREE=0 OSMESA=0 FFTW=0
	$(VALGRIND) $(VALGRIND_FLAGS) ./$(BUILD)/valgrind/grotto render --size 64x48 \
	    --set render.rays=16 --quiet -o $(BUILD)/valgrind/default.ppm
	$(VALGRIND) $(VALGRIND_FLAGS) ./$(BUILD)/valgrind/grotto render demos/rough-sea.ini --time 5 \
	    --size 64x48 --set render.rays=16 --quiet -o $(BUILD)/valgrind/rough-sea.ppm
	@echo "valgrind: no error and no leak"

-include $(LIB_OBJ:.o=.d) $(CLI_OBJ:.o=.d) $(BENCH_OBJ:.o=.d) $(SUPPORT_OBJ:.o=.d) $(patsubst %,$(BUILD)/obj/tests/%.d,$(patsubst tests/%.c,%,$(TEST_SRC)))

# Keep the test objects make would otherwise delete as intermediates.
.SECONDARY:
