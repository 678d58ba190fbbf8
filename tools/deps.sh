#!/bin/sh
# Installs what a build or the tests need and the machine lacks, through
# apt-get (non-interactive; needs root). Does nothing when all is present.
#   tools/deps.sh build   the PNG writer's header (libstb-dev)
#   tools/deps.sh test    also cmocka, pkg-config, clang, python3, the
#                         aarch64, armhf and riscv64 cross compilers (and
#                         their C libraries) with qemu-user, and arm-none-eabi-gcc with newlib and
#                         qemu-system-arm (the bare-metal board demo)
#   tools/deps.sh cross-units   libcmocka for the aarch64 and armhf
#                         cross-checks' unit tests: Debian's multiarch
#                         packages downloaded (dpkg learns the two
#                         architectures) and unpacked, not installed, into
#                         /usr/local/lib/grotto-cmocka/TRIPLE (installing
#                         them would bring a multiarch libc that the cross
#                         toolchains' loaders pick up, and every qemu run
#                         then hangs); Debian 12 has none for riscv64
set -eu
what=${1:-build}
pkgs=""
need() { # need PACKAGE TEST...
    pkg=$1; shift
    if ! "$@" >/dev/null 2>&1; then pkgs="$pkgs $pkg"; fi
}
have_header() { printf '#include <%s>\n' "$1" | ${CC:-cc} -x c -fsyntax-only - ; }

if [ "$what" = cross-units ]; then
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
        echo "grotto: cross-units needs root and apt-get (dpkg --add-architecture arm64 armhf," \
            "apt-get download libcmocka0 and libcmocka-dev for each, dpkg-deb -x into" \
            "/usr/local/lib/grotto-cmocka/TRIPLE)" >&2
        exit 1
    fi
    dpkg --add-architecture arm64
    dpkg --add-architecture armhf
    apt-get update -qq >/dev/null
    tmp=$(mktemp -d)
    chmod 777 "$tmp" # apt-get download fetches as the _apt user
    for pair in arm64:aarch64-linux-gnu armhf:arm-linux-gnueabihf; do
        arch=${pair%%:*}
        triple=${pair#*:}
        dir=/usr/local/lib/grotto-cmocka/$triple
        rm -rf "$dir"
        mkdir -p "$dir"
        (cd "$tmp" && rm -f ./*.deb && apt-get download -qq "libcmocka0:$arch" "libcmocka-dev:$arch" >/dev/null)
        for deb in "$tmp"/*.deb; do
            dpkg-deb -x "$deb" "$dir"
        done
        echo "grotto: libcmocka for $triple unpacked into $dir" >&2
    done
    rm -rf "$tmp"
    exit 0
fi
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
