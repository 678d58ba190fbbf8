#!/bin/sh
# The bad-input table (issue 7, item 5): runs every row of
# tests/errors/table.txt and checks its exit code, that stderr is exactly
# the one line of the table (a glob: * stands for any text; an empty
# message means nothing on stderr), and that a failed command leaves no
# file behind (the work directory lists the same files after it, so no
# image, no cache and no temporary file). A command that succeeds must
# write its -o file (o.ppm, o.pfm or o.png).
#
# It also checks that docs/errors.md is what tests/errors/gen_doc.sh makes
# of the table (the table is the one source of truth; after editing it, run
# `sh tests/errors/gen_doc.sh > docs/errors.md`).
#
# The inputs are made here, in a fresh directory where every row runs (so
# messages name files as the rows do). ERRORS_SHOW=1 prints what every row
# gives instead of checking (for writing new rows).
set -u
BUILD=${BUILD:-build}
RUN=${RUN:-}
case $BUILD in /*) ;; *) BUILD=$(pwd)/$BUILD ;; esac
HERE=$(cd "$(dirname "$0")" && pwd)
TOP=$(cd "$HERE/../.." && pwd)
G="$RUN $BUILD/grotto"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
W="$T/w"
mkdir "$W"
pass=0
failed=0
ok() { pass=$((pass + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL: $*"; }

# The options the rows use: F a quick first-light render, P a render with a
# tiny precompute (for the cache rows).
F="--size 16x12 --method first_light --quiet"
P="--size 16x12 --quiet --set render.rays=8 --set render.floor_grid=4,4 --set render.volume_grid=4,4,2"

# ---- inputs ------------------------------------------------------------------
cd "$W" || exit 1
one() { printf '\000\000\200\077'; }          # 1.0f, little-endian
ini() { f=$1; shift; printf "$@" >"$f"; }     # ini FILE FORMAT ARGS...

# Scene files.
ini s-nan.ini '[water]\nior = nan\n'
ini s-inf.ini '[water]\nior = inf\n'
ini s-hex.ini '[water]\nior = 0x1p0\n'
ini s-big.ini '[water]\nior = 1e39\n'
ini s-trail.ini '[water]\nior = 1.3x\n'
ini s-range.ini '[water]\nior = 3\n'
ini s-negsize.ini '[image]\nwidth = -5\n'
ini s-hugeint.ini '[image]\nwidth = 99999999999999999999\n'
ini s-float-int.ini '[waves]\ngrid = 32.0\n'
ini s-pow2.ini '[waves]\nresolution = 100\n'
ini s-empty.ini ''
head -c 256 /dev/zero | tr '\000' '\377' >s-garbage.ini
printf '[water]\nior = 1\0003\n' >s-nul.ini
awk 'BEGIN { printf "[water]\n# "; for (i = 0; i < 5000; i++) printf "x"; printf "\n" }' >s-long.ini
ini s-outside.ini 'ior = 1.3\n'
ini s-key.ini '[water]\niorr = 1.3\n'
ini s-section.ini '[watr]\n'
ini s-dup.ini '[water]\nior = 1.3\nior = 1.4\n'
ini s-novalue.ini '[water]\nior =\n'
ini s-header.ini '[water\n'
ini s-noeq.ini '[water]\nior 1.3\n'
ini s-count.ini '[water]\nsigma_a = 1 2\n'
ini s-name.ini '[sky]\nmodel = magic\n'
ini s-lookat.ini '[camera]\nposition = 0 1 0\nlook_at = 0 1 0\n'
ini s-under.ini '[camera]\nposition = 0 -2 -20\n'
ini s-up.ini '[camera]\nposition = 0 1 0\nlook_at = 0 1 5\nup = 0 0 1\n'
ini s-sun0.ini '[sun]\ndirection = 0 0 0\n'
ini s-sunboth.ini '[sun]\ndirection = 0 1 0\nelevation = 5\n'
ini s-noenvmap.ini '[sky]\nmodel = envmap\n'
ini s-fields.ini '[render]\nfloor_grid = 1024 1024\nvolume_grid = 1024 1024 64\n'
ini s-samples.ini '[render]\nsamples = 0\n'
ini s-exposure.ini '[image]\nexposure = bright\n'
ini s-tone.ini '[image]\ntone = x\n'
ini s-gerstner.ini '[waves]\nmodel = gerstner\ngerstner = 0 7 0.06 0.6\n'
ini s-rock.ini '[camera]\nposition = 10 3 1\n'
ini s-sunbelow.ini '[sun]\nelevation = -10\n'
mkdir s-dir.ini

# OBJ meshes, each with a scene that names it.
obj() { printf "$2" >"$1.obj"; printf '[cave]\nmesh = %s.obj\n' "$1" >"$1.ini"; }
V3='v 0 0 0\nv 1 0 0\nv 0 1 0\n'
obj o-empty ''
obj o-nofaces "$V3"
obj o-zero "${V3}f 0 1 2\n"
obj o-negative "${V3}f -1 -2 -4\n"
obj o-beyond "${V3}f 1 2 4\n"
obj o-huge "${V3}f 1 2 99999999999999999999\n"
obj o-nan 'v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'
obj o-inf 'v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'
obj o-zeroarea 'v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n'
obj o-corners "${V3}f 1 2\n"
obj o-number 'v 0 0 zz\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'
obj o-short 'v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'
obj o-texture "${V3}f 1/1/1 2//2 3/x\n"
head -c 64 /dev/zero | tr '\000' '\001' >o-garbage.obj
printf '[cave]\nmesh = o-garbage.obj\n' >o-garbage.ini
printf '[cave]\nmesh = o-missing.obj\n' >o-missing.ini
mkdir o-dir.obj
printf '[cave]\nmesh = o-dir.obj\n' >o-dir.ini

# Environment maps, each with a scene that names it.
env_ini() { printf '[sky]\nmodel = envmap\nenvmap = %s\n' "$1" >"${1%.*}.ini"; }
pfm() { f=$1; shift; printf "$@" >"$f"; env_ini "$f"; }
pfm e-truncated.pfm 'PF\n2 1\n-1.0\n'; one >>e-truncated.pfm
pfm e-nan.pfm 'PF\n2 1\n-1.0\n'; for i in 1 2 3 4 5; do one; done >>e-nan.pfm; printf '\000\000\300\177' >>e-nan.pfm
pfm e-negative.pfm 'PF\n2 1\n-1.0\n'; for i in 1 2 3 4 5; do one; done >>e-negative.pfm; printf '\000\000\200\277' >>e-negative.pfm
pfm e-zerosize.pfm 'PF\n0 1\n-1.0\n'
pfm e-negsize.pfm 'PF\n-2 1\n-1.0\n'
pfm e-huge.pfm 'PF\n40000 40000\n-1.0\n'
pfm e-claim.pfm 'PF\n30000 30000\n-1.0\n'
pfm e-scale0.pfm 'PF\n2 1\n0\n'
pfm e-scalenan.pfm 'PF\n2 1\nnan\n'
pfm e-trailing.pfm 'PF\n2 1\n-1.0\n'; for i in 1 2 3 4 5 6 7; do one; done >>e-trailing.pfm
pfm e-ppm.pfm 'P6\n2 1\n255\nabcdef'
pfm e-empty.pfm ''
head -c 64 /dev/zero | tr '\000' '\002' >e-garbage.hdr; env_ini e-garbage.hdr
pfm e-hdr-short.hdr '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 2\n'
pfm e-hdr-xyze.hdr '#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 2\n'
pfm e-hdr-orient.hdr '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n+X 2 -Y 1\n'
pfm e-hdr-noblank.hdr '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n-Y 1 +X 2\n'
pfm e-hdr-run.hdr '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 100\n\002\002\000\144\377'
printf '[sky]\nmodel = envmap\nenvmap = e-missing.pfm\n' >e-missing.ini

# Cache files: a good one for these inputs, then damaged copies.
$G render $P --cache good.cache -o good.ppm || { bad "cannot make the good cache"; exit 1; }
n=$(wc -c <good.cache)
patch1() { cp good.cache "$1"; printf "$3" | dd of="$1" bs=1 seek="$2" conv=notrunc 2>/dev/null; }
: >c-empty.cache
head -c 5 good.cache >c-magic.cache
head -c 100 good.cache >c-truncated.cache
patch1 c-flip.cache $((n / 2)) 'x'
patch1 c-version.cache 8 '\002'
patch1 c-header.cache 20 '\001'
cp good.cache c-trailing.cache; printf 'zz' >>c-trailing.cache
cp good.cache c-stale.cache
cp s-sunbelow.ini c-foreign.ini; cp c-foreign.ini c-foreign.orig
mkdir c-dir.cache
rm good.ppm

# ---- the rows ----------------------------------------------------------------
# trim VAR: strips the spaces around $VAR (builtins only).
trim() {
    eval "v=\$$1"
    while :; do case $v in ' '*) v=${v# } ;; *' ') v=${v% } ;; *) break ;; esac; done
    eval "$1=\$v"
}
rows=0
while IFS='|' read -r id code msg what cmd; do
    case $id in '' | '#'*) continue ;; esac
    trim id; trim code; trim msg; trim cmd      # what: for the doc only
    rows=$((rows + 1))
    ls -A >"$T/before"
    eval "$cmd" >"$T/out" 2>"$T/err"
    got=$?
    if [ -n "${ERRORS_SHOW:-}" ]; then
        printf '%s | %s | %s\n' "$id" "$got" "$(cat "$T/err")"
        rm -f o.ppm o.pfm o.png
        continue
    fi
    what="$id ($cmd)"
    if [ "$got" -ne "$code" ]; then
        bad "$what: exit $got, want $code: $(head -c 300 "$T/err")"
        continue
    fi
    lines=$(wc -l <"$T/err")
    if [ -z "$msg" ]; then
        [ -s "$T/err" ] && { bad "$what: stderr should be empty, got: $(cat "$T/err")"; continue; }
    else
        e=$(cat "$T/err")
        # Only * is special: every other character is quoted.
        pat="'$(printf '%s' "$msg" | sed "s/'/'\\\\''/g; s/\\*/'*'/g")'"
        eval "case \$e in $pat) m=1 ;; *) m=0 ;; esac"
        if [ "$lines" -ne 1 ] || [ "$m" -ne 1 ]; then
            bad "$what: stderr should be the one line '$msg', got: $e"
            continue
        fi
    fi
    if [ "$code" -ne 0 ]; then
        ls -A >"$T/after"
        if ! cmp -s "$T/before" "$T/after"; then
            bad "$what: failed but left files: $(comm -13 "$T/before" "$T/after" | tr '\n' ' ')"
            continue
        fi
    else
        outf=$(printf '%s\n' "$cmd" | sed -n 's/.*-o \(o\.p[pfn][mg]\).*/\1/p')
        if [ -n "$outf" ] && [ ! -s "$outf" ]; then
            bad "$what: succeeded but wrote no $outf"
            continue
        fi
        rm -f o.ppm o.pfm o.png
    fi
    ok
done <"$HERE/table.txt"

if [ -z "${ERRORS_SHOW:-}" ]; then
    # One source of truth: the doc is generated from the table.
    if sh "$HERE/gen_doc.sh" | cmp -s - "$TOP/docs/errors.md"; then
        ok
    else
        bad "docs/errors.md is not what the table gives: run sh tests/errors/gen_doc.sh > docs/errors.md"
    fi
    [ "$rows" -ge 40 ] && ok || bad "only $rows rows (the issue asks for at least 40)"
fi
echo "errors: $rows rows; $pass passed, $failed failed"
[ "$failed" -eq 0 ]
