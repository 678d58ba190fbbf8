#!/bin/sh
# Out of memory is reported, never a crash: every allocation of a render
# is made to fail in turn (GROTTO_FAIL_ALLOC=N, src/cli/common.c), and each
# run must exit 1 with one line naming the lack of memory, leave no output
# file, and never crash; the first N past the last allocation must render
# the same bytes as an unhindered run. Three renders: the built-in cave
# with the transport and its cache file, an OBJ cave under an env-map sky
# (the io/ readers' allocations), and --method reference.
set -u
BUILD=${BUILD:-build}
G="${RUN:-} $(cd "$BUILD" && pwd)/grotto"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
failed=0
bad() { echo "oom: FAIL: $*"; failed=$((failed + 1)); }

$G mesh -o "$T/cave.obj" || { echo "oom: cannot export the cave"; exit 1; }
# a 4 x 2 PFM sky
printf 'PF\n4 2\n-1.0\n' >"$T/sky.pfm"
i=0
while [ $i -lt 24 ]; do printf '\000\000\200\077' >>"$T/sky.pfm"; i=$((i + 1)); done
printf '[cave]\nmesh = cave.obj\n[sky]\nmodel = envmap\nenvmap = sky.pfm\n' >"$T/obj.ini"
printf '[render]\nfloor_grid = 4 4\nvolume_grid = 4 4 2\nrays = 8\nsteps = 4\nms_grid = 4 8 4\nms_orders = 2\n' >"$T/quick.ini"

run_case() {
    name=$1
    shift
    "$@" -o "$T/want.ppm" >/dev/null 2>&1 || { bad "$name: does not render"; return; }
    n=1
    while [ $n -le 400 ]; do
        rm -f "$T/got.ppm" "$T/c.cache"
        GROTTO_FAIL_ALLOC=$n "$@" -o "$T/got.ppm" >"$T/out" 2>"$T/err"
        code=$?
        if [ $code -eq 0 ]; then
            cmp -s "$T/got.ppm" "$T/want.ppm" && pass=$((pass + 1)) ||
                bad "$name: allocation $n: the image differs"
            echo "oom: $name: $((n - 1)) allocations, each failure reported"
            return
        fi
        if [ $code -ne 1 ]; then
            bad "$name: allocation $n failed: exit $code, want 1: $(head -c 200 "$T/err")"
        elif [ "$(wc -l <"$T/err")" -ne 1 ] || ! grep -q '^grotto: .*\(out of memory\|memory\)' "$T/err"; then
            bad "$name: allocation $n failed: stderr should be one line about memory: $(cat "$T/err")"
        elif [ -e "$T/got.ppm" ]; then
            bad "$name: allocation $n failed but an image was written"
        else
            pass=$((pass + 1))
        fi
        n=$((n + 1))
    done
    bad "$name: still failing after 400 allocations"
}

run_case builtin $G render "$T/quick.ini" --size 24x18 --quiet --cache "$T/c.cache"
(cd "$T" && run_case obj $G render obj.ini --size 24x18 --quiet --set render.rays=8 \
    --set render.floor_grid='4 4' --set render.volume_grid='4 4 2')
run_case reference $G render "$T/quick.ini" --size 16x12 --quiet --method reference --spp 2
echo "oom: $pass passed, $failed failed"
[ "$failed" -eq 0 ]
