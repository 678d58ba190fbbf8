# Cross build for riscv64-linux-gnu (Debian: gcc-riscv64-linux-gnu, qemu-user). Tests run under qemu:
#   make TOOLCHAIN=riscv64-linux-gnu BUILD=build/riscv64-linux-gnu test
CROSS_COMPILE = riscv64-linux-gnu-
RUN = qemu-riscv64 -L /usr/riscv64-linux-gnu
