# Cross build for arm-linux-gnueabihf (Debian: gcc-arm-linux-gnueabihf, qemu-user). Tests run under qemu:
#   make TOOLCHAIN=arm-linux-gnueabihf BUILD=build/arm-linux-gnueabihf test
CROSS_COMPILE = arm-linux-gnueabihf-
RUN = qemu-arm -L /usr/arm-linux-gnueabihf
