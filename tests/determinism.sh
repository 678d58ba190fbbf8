#!/bin/sh
# make check-determinism: one set of renders, byte-identical on every
# build. Each build (a line "LABEL BUILD-DIR RUN-PREFIX", from the
# Makefile) renders the same three cases, as 8-bit PPM and as linear PFM,
# with 1, 2 and 7 threads (a build without OpenMP runs one whatever
# --threads says); the CRC (cksum) of
# every output is printed in a table, one row a build and thread count, and
# the script fails if any column holds two different values. The cases:
# the built-in grotto on small grids (fast path, rasterizer), the same by
# the reference integrator (ray cast), the spectral ocean at t = 5 s
# (waves, FFT), and the built-in grotto with Gerstner waves by the
# fixed-point frame (--arithmetic fixed: integers after a float set-up).
# docs/embedded.md explains what holds the bits equal.
set -u
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
ROOT=$(pwd)
CASES='fast|tests/golden/quick.ini --size 80x60 --arithmetic float
ref|tests/golden/quick.ini --size 48x36 --method reference --spp 4 --primary raycast --arithmetic float
sea|demos/rough-sea.ini --size 80x60 --time 5 --set render.rays=48 --set render.steps=8 --arithmetic float
fix|demos/calm-grotto.ini --size 80x60 --time 2 --set render.rays=48 --set render.steps=8 --arithmetic fixed'
printf '%-26s' "build/threads"
echo "$CASES" | while IFS='|' read -r name args; do printf ' %-10s %-10s' "$name.ppm" "$name.pfm"; done
echo
fail=0
rows="$T/rows"
: >"$rows"
while read -r label dir run; do
    [ -z "$label" ] && continue
    [ "$run" = "-" ] && run=""
    g="$run $ROOT/$dir/grotto"
    if [ ! -x "$ROOT/$dir/grotto" ]; then
        echo "determinism: FAIL: $label: no $dir/grotto (was it built?)"
        fail=1
        continue
    fi
    for th in 1 2 7; do
        line=$(printf '%-26s' "$label/t$th")
        ok=1
        for c in $(echo "$CASES" | awk -F'|' '{print $1}'); do
            args=$(echo "$CASES" | awk -F'|' -v c="$c" '$1 == c {print $2}')
            for ext in ppm pfm; do
                # shellcheck disable=SC2086
                if ! $g render $args --threads $th --quiet -o "$T/$c.$ext" </dev/null 2>"$T/err"; then
                    echo "determinism: FAIL: $label, $th threads, $c.$ext: $(head -c 300 "$T/err")"
                    ok=0
                    fail=1
                    continue
                fi
                sum=$(cksum <"$T/$c.$ext" | awk '{print $1}')
                line="$line $(printf '%-10s' "$sum")"
            done
        done
        echo "$line"
        [ $ok -eq 1 ] && echo "$line" >>"$rows"
    done
done
# Every column must hold one value.
cols=$(head -n 1 "$rows" | awk '{print NF}')
c=2
while [ "$c" -le "$cols" ]; do
    n=$(awk -v c="$c" '{print $c}' "$rows" | sort -u | wc -l)
    if [ "$n" -ne 1 ]; then
        echo "determinism: FAIL: column $((c - 1)) holds $n different values"
        fail=1
    fi
    c=$((c + 1))
done
[ $fail -eq 0 ] && echo "determinism: every build and thread count gave the same bytes ($(wc -l <"$rows") rows x $((cols - 1)) outputs)"
exit $fail
