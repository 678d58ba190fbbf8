# Bare-metal Cortex-M4F (Debian: gcc-arm-none-eabi): the freestanding core
# only, no io/ and no CLI:   make TOOLCHAIN=arm-none-eabi BUILD=build/m4 core
# The M4F has a single-precision FPU only, so the double square root would
# become a libm call: use grotto's software square root.
CROSS_COMPILE = arm-none-eabi-
ARCH_CFLAGS = -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
HW_SQRT = 0
OPENMP = 0
PNG = 0
