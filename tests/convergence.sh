#!/bin/sh
# Each precompute knob's error falls as the knob grows (docs/limits.md,
# Convergence): `grotto bench pareto` sweeps every knob from the scene's own
# settings on the built-in grotto and two hard scenes of the catalogue
# (underwater-opening: light only through an opening under the water;
# turbid-water: a mean free path below the grids' spacing), and for every
# ordered knob the error of the part it drives (its column knob_part) at
# the largest setting tried must be at most MARGIN times the error at the
# smallest. The reference's spp is a knob too: its error against the
# converged reference must fall.
#
# The sweep runs at 64x48 with a 2048-spp reference and M = 384 as the
# scenes' base (the M series sets its own), with single scattering (the
# knobs are the paper's precompute's; behind underwater-opening's small
# opening the reference's multiple scattering is heavy-tailed, and its
# 2048-spp ruler is not converged there), so the whole check takes about
# a minute; CONV_CSV=FILE checks a CSV made already instead (the committed
# docs/img/convergence.csv of the full-size run, say).
set -u
BUILD=${BUILD:-build}
RUN=${RUN:-}
MARGIN=${MARGIN:-0.8}
REF_SPP=${REF_SPP:-2048}
G="$RUN $(pwd)/$BUILD/grotto"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
csv=${CONV_CSV:-}
if [ -z "$csv" ]; then
    if ! $G bench pareto builtin tests/scenes/underwater-opening.ini tests/scenes/turbid-water.ini \
        --size 64x48 --ref-spp 2048 --runs 1 --set render.rays=384 --set render.scattering=single \
        --out "$T/out" \
        --cache "$T/cache" >"$T/log" 2>&1; then
        echo "convergence: FAIL: bench pareto failed: $(tail -n 3 "$T/log")"
        exit 1
    fi
    csv="$T/out/pareto.csv"
fi
# Per scene and ordered series: the first row is the smallest setting, the
# last the largest (the sweep's order); the column err_<knob_part>.
# A part that is zero in a scene (no sun reaches underwater-opening's
# water) has nothing to converge: "n/a". A knob whose smallest setting is
# already within twice the reference's own noise of that part (its largest
# reference point's error scaled by sqrt(spp / REF_SPP)) is "at the noise".
# The volume levels are reported, not asserted: at the scenes' 32 x 32
# nodes across, the spacing's error hides theirs (docs/limits.md).
# The ratio (but the reference's own) is of the errors with that noise
# taken out in quadrature (an
# RMSE against a noisy ruler is sqrt(err^2 + noise^2)): where a knob's
# error has fallen near the floor that the ruler and the other knobs set
# (turbid-water's N, whose 8 x 8 reads 0.12 against 0.10 at 64 x 64 since
# the fields are read with the rock as a wall), the raw ratio hides the
# fall.
awk -F, -v margin="$MARGIN" -v refspp="$REF_SPP" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    {
        part = $col["knob_part"]
        if (part == "-") next
        e = $col["err_" part] + 0
        k = $1 SUBSEP $2
        if ($2 == "reference") {
            spp = $col["knob_size"] + 0
            for (c in col) if (c ~ /^err_/) noise[$1, c] = ($col[c] + 0) * sqrt(spp / refspp)
        }
        if (!(k in first)) { first[k] = e; flabel[k] = $3; order[++n] = k; kpart[k] = part }
        last[k] = e; llabel[k] = $3
    }
    END {
        bad = 0
        for (i = 1; i <= n; i++) {
            k = order[i]; split(k, a, SUBSEP)
            nz = noise[a[1], "err_" kpart[k]]
            f2 = first[k] * first[k] - nz * nz; l2 = last[k] * last[k] - nz * nz
            r = (f2 > 0) ? sqrt((l2 > 0) ? l2 / f2 : 0) : 1
            if (a[2] == "reference") r = (first[k] > 0) ? last[k] / first[k] : 1
            if (first[k] == 0 && last[k] == 0) verdict = "n/a: the part is zero here"
            else if (a[2] != "reference" && first[k] <= 2 * nz) verdict = sprintf("at the noise (%.2g)", nz)
            else if (a[2] == "volume levels") verdict = "reported, not asserted"
            else if (r <= margin) verdict = "ok"
            else { verdict = "FAIL"; bad = 1 }
            printf "convergence: %-19s %-14s %-12s %-10s %.4g -> %-10s %.4g (x%.2f less the noise) %s\n", a[1], a[2],
                   kpart[k], flabel[k], first[k], llabel[k], last[k], r, verdict
        }
        if (n == 0) { print "convergence: FAIL: no ordered knob in the CSV"; bad = 1 }
        exit bad
    }' "$csv"
code=$?
if [ $code -eq 0 ]; then
    echo "convergence: every asserted knob's error at its largest setting is at most $MARGIN x that at its smallest"
fi
exit $code
