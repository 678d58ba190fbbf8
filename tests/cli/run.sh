#!/bin/sh
# End-to-end checks of the grotto program: exit codes, one-line errors that
# name file and line, no partial output files, format choice, determinism
# across thread counts, and the scene/mesh round trips.
set -u
BUILD=${BUILD:-build}
RUN=${RUN:-}
G="$RUN $(pwd)/$BUILD/grotto"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
failed=0
# The checks of the CLI itself use first light: no precompute, quick.
# The transport has its own section below.
# (first_light with the walls' former stand-in for the glow, so that the
# tone-map and exposure checks see the rock lit as before)
SMALL="--size 48x36 --quiet --method first_light --set cave.ambient=0.04,0.09,0.15"
# (the fast path's glow on a coarse grid, where a check is not about it)
MSQ="--set render.ms_grid=8,16,6 --set render.ms_orders=3"

ok() { pass=$((pass + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL: $*"; }

# expect CODE PATTERN -- command...: exit status CODE, and when CODE != 0
# exactly one line on stderr matching PATTERN (grep -E).
expect() {
    code=$1; pat=$2; shift 3
    "$@" >"$T/out" 2>"$T/err"
    got=$?
    if [ "$got" -ne "$code" ]; then
        bad "$* -> exit $got, want $code: $(head -c 300 "$T/err")"
        return
    fi
    if [ "$code" -ne 0 ]; then
        lines=$(wc -l <"$T/err")
        if [ "$lines" -ne 1 ] || ! grep -qE "$pat" "$T/err"; then
            bad "$* -> stderr should be one line matching '$pat', got: $(cat "$T/err")"
            return
        fi
    fi
    ok
}

absent() { if [ -e "$1" ]; then bad "$1 should not exist"; else ok; fi; }

expect 0 '' -- $G --help
expect 0 '' -- $G --version
grep -q '^grotto [0-9]' "$T/out" && ok || bad "--version prints 'grotto X.Y.Z'"
expect 0 '' -- $G help render
grep -q 'usage: grotto render' "$T/out" && ok || bad "help render shows usage"
expect 2 '^grotto: unknown command' -- $G frobnicate
expect 2 '^grotto: unknown option' -- $G render --frob
expect 2 '^grotto: ' -- $G

# -o -: PPM on stdout, the bytes of the file; streamed band by band with an
# exposure in stops (the fast path on small grids), whole with auto; stats
# then on stderr; no --frames; a full stdout is a runtime failure (exit 1)
# of one line.
QI="$(pwd)/tests/golden/quick.ini --size 40x30 --quiet"
$G render $QI -o "$T/so.ppm" && $G render $QI -o - >"$T/so-stream.ppm" 2>"$T/err" &&
    cmp -s "$T/so.ppm" "$T/so-stream.ppm" && ok || bad "-o - (streamed) is not the file's bytes"
$G render $SMALL -o "$T/sa.ppm" && $G render $SMALL -o - >"$T/sa-stdout.ppm" 2>"$T/err" &&
    cmp -s "$T/sa.ppm" "$T/sa-stdout.ppm" && ok || bad "-o - (auto exposure) is not the file's bytes"
$G render $QI -o - --stats >"$T/so-stats.ppm" 2>"$T/err" && cmp -s "$T/so.ppm" "$T/so-stats.ppm" &&
    grep -q '^renderer_bytes=' "$T/err" && ok || bad "-o - --stats: the image on stdout, the stats on stderr"
expect 2 '^grotto: -o -: one image to stdout, not --frames' -- $G render $SMALL -o - --frames 0:1
if [ -w /dev/full ]; then
    expect 1 '^grotto: -: cannot write the image to stdout' -- sh -c "$G render $QI -o - >/dev/full"
    expect 1 '^grotto: -: cannot write the image to stdout' -- sh -c "$G render $SMALL -o - >/dev/full"
else
    echo "cli: skipped the /dev/full checks of -o -: no writable /dev/full"
fi

# Renders in every format, with the sizes asked for.
expect 0 '' -- $G render $SMALL -o "$T/a.ppm"
head -c 15 "$T/a.ppm" | grep -q 'P6' && ok || bad "PPM magic"
[ "$(sed -n 2p "$T/a.ppm")" = "48 36" ] && ok || bad "PPM size 48 36"
expect 0 '' -- $G render $SMALL -o "$T/a.pfm"
[ "$(head -c 2 "$T/a.pfm")" = "PF" ] && ok || bad "PFM magic"
if $G render $SMALL -o "$T/a.png" 2>"$T/err"; then
    [ "$(od -An -tx1 -N4 "$T/a.png" | tr -d ' ')" = "89504e47" ] && ok || bad "PNG magic"
else
    grep -q 'libstb-dev' "$T/err" && ok || bad "PNG without stb should say so"
fi

# Bit-identical for any thread count.
expect 0 '' -- $G render $SMALL --threads 1 -o "$T/t1.ppm"
expect 0 '' -- $G render $SMALL --threads 2 -o "$T/t2.ppm"
expect 0 '' -- $G render $SMALL --threads 3 -o "$T/t3.ppm"
cmp -s "$T/t1.ppm" "$T/t2.ppm" && cmp -s "$T/t1.ppm" "$T/t3.ppm" && ok || bad "threads change the image"
cmp -s "$T/t1.ppm" "$T/a.ppm" && ok || bad "default threads change the image"

# Progress: silent when stderr is not a terminal; on a terminal (through
# script(1), from util-linux, when present) a percent line; --quiet hushes it.
$G render --size 48x36 --set render.rays=16 $MSQ -o "$T/p.ppm" 2>"$T/perr" && [ ! -s "$T/perr" ] && ok || bad "progress printed to a non-terminal"
if command -v script >/dev/null 2>&1 && [ -z "$RUN" ]; then
    script -qec "$G render --size 64x48 --set render.rays=16 $MSQ -o $T/p.ppm" "$T/tty" >/dev/null 2>&1
    grep -q 'rendering.*%.*elapsed.*left' "$T/tty" && ok || bad "no progress line on a terminal"
    script -qec "$G render --size 64x48 --set render.rays=16 $MSQ --quiet -o $T/p.ppm" "$T/tty2" >/dev/null 2>&1
    grep -q 'rendering' "$T/tty2" && bad "--quiet still shows progress" || ok
fi

# Bad output names: nothing written.
expect 2 'unknown image format' -- $G render $SMALL -o "$T/a.jpg"
absent "$T/a.jpg"
expect 1 'nodir' -- $G render $SMALL -o "$T/nodir/a.ppm"
absent "$T/nodir"
ls "$T" | grep -q 'tmp-' && bad "temporary file left behind" || ok

# A malformed scene file: one line naming file and line, exit 2, no output.
printf '[camera]\nvfov = 55\n[water]\nior = 1.x\n' >"$T/bad.ini"
expect 2 'bad\.ini:4:' -- $G render "$T/bad.ini" $SMALL -o "$T/b.ppm"
absent "$T/b.ppm"
printf '[waterr]\nior = 1.3\n' >"$T/bad2.ini"
expect 2 'bad2\.ini:1:.*unknown section' -- $G render "$T/bad2.ini" $SMALL -o "$T/b.ppm"
expect 2 'scene\.ini|nope\.ini' -- $G render "$T/nope.ini" $SMALL -o "$T/b.ppm"
expect 2 'water\.ior' -- $G render $SMALL --set water.ior=abc -o "$T/b.ppm"
expect 2 'out of range' -- $G render $SMALL --set water.ior=7 -o "$T/b.ppm"
expect 2 'size' -- $G render --size 10 -o "$T/b.ppm"
expect 2 '^grotto: --size 0x5: out of range' -- $G render --size 0x5 -o "$T/b.ppm"
expect 2 '^grotto: --size 20000x5: out of range' -- $G render --size 20000x5 -o "$T/b.ppm"
expect 2 '^grotto: --threads -1: out of range' -- $G render --threads -1 -o "$T/b.ppm"
expect 2 '^grotto: --seed x: ' -- $G render --seed x -o "$T/b.ppm"
absent "$T/b.ppm"

# An existing output survives a failed render untouched.
cp "$T/a.ppm" "$T/keep.ppm"
expect 2 'bad\.ini:4:' -- $G render "$T/bad.ini" $SMALL -o "$T/keep.ppm"
cmp -s "$T/a.ppm" "$T/keep.ppm" && ok || bad "a failed render changed the existing output"

# A malformed OBJ: names the OBJ and its line.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9001\n' >"$T/cave.obj"
printf '[cave]\nmesh = cave.obj\n' >"$T/objscene.ini"
expect 2 'cave\.obj:5:.*9001' -- $G render "$T/objscene.ini" $SMALL -o "$T/c.ppm"
absent "$T/c.ppm"
printf '[cave]\nmesh = missing.obj\n' >"$T/noobj.ini"
expect 2 'noobj\.ini:2:.*missing\.obj' -- $G render "$T/noobj.ini" $SMALL -o "$T/c.ppm"
absent "$T/c.ppm"

# A malformed PFM environment map: names the file.
printf 'PF\n4 2\n-1\n' >"$T/sky.pfm"
printf 'abc' >>"$T/sky.pfm"
printf '[sky]\nmodel = envmap\nenvmap = sky.pfm\n' >"$T/envscene.ini"
expect 2 'sky\.pfm:4:' -- $G render "$T/envscene.ini" $SMALL -o "$T/d.ppm"
absent "$T/d.ppm"

# A good PFM environment map renders.
python3 - "$T/good.pfm" <<'PY' 2>/dev/null || printf 'PF\n1 1\n-1\n\000\000\000?\000\000\000?\000\000\000?' >"$T/good.pfm"
import struct, sys
w, h = 8, 4
with open(sys.argv[1], "wb") as f:
    f.write(b"PF\n%d %d\n-1\n" % (w, h))
    for r in range(h):
        for c in range(w):
            f.write(struct.pack("<3f", 0.2 + 0.1 * r, 0.3, 0.5))
PY
printf '[sky]\nmodel = envmap\nenvmap = good.pfm\n' >"$T/goodenv.ini"
expect 0 '' -- $G render "$T/goodenv.ini" $SMALL -o "$T/e.ppm"

# scene: the printed built-in scene reads back to itself.
expect 0 '' -- $G scene
cp "$T/out" "$T/builtin.ini"
expect 0 '' -- $G scene "$T/builtin.ini"
cmp -s "$T/out" "$T/builtin.ini" && ok || bad "grotto scene does not round-trip"
expect 0 '' -- $G render "$T/builtin.ini" $SMALL -o "$T/f.ppm"
cmp -s "$T/f.ppm" "$T/a.ppm" && ok || bad "the printed scene renders differently"

# mesh: the written cave, read back as an OBJ, renders the same image.
expect 0 '' -- $G mesh -o "$T/grotto.obj"
grep -q '^f ' "$T/grotto.obj" && ok || bad "mesh writes faces"
printf '[cave]\nmesh = grotto.obj\n' >"$T/objcave.ini"
expect 0 '' -- $G render "$T/objcave.ini" $SMALL -o "$T/g.ppm"
cmp -s "$T/g.ppm" "$T/a.ppm" && ok || bad "the exported cave renders differently"
expect 2 'needs -o' -- $G mesh

# The demo scenes render.
for s in demos/*.ini; do
    expect 0 '' -- $G render "$s" $SMALL -o "$T/demo.ppm"
done

# bench: a smoke run, not a speed test (the numbers are never checked): it
# runs, prints one JSON object with the expected keys, and the BVH agrees
# with the exhaustive loop (else it exits 1).
expect 0 '' -- $G help bench
grep -q 'usage: grotto bench bvh' "$T/out" && ok || bad "help bench shows usage"
expect 2 '^grotto: unknown benchmark' -- $G bench frob
expect 2 '^grotto: --runs' -- $G bench bvh --runs 0
expect 0 '' -- $G bench bvh --quick --runs 1 --json
for k in '"bench": "bvh"' '"meshes": [' '"name": "builtin"' '"name": "rough"' '"triangles"' \
         '"build_ms"' '"bytes_per_tri"' '"a_reflection_anyhit"' '"a_reflection_closest"' \
         '"b_refracted_anyhit"' '"b_water_segments_anyhit"' '"b_air_segments_anyhit"' \
         '"c_batch_dir_anyhit"' '"mrays_1"' '"mrays_all"' '"scaling"' \
         '"ratio_exhaustive"' '"exhaustive_mismatch": 0' '"ratio_embree_1"' \
         '"closest_over_anyhit_1"' '"closest_anyhit_mismatch": 0' \
         '"closest_over_anyhit_b": null'; do
    grep -qF "$k" "$T/out" && ok || bad "bench bvh --json lacks $k"
done
[ "$(head -c 1 "$T/out")" = "{" ] && [ "$(tail -c 2 "$T/out")" = "}" ] && ok || bad "bench bvh --json is not one object"
if grep -q '"exhaustive_mismatch": [1-9]' "$T/out"; then bad "bench bvh: the BVH disagrees somewhere"; else ok; fi
# --cave picks the built-in caves; --leaf and --bins reach the build;
# --closest-b adds the closest hit on (b)'s segments, which must agree
# with the any-hit on hit or miss.
expect 0 '' -- $G bench bvh --quick --json --cave builtin --leaf 4 --bins 8 --closest-b
for k in '"closest_over_anyhit_b": {"water_1": ' '"air_all": ' '"closest_anyhit_b_mismatch": 0'; do
    grep -qF "$k" "$T/out" && ok || bad "bench bvh --closest-b --json lacks $k"
done
grep -qF '"name": "builtin"' "$T/out" && ok || bad "bench bvh --cave builtin lacks the built-in cave"
grep -qF '"name": "rough"' "$T/out" && bad "bench bvh --cave builtin ran the rough cave" || ok
if command -v python3 >/dev/null 2>&1; then
    python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$T/out" && ok || bad "bench bvh --json is not valid JSON"
fi

# grotto sh (docs/sh.md): eval prints L*L values, the first 1/(2 sqrt(pi))
expect 0 '' -- $G sh eval 3 0 1 0
if [ "$(wc -l <"$T/out")" -eq 9 ] && [ "$(head -n 1 "$T/out")" = "0.28209479177387814" ]; then ok; else bad "sh eval 3 0 1 0 printed: $(head -c 200 "$T/out")"; fi
expect 2 'zero' -- $G sh eval 3 0 0 0
# Independently computed (python3): l <= 2 closed forms of docs/sh.md in
# world coordinates at (x, y, z) = (0.6, 0, 0.8).
$G sh eval 3 0.6 0 0.8 >"$T/ev" 2>&1
python3 - "$T/ev" <<'PY' && ok || bad "sh eval 3 0.6 0 0.8 disagrees with the closed forms"
import math, sys
x, y, z = 0.6, 0.0, 0.8
c0 = 0.5 / math.sqrt(math.pi)
c1 = math.sqrt(3 / (4 * math.pi))
c2 = 0.5 * math.sqrt(15 / math.pi)
c20 = 0.25 * math.sqrt(5 / math.pi)
# SH frame (x, y, z)_sh = (x, -z, y)_world: y_lm of docs/sh.md.
sx, sy, sz = x, -z, y
want = [c0, -c1 * sy, c1 * sz, -c1 * sx,
        c2 * sx * sy, -c2 * sy * sz, c20 * (3 * sz * sz - 1), -c2 * sx * sz,
        0.5 * c2 * (sx * sx - sy * sy)]
got = [float(v) for v in open(sys.argv[1]).read().split()]
sys.exit(0 if len(got) == 9 and all(abs(a - b) < 1e-15 for a, b in zip(got, want)) else 1)
PY
expect 2 'finite' -- $G sh eval 3 nan 0 1
expect 2 'bands' -- $G sh eval 17 0 1 0
expect 2 'needs L X Y Z' -- $G sh eval 3 0 1
expect 2 'subcommand' -- $G sh
expect 2 'unknown sh subcommand' -- $G sh nope
expect 0 '' -- $G sh sky --bands 2
if [ "$(wc -l <"$T/out")" -eq 4 ] && [ "$(awk '{print NF}' "$T/out" | sort -u)" = "6" ]; then ok; else bad "sh sky --bands 2 should print 4 lines 'k l m r g b'"; fi
expect 2 'bands' -- $G sh sky --bands 0
expect 0 '' -- $G help sh
# gaunt: every nonzero C_ijk in all index orders (83 for L = 3), C_000 = 1/sqrt(4 pi)
expect 0 '' -- $G sh gaunt 3
[ "$(wc -l <"$T/out")" -eq 83 ] && ok || bad "sh gaunt 3 should print 83 lines"
[ "$(head -n 1 "$T/out")" = "0 0 0 0.28209479177387814" ] && ok || bad "sh gaunt 3 first line: $(head -n 1 "$T/out")"
expect 2 'L must be an integer' -- $G sh gaunt 0

# Waves, frames and the rasterizer (issue 5): raster and ray-cast primary
# visibility agree to the byte on a flat sea; wavy frames are the same for
# any thread count; --frames writes numbered files.
expect 0 '' -- $G render $SMALL --primary raster -o "$T/r.ppm"
cmp -s "$T/r.ppm" "$T/a.ppm" && ok || bad "raster and raycast differ on the flat sea"
expect 0 '' -- $G render $SMALL --primary raster --set waves.model=spectrum --threads 1 -o "$T/w1.ppm"
expect 0 '' -- $G render $SMALL --primary raster --set waves.model=spectrum --threads 2 -o "$T/w2.ppm"
cmp -s "$T/w1.ppm" "$T/w2.ppm" && ok || bad "wavy raster frame depends on the thread count"
cmp -s "$T/w1.ppm" "$T/r.ppm" && bad "waves change nothing" || ok
expect 0 '' -- $G render $SMALL --set waves.model=gerstner --time 1.5 -o "$T/g15.ppm"
expect 0 '' -- $G render $SMALL --set waves.model=gerstner --time 1.5 -o "$T/g15b.ppm"
cmp -s "$T/g15.ppm" "$T/g15b.ppm" && ok || bad "the same frame renders differently twice"
expect 0 '' -- $G render $SMALL --set waves.model=gerstner --frames 3:4 --fps 2 -o "$T/seq.ppm"
[ -f "$T/seq-0003.ppm" ] && [ -f "$T/seq-0004.ppm" ] && ok || bad "--frames 3:4 did not write seq-0003.ppm and seq-0004.ppm"
expect 0 '' -- $G render $SMALL --set waves.model=gerstner --frames 0:0 -o "$T/f%02d.ppm"
[ -f "$T/f00.ppm" ] && ok || bad "--frames with a %02d pattern"
expect 0 '' -- $G render $SMALL --set waves.model=gerstner --frames 3:3 --fps 2 -o "$T/t15.ppm"
cmp -s "$T/t15-0003.ppm" "$T/g15.ppm" && ok || bad "frame 3 at 2 fps is not --time 1.5"
expect 2 'primary' -- $G render --primary magic -o "$T/x.ppm"
expect 2 'frames' -- $G render --frames 5:2 -o "$T/x.ppm"
expect 2 'needs --frames' -- $G render --fps 30 -o "$T/x.ppm"
expect 2 'time' -- $G render --time abc -o "$T/x.ppm"
absent "$T/x.ppm"

# bench raster: a smoke run (numbers never checked): one JSON object with
# the expected keys, and bands of 32 rows give one band's bytes (else exit 1).
expect 0 '' -- $G bench raster --help
grep -q 'usage: grotto bench raster' "$T/out" && ok || bad "bench raster --help shows usage"
expect 2 '^grotto: --runs' -- $G bench raster --runs 0
expect 2 '^grotto: unknown argument' -- $G bench raster --frob
expect 0 '' -- $G bench raster --quick --json
for k in '"bench": "raster"' '"view": [640, 480]' '"grid": 256' '"triangles"' \
         '"transform_ms_1"' '"transform_ms_all"' '"raster_full_ms_1"' '"raster_band_ms_1"' \
         '"raster_band_ms_all"' '"frame_ms_1"' '"frame_ms_all"' '"mtris_1"' '"mtris_all"' \
         '"llvmpipe_ms"' '"ratio_llvmpipe_1"' '"waves_update_ms"' '"grid_build_ms"' \
         '"fft_us"' '"fftw_us"' '"ratio_fftw"' '"bands_match": true'; do
    grep -qF "$k" "$T/out" && ok || bad "bench raster --json lacks $k"
done
[ "$(head -c 1 "$T/out")" = "{" ] && [ "$(tail -c 2 "$T/out")" = "}" ] && ok || bad "bench raster --json is not one object"
if command -v python3 >/dev/null 2>&1; then
    python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$T/out" && ok || bad "bench raster --json is not valid JSON"
fi

# The paper's transport (render.method fast and reference) on small grids.
printf '[render]\nfloor_grid = 8 8\nvolume_grid = 8 8 3\nrays = 48\nsteps = 8\nms_grid = 8 16 6\nms_orders = 3\n' >"$T/quick.ini"
Q="$T/quick.ini --size 48x36 --quiet"
expect 0 '' -- $G render $Q -o "$T/q.ppm"
expect 0 '' -- $G render $Q --threads 1 -o "$T/q1.ppm"
cmp -s "$T/q.ppm" "$T/q1.ppm" && ok || bad "fast: 1 thread and all threads differ"
expect 0 '' -- $G render $Q --primary raycast -o "$T/qc.ppm"
cmp -s "$T/q.ppm" "$T/qc.ppm" && ok || bad "fast: raster and raycast differ on a flat sea"
expect 0 '' -- $G render $Q --method reference --spp 4 -o "$T/qr.ppm"
expect 0 '' -- $G render $Q --method reference --spp 4 --threads 1 -o "$T/qr1.ppm"
cmp -s "$T/qr.ppm" "$T/qr1.ppm" && ok || bad "reference: 1 thread and all threads differ"
cmp -s "$T/q.ppm" "$T/qr.ppm" && bad "reference and fast give the same bytes" || ok
expect 0 '' -- $G render $Q --set render.sun_visibility=grid -o "$T/qg.ppm"
expect 0 '' -- $G render $Q --set render.interface=paper --set render.occlusion=above_water \
    --set render.occluded_reflection=black --set render.scatter_sky=triple -o "$T/qp.ppm"
cmp -s "$T/q.ppm" "$T/qp.ppm" && bad "the paper's options change nothing" || ok
for a in beauty reflection transmission floor-sun floor-sky scatter-sun scatter-sky \
         transmission-sun transmission-sky rock water-mask multiple; do
    expect 0 '' -- $G render $Q --aov $a -o "$T/aov-$a.pfm"
done
# Multiple scattering: nothing with single, light with multiple, in both
# methods (the reference's paths, the fast path's photons).
nonzero_pfm() { python3 -c "import struct,sys;b=open(sys.argv[1],'rb').read();h=b.split(b'\n',3);w,hh=map(int,h[1].split());v=struct.unpack(('<' if float(h[2])<0 else '>')+'%df'%(3*w*hh),h[3][:12*w*hh]);sys.exit(0 if max(v)>0 else 1)" "$1"; }
if command -v python3 >/dev/null 2>&1; then
    nonzero_pfm "$T/aov-multiple.pfm" && ok || bad "--aov multiple is black with the default (multiple) scattering"
    expect 0 '' -- $G render $Q --set render.scattering=single --aov multiple -o "$T/aov-multiple1.pfm"
    nonzero_pfm "$T/aov-multiple1.pfm" && bad "--aov multiple is not black with single scattering" || ok
    expect 0 '' -- $G render $Q --set render.scattering=multiple --method reference --spp 4 \
        --aov multiple -o "$T/ms-ref.pfm"
    nonzero_pfm "$T/ms-ref.pfm" && ok || bad "the reference's multiple scattering is black"
    expect 0 '' -- $G render $Q --set render.scattering=multiple --set render.ms_grid="8 16 6" --set render.ms_orders=3 \
        --aov multiple -o "$T/ms-fast.pfm"
    nonzero_pfm "$T/ms-fast.pfm" && ok || bad "the fast path's multiple scattering is black"
fi
expect 2 '^grotto: .*render.scattering.*single, multiple' -- $G render $Q --set render.scattering=glow \
    -o "$T/x.ppm"
expect 0 '' -- $G render $Q --aov beauty -o "$T/qb.ppm"
cmp -s "$T/q.ppm" "$T/qb.ppm" && ok || bad "--aov beauty is not the image"
expect 2 '^grotto: --aov .glow.: expected' -- $G render $Q --aov glow -o "$T/x.ppm"
expect 2 '^grotto: --method magic: unknown value' -- $G render $Q --method magic -o "$T/x.ppm"
expect 2 '^grotto: --spp 0: out of range' -- $G render $Q --spp 0 -o "$T/x.ppm"
expect 2 'render.extent' -- $G render $Q --set 'render.extent=1 2 1 3' -o "$T/x.ppm"
expect 2 'volume_grid: .* floats .* more than the limit' -- $G render $Q \
    --set 'render.volume_grid=1024 1024 1024' -o "$T/x.ppm"
absent "$T/x.ppm"
# The cache: written, reused (no precompute shown on a terminal), and a
# damaged, truncated, foreign or stale one recomputed with a notice; the
# image is the same bytes every time.
C="$T/fields.cache"
expect 0 '' -- $G render $Q --cache "$C" -o "$T/c1.ppm"
[ -s "$C" ] && ok || bad "--cache wrote no file"
cmp -s "$T/c1.ppm" "$T/q.ppm" && ok || bad "--cache changed the image"
if command -v script >/dev/null 2>&1; then
    script -qec "$G render $T/quick.ini --size 48x36 --cache $C -o $T/c2.ppm" "$T/tty3" >/dev/null 2>&1
    grep -q 'precompute' "$T/tty3" && bad "a valid cache was not reused" || ok
    cmp -s "$T/c2.ppm" "$T/q.ppm" && ok || bad "the image from the cache differs"
    script -qec "$G render $T/quick.ini --size 48x36 -o $T/c2.ppm" "$T/tty4" >/dev/null 2>&1
    grep -q 'precompute' "$T/tty4" && ok || bad "no precompute progress without a cache"
fi
cp "$C" "$T/good.cache"
n=$(wc -c <"$C")
printf 'x' | dd of="$C" bs=1 seek=$((n / 2)) conv=notrunc 2>/dev/null
expect 0 '' -- $G render $Q --cache "$C" -o "$T/c3.ppm"
grep -q '^grotto: .*fields.cache.*recomputing$' "$T/err" && ok || bad "a damaged cache gave no notice"
[ "$(wc -l <"$T/err")" -eq 1 ] && ok || bad "the notice is not one line"
cmp -s "$T/c3.ppm" "$T/q.ppm" && ok || bad "a damaged cache changed the image"
cmp -s "$C" "$T/good.cache" && ok || bad "a damaged cache was not rewritten"
head -c 100 "$T/good.cache" >"$C"
expect 0 '' -- $G render $Q --cache "$C" -o "$T/c4.ppm"
grep -q 'recomputing' "$T/err" && ok || bad "a truncated cache gave no notice"
printf 'P6\n1 1\n255\nabc' >"$C"
expect 0 '' -- $G render $Q --cache "$C" -o "$T/c5.ppm"
grep -q 'recomputing' "$T/err" && ok || bad "a foreign cache gave no notice"
[ "$(head -c 2 "$C")" = "P6" ] && ok || bad "a foreign file was overwritten"
cp "$T/good.cache" "$C"
expect 0 '' -- $G render $Q --cache "$C" --set water.depth=12 -o "$T/c6.ppm"
grep -q 'recomputing' "$T/err" && ok || bad "a stale cache gave no notice"
expect 0 '' -- $G render $Q --cache "$C" --set water.depth=12 -o "$T/c7.ppm"
[ -s "$T/err" ] && bad "the rewritten cache was not reused silently" || ok
cmp -s "$T/c6.ppm" "$T/c7.ppm" && ok || bad "the stale-then-rewritten cache changed the image"
# The sky does not enter the fields: another sky reuses them silently.
expect 0 '' -- $G render $Q --cache "$C" --set water.depth=12 --set sky.model=constant -o "$T/c8.ppm"
[ -s "$T/err" ] && bad "a new sky invalidated the cache" || ok
# An animation in shards: two processes render disjoint --frames ranges at
# once, sharing one cache file that neither has yet (both precompute and
# write it: a temporary name, then rename, so a reader never sees half a
# file), and give the bytes of one sequential run; a third process then
# reuses the cache silently. A numeric exposure: auto would be computed on
# each shard's first frame (README, "Rendering an animation in shards").
SH="$T/quick.ini --size 48x36 --quiet --set waves.model=gerstner --set image.exposure=2"
SC="$T/shard.cache"
$G render $SH --frames 0:3 -o "$T/seqall.ppm" >/dev/null 2>&1
$G render $SH --cache "$SC" --frames 0:1 -o "$T/shard.ppm" >"$T/sh1.err" 2>&1 &
p1=$!
$G render $SH --cache "$SC" --frames 2:3 -o "$T/shard.ppm" >"$T/sh2.err" 2>&1 &
p2=$!
wait $p1 && wait $p2 && ok || bad "a shard failed: $(cat "$T/sh1.err" "$T/sh2.err")"
for f in 0000 0001 0002 0003; do
    cmp -s "$T/seqall-$f.ppm" "$T/shard-$f.ppm" && ok || bad "shard frame $f differs from the sequential run"
done
expect 0 '' -- $G render $SH --cache "$SC" --frames 1:1 -o "$T/again.ppm"
[ -s "$T/err" ] && bad "the shards' shared cache was not reused silently: $(cat "$T/err")" || ok
cmp -s "$T/again-0001.ppm" "$T/seqall-0001.ppm" && ok || bad "the shared cache changed frame 1"
ls "$T" | grep -q 'shard.cache.tmp' && bad "a shard left a temporary cache file" || ok
# The reference never reads the fields: it runs no precompute, so it
# neither writes a cache nor shows the precompute's progress.
expect 0 '' -- $G render $Q --method reference --spp 4 --cache "$T/ref.cache" -o "$T/r1.ppm"
absent "$T/ref.cache"
if command -v script >/dev/null 2>&1; then
    script -qec "$G render $T/quick.ini --size 48x36 --method reference --spp 4 -o $T/r2.ppm" \
        "$T/tty5" >/dev/null 2>&1
    grep -q 'precompute' "$T/tty5" && bad "--method reference ran the precompute" || ok
fi

# Pixels are areas (--samples S, render.samples): a pixel is the mean of
# S x S samples at the centres of its sub-cells, which are the pixels of
# the image S times as wide and as tall, with that image's camera rays and
# random keys (the reference's too), so --samples S is the larger image
# averaged in S x S blocks. samples_case renders both; box_check then
# compares each small image with its big one's block means taken in the
# renderer's order (sub-row outer, sub-column inner; the float sum divided
# by S * S) in float32, emulated in python by rounding through struct
# after every operation (a double holds a sum or a quotient of two floats
# well enough that rounding it to float gives the float operation's
# result: 53 >= 2 x 24 + 2 bits). So the tolerance is 0: every value must
# have the same bits. SAMPLES_SHOW=1 also prints how far the values are
# from the float64 means (the float rounding of the sum). In float
# arithmetic: the integer path's means are rounded integers (test_fixed
# and the fixed goldens cover them), and this holds in FIXED=1 builds too.
: >"$T/cases"
# samples_case NAME S "SMALL OPTIONS" "BIG OPTIONS" "COMMON OPTIONS"
samples_case() {
    # render.transmission_tol's neighbours' means run on the pixel grid at
    # S = 1 only (docs/scene.md), so the larger image marches every pixel
    # shellcheck disable=SC2086
    if $G render $5 $3 --arithmetic float --samples $2 -o "$T/ss-$1.pfm" 2>"$T/err" &&
        $G render $5 $4 --arithmetic float --set render.transmission_tol=0 -o "$T/sb-$1.pfm" 2>>"$T/err"; then
        echo "$1 $2 $T/sb-$1.pfm $T/ss-$1.pfm" >>"$T/cases"
    else
        bad "--samples $2 ($1): $(head -c 300 "$T/err")"
    fi
}
FL="--quiet --method first_light"
samples_case fl-raster 4 "--size 12x9" "--size 48x36" "$FL --set waves.model=spectrum"
samples_case fl-raycast 4 "--size 12x9" "--size 48x36" "$FL --set waves.model=gerstner --primary raycast"
samples_case fl-16 16 "--size 3x2" "--size 48x32" "$FL"
samples_case fast-raster 4 "--size 12x9" "--size 48x36" "$T/quick.ini --quiet"
samples_case fast-raycast 3 "--size 16x12" "--size 48x36" "$T/quick.ini --quiet --primary raycast"
samples_case fast-waves 3 "--size 16x12" "--size 48x36" "$T/quick.ini --quiet --set waves.model=spectrum --time 2"
samples_case ref-raster 4 "--size 12x9" "--size 48x36" "$T/quick.ini --quiet --method reference --spp 4"
samples_case ref-raycast 2 "--size 12x9" "--size 24x18" "$T/quick.ini --quiet --method reference --spp 4 --primary raycast"
for a in transmission floor-sky reflection water-mask; do
    samples_case "aov-$a" 4 "--size 12x9" "--size 48x36" "$T/quick.ini --quiet --aov $a"
done
python3 - "$T/cases" >"$T/box" <<'PY'
import os, struct, sys
def pfm(path):
    data = open(path, "rb").read()
    magic, size, scale, px = data.split(b"\n", 3)
    w, h = map(int, size.split())
    assert magic == b"PF" and float(scale) < 0
    v = struct.unpack("<%df" % (3 * w * h), px[:12 * w * h])
    return w, h, [v[3 * w * (h - 1 - r):3 * w * (h - r)] for r in range(h)]  # top row first
def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]
def check(bigf, smallf, s):
    bw, bh, big = pfm(bigf)
    w, h, small = pfm(smallf)
    if (bw, bh) != (s * w, s * h):
        return "sizes %dx%d and %dx%d" % (bw, bh, w, h)
    differ, dabs, drel, nonzero = 0, 0.0, 0.0, 0
    for y in range(h):
        for x in range(w):
            for c in range(3):
                vals = [big[s * y + i // s][3 * (s * x + i % s) + c] for i in range(s * s)]
                acc = vals[0]
                for v in vals[1:]:
                    acc = f32(acc + v)
                mean = f32(acc / (s * s)) if s > 1 else acc
                got = small[y][3 * x + c]
                differ += struct.pack("<f", got) != struct.pack("<f", mean)
                nonzero += got != 0
                m64 = sum(vals) / (s * s)
                dabs = max(dabs, abs(got - m64))
                if m64 != 0:
                    drel = max(drel, abs(got - m64) / abs(m64))
    if os.environ.get("SAMPLES_SHOW"):
        sys.stderr.write("samples %d: %d of %d values differ; from the float64 means max abs "
                         "%.3g, max rel %.3g\n" % (s, differ, 3 * w * h, dabs, drel))
    if differ:
        return "%d of %d values are not the block means" % (differ, 3 * w * h)
    if nonzero == 0:
        return "an image of zeros proves nothing"
    return ""
for line in open(sys.argv[1]):
    name, s, bigf, smallf = line.split()
    why = check(bigf, smallf, int(s))
    print("%s %s" % (name, why or "ok"))
PY
[ "$(wc -l <"$T/box")" -eq "$(wc -l <"$T/cases")" ] && ok || bad "box_check did not run: $(cat "$T/box")"
while read -r name why; do
    [ "$why" = ok ] && ok || bad "--samples ($name) is not the larger image averaged: $why"
done <"$T/box"
# S = 1 is the image of before (the golden images check the bytes too).
expect 0 '' -- $G render $Q --samples 1 -o "$T/s1.ppm"
cmp -s "$T/s1.ppm" "$T/q.ppm" && ok || bad "--samples 1 changed the image"
expect 0 '' -- $G render $SMALL --set render.samples=1 -o "$T/s1c.ppm"
cmp -s "$T/s1c.ppm" "$T/a.ppm" && ok || bad "render.samples=1 changed the ray-cast image"
# Any thread count, the same bytes.
for p in raster raycast; do
    expect 0 '' -- $G render $Q --samples 3 --primary $p --set waves.model=spectrum --threads 1 -o "$T/st1.ppm"
    expect 0 '' -- $G render $Q --samples 3 --primary $p --set waves.model=spectrum --threads 2 -o "$T/st2.ppm"
    cmp -s "$T/st1.ppm" "$T/st2.ppm" && ok || bad "--samples 3 --primary $p: 1 and 2 threads differ"
done
cmp -s "$T/st1.ppm" "$T/q.ppm" && bad "--samples 3 changed nothing" || ok
# 8-bit output is tone mapped from the mean of linear radiance: the PPM is
# the tone map of the PFM's values (computed here in double; gr_powf may
# put a value on the other side of a rounding boundary, hence 1 code).
expect 0 '' -- $G render $Q --samples 4 --set image.exposure=2 -o "$T/tm.ppm"
expect 0 '' -- $G render $Q --samples 4 -o "$T/tm.pfm"
python3 - "$T/tm.ppm" "$T/tm.pfm" <<'PY' && ok || bad "--samples 4: the PPM is not the tone map of the averaged radiance"
import struct, sys
ppm = open(sys.argv[1], "rb").read()
pfm = open(sys.argv[2], "rb").read()
magic, size, scale, px = pfm.split(b"\n", 3)
w, h = map(int, size.split())
v = struct.unpack("<%df" % (3 * w * h), px[:12 * w * h])
codes = ppm[len(ppm) - 3 * w * h:]
worst = 0
for r in range(h):
    for i in range(3 * w):
        x = v[3 * w * (h - 1 - r) + i] * 4.0  # exposure 2 stops
        x = min(max(x, 0.0), 1.0)
        y = 12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055
        worst = max(worst, abs(int(y * 255 + 0.5) - codes[3 * w * r + i]))
sys.exit(0 if worst <= 1 else 1)
PY
# The option and the key: range, printed by grotto scene, read back.
expect 2 '^grotto: --samples 0: out of range \[1, 16\]$' -- $G render $SMALL --samples 0 -o "$T/x.ppm"
expect 2 '^grotto: --samples 17: out of range \[1, 16\]$' -- $G render $SMALL --samples 17 -o "$T/x.ppm"
expect 2 "^grotto: --samples x: 'x' is not an integer$" -- $G render $SMALL --samples x -o "$T/x.ppm"
expect 2 '^grotto: --set render.samples=99: out of range \[1, 16\]$' -- $G render $SMALL --set render.samples=99 -o "$T/x.ppm"
expect 2 '^grotto: render.samples = 16: the rasterizer.s sample grid, 32000 x 1600, is over 16384 a side' -- \
    $G render $SMALL --size 2000x100 --samples 16 -o "$T/x.ppm"
absent "$T/x.ppm"
# The ray caster has no such limit: 17600 x 16 samples.
expect 0 '' -- $G render $SMALL --size 1100x1 --samples 16 --primary raycast -o "$T/wide.ppm"
expect 0 '' -- $G scene
grep -qx 'samples = 1' "$T/out" && ok || bad "grotto scene does not print samples = 1"
expect 0 '' -- $G scene --set render.samples=5
grep -qx 'samples = 5' "$T/out" && ok || bad "grotto scene does not print samples = 5"
cp "$T/out" "$T/s5.ini"
expect 0 '' -- $G scene "$T/s5.ini"
cmp -s "$T/out" "$T/s5.ini" && ok || bad "render.samples does not round-trip"
expect 0 '' -- $G help render
grep -q -- '--samples S' "$T/out" && ok || bad "help render does not show --samples"

# Exposure (docs/scene.md, image.exposure and image.tone). exposure.py is
# the documented rule written again in python (double, libm): the auto
# exposure of a PFM, and the tone map of a PFM at given stops compared with
# a PPM (at most 1 code apart: gr_powf and gr_log may put a value on the
# other side of a rounding boundary).
cat >"$T/exposure.py" <<'PY'
import math, struct, sys
def pfm(path):
    data = open(path, "rb").read()
    magic, size, scale, px = data.split(b"\n", 3)
    w, h = map(int, size.split())
    v = struct.unpack("<%df" % (3 * w * h), px[:12 * w * h])
    return w, h, [x for r in range(h) for x in v[3 * w * (h - 1 - r):3 * w * (h - r)]]  # top row first
def auto(path):
    w, h, v = pfm(path)
    logs = []
    for i in range(w * h):
        p = v[3 * i:3 * i + 3]
        if not all(math.isfinite(c) for c in p):
            continue
        y = 0.2126 * max(p[0], 0.0) + 0.7152 * max(p[1], 0.0) + 0.0722 * max(p[2], 0.0)
        if y > 0:
            logs.append(math.log(y))
    s = math.log2(0.18) - sum(logs) / len(logs) / math.log(2) if logs else 0.0
    return min(max(s, -64.0), 64.0)
def curve(x, tone):
    if not x > 0:
        return 0.0
    if tone == "filmic" and x > 0.5:
        if x >= 16:
            return 1.0
        t, c = (x - 0.5) / 0.5, (16 - 0.5) / 0.5
        x = 0.5 + 0.5 * t * (1 + t / (c * c)) / (1 + t)
    return min(x, 1.0)
def worst(ppmf, pfmf, stops, tone):
    w, h, v = pfm(pfmf)
    codes = open(ppmf, "rb").read()[-3 * w * h:]
    k = 2.0 ** stops
    m = 0
    for i in range(3 * w * h):
        x = curve(v[i] * k, tone)
        y = 12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055
        m = max(m, abs(int(y * 255 + 0.5) - codes[i]))
    return m
cmd = sys.argv[1]
if cmd == "auto":
    print("%.9g" % auto(sys.argv[2]))
else:  # worst PPM PFM STOPS TONE
    print(worst(sys.argv[2], sys.argv[3], float(sys.argv[4]), sys.argv[5]))
PY
X="python3 $T/exposure.py"
# The default is auto, and a scene prints it back; a number is kept.
expect 0 '' -- $G scene
grep -qx 'exposure = auto' "$T/out" && ok || bad "grotto scene does not print exposure = auto"
grep -qx 'tone = clamp' "$T/out" && ok || bad "grotto scene does not print tone = clamp"
expect 0 '' -- $G scene --set image.exposure=-1.5 --set image.tone=filmic
grep -qx 'exposure = -1.5' "$T/out" && ok || bad "grotto scene does not print exposure = -1.5"
grep -qx 'tone = filmic' "$T/out" && ok || bad "grotto scene does not print tone = filmic"
cp "$T/out" "$T/ex.ini"
expect 0 '' -- $G scene "$T/ex.ini" --set image.exposure=auto
grep -qx 'exposure = auto' "$T/out" && ok || bad "--set image.exposure=auto does not print auto"
expect 2 "^grotto: --set image.exposure=bright: 'bright' is not auto or a number of stops in \[-64, 64\]$" -- \
    $G scene --set image.exposure=bright
expect 2 "^grotto: --set image.tone=x: unknown value 'x' \(known: clamp, filmic\)$" -- $G scene --set image.tone=x
# PFM output is unscaled radiance whatever the exposure and the tone.
expect 0 '' -- $G render $SMALL -o "$T/ea.pfm"
expect 0 '' -- $G render $SMALL --set image.exposure=5 --set image.tone=filmic -o "$T/e5.pfm"
cmp -s "$T/ea.pfm" "$T/e5.pfm" && ok || bad "the exposure or the tone changed a PFM"
# auto: the PPM is the PFM's tone map at the stops of the documented rule;
# the same bytes for any thread count; a numeric exposure of those stops
# is another image only through rounding (not checked), 2 stops is not it.
expect 0 '' -- $G render $SMALL --threads 1 -o "$T/ea.ppm"
expect 0 '' -- $G render $SMALL --threads 2 -o "$T/ea2.ppm"
cmp -s "$T/ea.ppm" "$T/ea2.ppm" && ok || bad "auto exposure: 1 and 2 threads differ"
sa=$($X auto "$T/ea.pfm")
[ "$($X worst "$T/ea.ppm" "$T/ea.pfm" "$sa" clamp)" -le 1 ] && ok ||
    bad "auto exposure: the PPM is not the PFM at $sa stops"
[ "$($X worst "$T/ea.ppm" "$T/ea.pfm" 2 clamp)" -gt 1 ] && ok ||
    bad "auto exposure ($sa stops) gives the image of 2 stops"
# filmic: the PPM is the PFM through the shoulder (7 stops: the entrance
# and the vault's highlights are far above the knee, so clamp differs).
expect 0 '' -- $G render $SMALL --set image.exposure=7 --set image.tone=filmic -o "$T/ef.ppm"
[ "$($X worst "$T/ef.ppm" "$T/ea.pfm" 7 filmic)" -le 1 ] && ok || bad "filmic: the PPM is not the PFM's tone map"
[ "$($X worst "$T/ef.ppm" "$T/ea.pfm" 7 clamp)" -gt 1 ] && ok || bad "filmic at 7 stops is clamp"
# An animation is exposed once, on its first frame: with waves 2 m high
# the two frames' own auto exposures are a stop apart, and frame 1 of
# --frames 0:1 has frame 0's (frame 1 rendered alone has its own).
WAVY="demos/open-sea.ini --size 48x36 --quiet --method first_light --set waves.model=gerstner --set waves.gerstner=180,30,2,0.5,0 --fps 0.45"
expect 0 '' -- $G render $WAVY --frames 0:1 -o "$T/an.pfm"
expect 0 '' -- $G render $WAVY --frames 0:1 -o "$T/an.ppm"
expect 0 '' -- $G render $WAVY --frames 1:1 -o "$T/one.ppm"
s0=$($X auto "$T/an-0000.pfm")
s1=$($X auto "$T/an-0001.pfm")
python3 -c "import sys; sys.exit(0 if abs($s0 - $s1) > 0.5 else 1)" && ok ||
    bad "the wavy frames' exposures ($s0, $s1) are too close to tell apart"
[ "$($X worst "$T/an-0000.ppm" "$T/an-0000.pfm" "$s0" clamp)" -le 1 ] && ok || bad "frame 0 is not at its auto exposure $s0"
[ "$($X worst "$T/an-0001.ppm" "$T/an-0001.pfm" "$s0" clamp)" -le 1 ] && ok ||
    bad "frame 1 of --frames 0:1 is not at frame 0's exposure $s0"
[ "$($X worst "$T/one-0001.ppm" "$T/an-0001.pfm" "$s1" clamp)" -le 1 ] && ok ||
    bad "frame 1 alone is not at its own exposure $s1"
cmp -s "$T/one-0001.ppm" "$T/an-0001.ppm" && bad "--frames 0:1 re-exposed frame 1" || ok
# The water mask is written as it is (0 or 1), not at middle grey.
expect 0 '' -- $G render $SMALL --aov water-mask -o "$T/wm.ppm"
python3 -c 'import sys; d = open(sys.argv[1], "rb").read(); sys.exit(0 if sorted(set(d[-3 * 48 * 36:])) == [0, 255] else 1)' \
    "$T/wm.ppm" && ok || bad "--aov water-mask with auto exposure is not 0 and 255"

# --stats: key=value lines on stdout after the image, the settings and the
# times; the image itself unchanged.
expect 0 '' -- $G render $Q --stats -o "$T/st.ppm"
for k in threads= width=48 height=36 method=fast scattering=multiple precompute_s= frame_ms= \
         raster_cpu_ms= shade_cpu_ms= write_ms= peak_rss_bytes= frames=1; do
    grep -q "^$k" "$T/out" && ok || bad "--stats lacks $k"
done
cmp -s "$T/st.ppm" "$T/q.ppm" && ok || bad "--stats changed the image"
# bench paper: its help, and a bad argument (the run itself takes 20-40 s:
# not here).
expect 0 '' -- $G bench paper --help
grep -q 'usage: grotto bench paper' "$T/out" && ok || bad "bench paper --help shows usage"
expect 2 '^grotto: unknown argument' -- $G bench paper --frob
expect 2 '^grotto: --runs' -- $G bench paper --runs 0
# bench transport: a smoke run (numbers never checked): one JSON object.
expect 0 '' -- $G bench transport --help
grep -q 'usage: grotto bench transport' "$T/out" && ok || bad "bench transport --help shows usage"
expect 2 '^grotto: --spp' -- $G bench transport --spp 0
expect 0 '' -- $G bench transport --quick --json --set render.scattering=single
for k in '"bench": "transport"' '"precompute_s_1"' '"frame_s_all"' '"rrmse_fast"' '"reference_noise"' \
         '"scatter-sky"' '"floor-sun"'; do
    grep -qF "$k" "$T/out" && ok || bad "bench transport --json lacks $k"
done
if command -v python3 >/dev/null 2>&1; then
    python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$T/out" && ok || bad "bench transport --json is not valid JSON"
fi
# The failure catalogue (docs/limits.md): no scene of tests/scenes/ gives
# NaN, infinity or negative radiance, by either method, with single or
# multiple scattering (32x24, small precompute: finiteness, not accuracy).
# grotto's PFM is little-endian (scale -1); od reads the host's order
# unless told (GNU od; others on a little-endian host read it right).
OD_LE="od --endian=little"
$OD_LE -An </dev/null >/dev/null 2>&1 || OD_LE=od
pfm_sane() {
    hl=$(head -n 3 "$1" | wc -c)
    tail -c +$((hl + 1)) "$1" | $OD_LE -An -v -f | awk '
        { for (i = 1; i <= NF; i++) { v = tolower($i); if (v ~ /nan|inf/ || v + 0 < 0) bad++ } }
        END { exit bad > 0 }'
}
printf 'PF\n1 1\n-1.0\n' >"$T/nan.pfm"
printf '\000\000\300\177\000\000\000\000\000\000\000\000' >>"$T/nan.pfm"
pfm_sane "$T/nan.pfm" && bad "pfm_sane passes a NaN" || ok
printf 'PF\n1 1\n-1.0\n' >"$T/neg.pfm"
printf '\000\000\000\000\000\000\200\277\000\000\000\000' >>"$T/neg.pfm"
pfm_sane "$T/neg.pfm" && bad "pfm_sane passes a negative value" || ok
for sc in tests/scenes/*.ini; do
    for m in "--method fast --set render.rays=64" "--method reference --spp 4"; do
        for ms in single multiple; do
            expect 0 '' -- $G render "$sc" --size 32x24 $m --set render.scattering=$ms \
                $MSQ --quiet -o "$T/lim.pfm"
            pfm_sane "$T/lim.pfm" && ok || bad "$sc ($m, $ms): NaN, infinity or negative radiance"
        done
    done
done

# Settings known to fail get a notice (and still render); the defaults none.
expect 0 '' -- $G render tests/scenes/deep-few-levels.ini --size 16x12 --set render.rays=16 $MSQ \
    --quiet -o "$T/adv.png"
grep -q '^grotto: notice: render.volume_grid: 2 depth levels over 120 m' "$T/err" && ok ||
    bad "deep water with 2 levels gives no notice: $(cat "$T/err")"
expect 0 '' -- $G render --size 16x12 --set render.rays=16 $MSQ --quiet -o "$T/adv.png"
[ ! -s "$T/err" ] && ok || bad "the default render prints on stderr: $(cat "$T/err")"

# bench pareto: a smoke run over the four default scenes (numbers never
# checked): a CSV row a setting, two SVG charts a scene, the reference
# cached (the second run reads it), and the Pareto flags true to the CSV's
# own numbers (no flagged point is dominated by another of its scene).
expect 0 '' -- $G bench pareto --help
grep -q 'usage: grotto bench pareto' "$T/out" && ok || bad "bench pareto --help shows usage"
expect 2 '^grotto: --ref-spp' -- $G bench pareto --ref-spp 0
expect 2 '^grotto: unknown argument' -- $G bench pareto --frob
: >"$T/afile"
expect 2 '^grotto: --out: the directory cannot be made' -- $G bench pareto --quick --out "$T/afile/sub"
expect 0 '' -- $G bench pareto --quick --out "$T/pareto" --cache "$T/pcache" --set render.scattering=single
[ "$(grep -c . "$T/pareto/pareto.csv")" -eq 25 ] && ok || bad "bench pareto: the CSV has not 24 rows and a header"
for sc in builtin paper open-sea underwater-opening; do
    for c in pareto-$sc-frame pareto-$sc-total convergence-$sc; do
        f="$T/pareto/$c.svg"
        head -c 5 "$f" 2>/dev/null | grep -q '<?xml' && tail -c 8 "$f" | grep -q '</svg>' && ok ||
            bad "bench pareto: $f is not a whole SVG"
    done
done
[ "$(ls "$T/pcache" | grep -c '^ref-.*\.cache$')" -eq 4 ] && ok || bad "bench pareto: not one cached reference a scene"
cp "$T/pareto/pareto.csv" "$T/pareto1.csv"
expect 0 '' -- $G bench pareto --quick --out "$T/pareto" --cache "$T/pcache" --set render.scattering=single
[ "$(ls "$T/pcache" | grep -c '^ref-')" -eq 4 ] && ok || bad "bench pareto: a rerun made new references"
cut -d, -f6- "$T/pareto1.csv" | sed 's/,[01],[01]$//' >"$T/e1"
cut -d, -f6- "$T/pareto/pareto.csv" | sed 's/,[01],[01]$//' >"$T/e2"
cmp -s "$T/e1" "$T/e2" && ok || bad "bench pareto: the errors differ between two runs on one cached reference"
awk -F, 'NR > 1 { n++; sc[n] = $1; t[n] = $5; e[n] = $10; f[n] = $(NF - 1) }
    END { for (i = 1; i <= n; i++) if (f[i] == 1) for (j = 1; j <= n; j++)
              if (j != i && sc[j] == sc[i] && t[j] > 0 && e[j] > 0 && t[j] <= t[i] && e[j] <= e[i] &&
                  (t[j] < t[i] || e[j] < e[i])) bad = 1
          exit bad }' "$T/pareto/pareto.csv" && ok || bad "bench pareto: a point on the front is dominated"
# With the glow the sweep adds the multiple-scattering knobs and single
# scattering as a point; without it (the default above) it does not.
grep -q ',scattering,' "$T/pareto/pareto.csv" && bad "bench pareto: single-scattering scenes swept the glow's knobs" || ok
expect 0 '' -- $G bench pareto builtin --quick --out "$T/pglow" --cache "$T/pcache" --set render.scattering=multiple $MSQ
[ "$(grep -c . "$T/pglow/pareto.csv")" -eq 9 ] && ok || bad "bench pareto: the glow's CSV has not 8 rows and a header"
grep -q '^builtin,scattering,single,' "$T/pglow/pareto.csv" && grep -q '^builtin,MS grid,MS 4x8x4,' "$T/pglow/pareto.csv" \
    && ok || bad "bench pareto: the glow's sweep lacks single scattering or the MS grid"

# --quality auto: its options, and the pilot's choice on the open sea (no
# cave: 2 x 2 grids) and where no level meets the target (the finest, said
# so); the choice is deterministic (two runs, the same bytes).
expect 2 "quality 'best': expected auto or manual" -- $G render $SMALL --quality best -o "$T/q.ppm"
expect 2 'max-error needs --quality auto' -- $G render $SMALL --max-error 0.05 -o "$T/q.ppm"
expect 2 "max-error '0': expected a relative error" -- $G render $SMALL --quality auto --max-error 0 -o "$T/q.ppm"
expect 2 'quality auto chooses the fast path' -- $G render $SMALL --quality auto -o "$T/q.ppm"
QS="demos/open-sea.ini --size 32x24 --quiet --set render.scattering=single --quality auto"
expect 0 '' -- $G render $QS --max-error 0.05 --stats -o "$T/q1.ppm"
grep -qx 'quality_met=1' "$T/out" && grep -qx 'floor_grid=2 2' "$T/out" && grep -q '^volume_grid=2 2 ' "$T/out" &&
    awk -F= '$1 == "quality_expected_error" { exit !($2 <= 0.05) }' "$T/out" && ok ||
    bad "quality auto: the open sea should meet 0.05 on 2x2 grids: $(grep '^quality\|_grid=' "$T/out" | tr '\n' ' ')"
expect 0 '' -- $G render $QS --max-error 0.05 -o "$T/q2.ppm"
cmp -s "$T/q1.ppm" "$T/q2.ppm" && ok || bad "quality auto: two runs differ"
expect 0 '' -- $G render $QS --max-error 1e-9 --stats -o "$T/q3.ppm"
grep -qx 'quality_met=0' "$T/out" && grep -qx 'quality_level=5' "$T/out" && grep -qx 'steps=32' "$T/out" && ok ||
    bad "quality auto: an unreachable target should take the finest level: $(grep '^quality' "$T/out" | tr '\n' ' ')"

echo "cli: $pass passed, $failed failed"
[ "$failed" -eq 0 ]
