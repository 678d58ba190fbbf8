#!/bin/sh
# Installs what a build or the tests need and the machine lacks, through
# apt-get (non-interactive; needs root). Does nothing when all is present.
#   tools/deps.sh build   the PNG writer's header (libstb-dev)
#   tools/deps.sh test    also cmocka, pkg-config, clang, python3, the
#                         aarch64, armhf and riscv64 cross compilers (and
#                         their C libraries) with qemu-user, and arm-none-eabi-gcc with newlib and
#                         qemu-system-arm (the bare-metal board demo)
set -eu
what=${1:-build}
pkgs=""
need() { # need PACKAGE TEST...
    pkg=$1; shift
    if ! "$@" >/dev/null 2>&1; then pkgs="$pkgs $pkg"; fi
}
have_header() { printf '#include <%s>\n' "$1" | ${CC:-cc} -x c -fsyntax-only - ; }

need libstb-dev have_header stb/stb_image_write.h
if [ "$what" = test ]; then
    need libcmocka-dev have_header cmocka.h
    need pkg-config command -v pkg-config
    need clang command -v clang
    need python3 command -v python3
    need gcc-aarch64-linux-gnu command -v aarch64-linux-gnu-gcc
    # The cross C library headers are only a Recommends of the cross
    # compiler, and we install without recommends.
    need libc6-dev-arm64-cross sh -c 'printf "#include <limits.h>\n" | aarch64-linux-gnu-gcc -x c -fsyntax-only -'
    need gcc-arm-linux-gnueabihf command -v arm-linux-gnueabihf-gcc
    need libc6-dev-armhf-cross sh -c 'printf "#include <limits.h>\n" | arm-linux-gnueabihf-gcc -x c -fsyntax-only -'
    need gcc-riscv64-linux-gnu command -v riscv64-linux-gnu-gcc
    need libc6-dev-riscv64-cross sh -c 'printf "#include <limits.h>\n" | riscv64-linux-gnu-gcc -x c -fsyntax-only -'
    need qemu-user command -v qemu-aarch64
    # demos/board.c on bare metal (make board-m4, board-m0plus)
    need gcc-arm-none-eabi command -v arm-none-eabi-gcc
    need libnewlib-arm-none-eabi sh -c 'printf "#include <string.h>\n" | arm-none-eabi-gcc -x c -fsyntax-only -'
    need qemu-system-arm command -v qemu-system-arm
fi
[ -z "$pkgs" ] && exit 0
if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
    echo "grotto: missing packages:$pkgs; install them (as root: apt-get install$pkgs)" >&2
    exit 1
fi
echo "grotto: installing$pkgs" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq >/dev/null
apt-get install -y -qq --no-install-recommends $pkgs >/dev/null
