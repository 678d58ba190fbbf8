#!/bin/sh
# Bit-exactness across architectures: the grotto program built for another
# architecture (TOOLCHAIN=..., run under qemu-user) renders the golden
# scenes; the bytes must equal tests/golden/float/, which the host made.
set -eu
BUILD=${BUILD:?}
RUN=${RUN:-}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
for case in builtin: paper:demos/paper.ini open-sea:demos/open-sea.ini; do
    name=${case%%:*}
    scene=${case#*:}
    $RUN "$BUILD/grotto" render $scene --size 96x72 --quiet -o "$T/$name.ppm"
    if cmp -s "$T/$name.ppm" "tests/golden/float/$name.ppm"; then
        echo "cross-check: $name: identical to the golden image"
    else
        echo "cross-check: FAIL: $name differs from tests/golden/float/$name.ppm"
        fail=1
    fi
done
exit $fail
