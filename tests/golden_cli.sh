#!/bin/sh
# Golden images rendered by the grotto program itself (its default path:
# the rasterizer, wave models, frames), compared byte for byte with
# tests/golden/float/<name>.ppm; the cases named fixed/<name> are the
# fixed-point build's integer frames (--arithmetic fixed), compared with
# tests/golden/fixed/<name>.ppm. Every case says its arithmetic, so the
# same files hold for FIXED=0 and FIXED=1 builds. GR_GOLDEN_UPDATE=1 (make golden) rewrites
# them. On a mismatch the actual image goes to build/golden/<name>_actual.ppm.
# make cross-check runs it with an aarch64 build under qemu (RUN): the same
# bytes on another architecture. Every case but the last gives a numeric
# image.exposure (tests/golden/quick.ini has one): the exposures the images
# were made with before image.exposure = auto became the default. The last
# is the default auto exposure with the filmic curve, so that the
# cross-check covers both on another architecture too.
# Each case is also rendered as PFM (linear radiance, no exposure, no
# tone curve) and its bytes' CRC (cksum) compared with
# tests/golden/float/<name>.pfm.cksum: 8 bits can hide a change of a few
# ulps, the PFM cannot. The cases run JOBS (default: the cores) at a time.
set -u
BUILD=${BUILD:-build}
RUN=${RUN:-}
G="$RUN $BUILD/grotto"
mkdir -p build/golden
# One case (the script runs itself with --case for each, JOBS at a time):
# its PPM and PFM rendered and compared; exits 1 on a difference.
if [ "${1:-}" = --case ]; then
    fail=0
    name=${2%%|*}
    args=${2#*|}
    case $name in
    */*) base=tests/golden/$name ;;
    *) base=tests/golden/float/$name; args="$args --arithmetic float" ;;
    esac
    gold=$base.ppm
    flat=$(echo "$name" | tr / -)
    act=build/golden/${flat}_actual.ppm
    # shellcheck disable=SC2086
    if ! $G render $args --size 96x72 --quiet -o "$act"; then
        echo "golden-cli: FAIL: $name: render failed"; exit 1
    fi
    pfm=build/golden/${flat}_actual.pfm
    # shellcheck disable=SC2086
    if ! $G render $args --size 96x72 --quiet -o "$pfm"; then
        echo "golden-cli: FAIL: $name: PFM render failed"; exit 1
    fi
    sum=$(cksum <"$pfm" | awk '{print $1, $2}')
    if [ -n "${GR_GOLDEN_UPDATE:-}" ]; then
        cp "$act" "$gold"; echo "golden-cli: wrote $gold"
        echo "$sum" >"$base.pfm.cksum"
        rm -f "$pfm"
    elif ! cmp -s "$act" "$gold"; then
        echo "golden-cli: FAIL: $name differs from $gold (actual: $act);"
        echo "  if the change is intended, run 'make golden' and say why in the commit"
        fail=1
    elif [ "$sum" != "$(cat "$base.pfm.cksum" 2>/dev/null)" ]; then
        echo "golden-cli: FAIL: $name: the 8-bit image is identical but the linear PFM's CRC"
        echo "  ($sum) is not $base.pfm.cksum's (actual: $pfm)"
        fail=1
    else
        echo "golden-cli: $name: identical (8-bit and linear)"
        rm -f "$act" "$pfm"
    fi
    exit $fail
fi
# name | scene and options. Cases made before the glow was modelled pin
# its former stand-in (cave.ambient) and, rendering the fast path, single
# scattering (quick.ini does both): their images keep their bytes.
JOBS=${JOBS:-$(nproc 2>/dev/null || echo 2)}
CASES_FILE=$(mktemp)
trap 'rm -f "$CASES_FILE"' EXIT
grep -v '^$' >"$CASES_FILE" <<'CASES'
calm-grotto|demos/calm-grotto.ini --set image.exposure=2 --time 2 --method first_light --set cave.ambient=0.04,0.09,0.15
rough-sea|demos/rough-sea.ini --set image.exposure=-1 --time 5 --method first_light --set cave.ambient=0.04,0.09,0.15
rough-sea-raycast|demos/rough-sea.ini --set image.exposure=-1 --time 5 --primary raycast --method first_light --set cave.ambient=0.04,0.09,0.15
builtin|--set image.exposure=2 --method first_light --set cave.ambient=0.04,0.09,0.15
paper-fast|demos/paper.ini --set image.exposure=2 --set render.rays=48 --set render.steps=8 --set render.scattering=single --set cave.ambient=0.04,0.09,0.15
open-sea|demos/open-sea.ini --set image.exposure=-1 --method first_light --set cave.ambient=0.04,0.09,0.15
fast-grotto|tests/golden/quick.ini
fast-grotto-paper-form|tests/golden/quick.ini --set render.interface=paper --set render.occlusion=above_water --set render.occluded_reflection=black --set render.scatter_sky=triple
fast-grotto-sun-grid|tests/golden/quick.ini --set render.sun_visibility=grid
reference-grotto|tests/golden/quick.ini --method reference --spp 8
fast-open-sea|demos/open-sea.ini --set image.exposure=-1 --set render.rays=48 --set render.steps=8 --set render.scattering=single --set cave.ambient=0.04,0.09,0.15
fast-rough-sea|demos/rough-sea.ini --set image.exposure=-1 --time 5 --set render.rays=48 --set render.steps=8 --set render.scattering=single --set cave.ambient=0.04,0.09,0.15
builtin-auto-filmic|--method first_light --set image.tone=filmic --set cave.ambient=0.04,0.09,0.15
fast-grotto-glow|tests/golden/glow.ini
reference-grotto-glow|tests/golden/glow.ini --method reference --spp 4
fixed/grotto|tests/golden/quick.ini --arithmetic fixed
fixed/grotto-sun-grid|tests/golden/quick.ini --set render.sun_visibility=grid --arithmetic fixed
fixed/grotto-sun-traced|tests/golden/quick.ini --set render.sun_visibility=traced --arithmetic fixed
fixed/grotto-samples|tests/golden/quick.ini --samples 2 --arithmetic fixed
fixed/builtin|--set image.exposure=2 --method first_light --set render.scattering=single --set cave.ambient=0.04,0.09,0.15 --arithmetic fixed
fixed/open-sea|demos/open-sea.ini --set image.exposure=-1 --set render.rays=48 --set render.steps=8 --set render.scattering=single --set cave.ambient=0.04,0.09,0.15 --arithmetic fixed
fixed/calm-grotto|demos/calm-grotto.ini --set image.exposure=2 --time 2 --set render.rays=48 --set render.steps=8 --set render.scattering=single --set cave.ambient=0.04,0.09,0.15 --arithmetic fixed
fixed/auto-filmic|--set render.rays=48 --set render.steps=8 --set image.tone=filmic --set render.scattering=single --set cave.ambient=0.04,0.09,0.15 --arithmetic fixed
CASES
# each line to one process; xargs fails (123) if any case did
# GOLDEN_SKIP (an extended regex of case names): those cases are left
# out, and the script says so. make check's armhf and riscv64 cross-checks
# leave out the glow's two and fixed/calm-grotto, the slowest under qemu;
# aarch64 checks them.
if [ -n "${GOLDEN_SKIP:-}" ]; then
    n=$(grep -cE "^(${GOLDEN_SKIP})[|]" "$CASES_FILE")
    grep -vE "^(${GOLDEN_SKIP})[|]" "$CASES_FILE" >"$CASES_FILE.kept"
    mv "$CASES_FILE.kept" "$CASES_FILE"
    echo "golden-cli: skipped $n case(s) matching GOLDEN_SKIP='$GOLDEN_SKIP'"
fi
tr '\n' '\0' <"$CASES_FILE" | xargs -0 -P "$JOBS" -n 1 sh "$0" --case
