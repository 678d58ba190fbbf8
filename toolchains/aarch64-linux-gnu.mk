# Cross build for aarch64-linux-gnu (Debian: gcc-aarch64-linux-gnu, qemu-user). Tests run under qemu:
#   make TOOLCHAIN=aarch64-linux-gnu BUILD=build/aarch64-linux-gnu test
CROSS_COMPILE = aarch64-linux-gnu-
RUN = qemu-aarch64 -L /usr/aarch64-linux-gnu
