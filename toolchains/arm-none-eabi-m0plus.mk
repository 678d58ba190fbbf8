# Bare-metal Cortex-M0+ (Debian: gcc-arm-none-eabi, libnewlib-arm-none-eabi):
# no FPU at all, so every float operation is a call into libgcc's soft
# float (IEEE-exact: the same bits as any FPU). The freestanding core only:
#   make TOOLCHAIN=arm-none-eabi-m0plus BUILD=build/m0plus core
# make board-m0plus runs demos/board.c built so under QEMU's mps2-an385
# (a Cortex-M3, which runs the M0+'s Thumb code).
CROSS_COMPILE = arm-none-eabi-
ARCH_CFLAGS = -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft
HW_SQRT = 0
OPENMP = 0
PNG = 0
