# grotto - one GNU Makefile.
#
#   make                 build/grotto (the CLI) and build/libgrotto.a
#   make render          install what is missing, build, render grotto.png
#   make check           install what is missing, then `make test` with gcc,
#                        with clang, and without OpenMP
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
#   PNG=1|0               default 1 when <stb/stb_image_write.h> is present
#   EMBREE=1|0            default 1 when <embree3/rtcore.h> and -lembree3 are
#                         present (the benchmark's anchor only, bench/)
#   OSMESA=1|0            default 1 when <GL/osmesa.h> and -lOSMesa are present
#   FFTW=1|0              default 1 when <fftw3.h> and -lfftw3f are present
#                         (both anchors of `grotto bench raster` only, bench/)
#   BUILD=build           where every object and binary goes
#   SIMD=0|1              1: the BVH traversal with SSE intrinsics (x86-64;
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
              -Iinclude -DGR_OPENMP=$(OPENMP) -DGR_HW_SQRT=$(HW_SQRT) -DGR_DEBUG=$(DEBUG) -MMD -MP
ifeq ($(OPENMP),1)
OMP_FLAGS := -fopenmp
endif
# SIMD=1: the BVH's SIMD traversal (no -mfma: results stay bit-identical).
SIMD ?= 0
ifeq ($(SIMD),1)
ALL_CFLAGS += -DGR_SIMD=1 -mavx2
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
check:
	@CC=$(CC) sh tools/deps.sh test
	@$(MAKE) --no-print-directory test
	@$(MAKE) --no-print-directory test CC=clang BUILD=$(BUILD)/clang
	@$(MAKE) --no-print-directory test OPENMP=0 BUILD=$(BUILD)/serial
	@$(MAKE) --no-print-directory cross-check TOOLCHAIN=aarch64-linux-gnu BUILD=$(BUILD)/aarch64
	@if $(CC) -dumpmachine | grep -q '^x86_64'; then \
	  $(MAKE) --no-print-directory $(BUILD)/simd/tests/geom/test_bvh SIMD=1 BUILD=$(BUILD)/simd && \
	  ./$(BUILD)/simd/tests/geom/test_bvh; fi
	@echo "check: every test passed with gcc, clang, without OpenMP, and on aarch64"

# The CLI built for TOOLCHAIN renders the golden scenes (under qemu) to the
# same bytes as the host: bit-exactness across architectures.
cross-check: $(CLI)
	@BUILD=$(BUILD) RUN="$(RUN)" sh tests/golden_cli.sh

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
	$(Q)$(CC) $(ALL_CFLAGS) -Wno-missing-prototypes -Itests/support -DGR_PNG=$(PNG) -c $< -o $@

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
	$(Q)$(CC) $(CFLAGS) $(ARCH_CFLAGS) $(LDFLAGS) $(OMP_FLAGS) $< $(SUPPORT_OBJ) $(LIB) -lcmocka -lm -o $@

tests: $(TEST_BIN) $(CLI)

# Every test: the cmocka programs (run from the repository root, so they
# find tests/golden/), then the shell checks. Stops at the first failure.
test: tests
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; $(RUN) ./$$t; done
	@BUILD=$(BUILD) RUN="$(RUN)" sh tests/cli/run.sh
	@BUILD=$(BUILD) RUN="$(RUN)" sh tests/golden_cli.sh
	@BUILD=$(BUILD) sh tests/check_symbols.sh
	@$(MAKE) --no-print-directory check-install
	@echo "all tests passed"

golden: $(BUILD)/tests/shade/test_golden $(CLI)
	GR_GOLDEN_UPDATE=1 $(RUN) ./$(BUILD)/tests/shade/test_golden
	GR_GOLDEN_UPDATE=1 BUILD=$(BUILD) RUN="$(RUN)" sh tests/golden_cli.sh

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

-include $(LIB_OBJ:.o=.d) $(CLI_OBJ:.o=.d) $(BENCH_OBJ:.o=.d) $(SUPPORT_OBJ:.o=.d) $(patsubst %,$(BUILD)/obj/tests/%.d,$(patsubst tests/%.c,%,$(TEST_SRC)))

# Keep the test objects make would otherwise delete as intermediates.
.SECONDARY:
