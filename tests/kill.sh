#!/bin/sh
# Nothing lost (issue 7, item 4): renders killed at any moment by SIGINT,
# SIGTERM or SIGKILL leave each output either as it was (the old file, byte
# for byte) or complete and new (byte for byte the reference render), never
# truncated, for the PNG, PPM and PFM writers and the --cache file; a
# following render reuses a complete cache silently and recomputes a stale
# one with one notice; and the temporary files of killed writers do not pile
# up (the next write of the same file removes them).
#
# Two kinds of kill:
#  - random: at a delay drawn uniformly from [0, 1.2 T], T the measured time
#    of a whole render (so some land in the precompute, some in the render,
#    a few in the writes, and a few after the end);
#  - targeted: a watcher polls the output (shell builtins only, no fork) and
#    kills at the first sign that its write has begun (a temporary file next
#    to it, or the file itself truncated). These land inside the write.
# Where a C compiler is present (and RUN is empty: not under qemu), the
# renders run with a small LD_PRELOAD shim that makes fwrite() to a file
# wait 30 ms, then write 8 KiB at a time with 2 ms pauses: the same bytes,
# only slower, so that the writes are wide enough for the kills to land in
# them (and for the watcher, even on a loaded machine, to see them begin). Every check holds
# for a correct writer whatever the timing, so the test cannot be flaky;
# with a writer that writes in place, a targeted kill finds a truncated file.
#
# KILL_SEED=N repeats the random delays of an earlier run (it is printed).
set -u
BUILD=${BUILD:-build}
RUN=${RUN:-}
case $BUILD in /*) ;; *) BUILD=$(pwd)/$BUILD ;; esac
G="$RUN $BUILD/grotto"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
failed=0
ok() { pass=$((pass + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL: $*"; }

# Small fields (a 245 KB cache) keep each render well under a second.
A="--size 160x120 --set render.rays=64 --set render.floor_grid=16,16 --set render.volume_grid=16,16,4 --set render.ms_grid=8,16,6 --set render.ms_orders=3 --quiet"
OLD="--set sun.elevation=30"          # the old images: another scene
STALE="--set water.depth=12"          # the old cache: written for other inputs
SEED=${KILL_SEED:-$(od -An -N4 -tu4 /dev/urandom | tr -d ' ')}
echo "kill: seed $SEED (KILL_SEED=$SEED repeats the delays)"

# A command prefix that gives the render default SIGINT handling: a
# non-interactive sh starts background jobs with SIGINT ignored.
if env --default-signal=INT true 2>/dev/null; then
    L="env --default-signal=INT,TERM"
elif perl -e 1 2>/dev/null; then
    L="perl -e \$SIG{INT}=\$SIG{TERM}=\"DEFAULT\";exec(@ARGV)||die"
else
    L=""
    echo "kill: note: neither env --default-signal nor perl: SIGINT kills become SIGTERM"
fi
sig_ok() { if [ -z "$L" ] && [ "$1" = INT ]; then echo TERM; else echo "$1"; fi; }

# The slow-write shim.
SHIM=""
if [ -z "$RUN" ] && [ -z "${KILL_NO_SHIM:-}" ]; then
    cat >"$T/slow.c" <<'EOF'
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <time.h>
typedef size_t (*fwrite_fn)(const void *, size_t, size_t, FILE *);
size_t fwrite(const void *p, size_t size, size_t n, FILE *f)
{
    static fwrite_fn real = NULL;
    const char *b = (const char *)p;
    size_t total = size * n, done = 0;
    struct timespec first = {0, 30000000}, ts = {0, 2000000};
    if (real == NULL) {
        *(void **)&real = dlsym(RTLD_NEXT, "fwrite");
    }
    if (f == stdout || f == stderr || total == 0 || size == 0) {
        return real(p, size, n, f);
    }
    nanosleep(&first, NULL);
    while (done < total) {
        size_t k = (total - done > 8192) ? 8192 : total - done;
        size_t w = real(b + done, 1, k, f);
        fflush(f);
        done += w;
        if (w < k) {
            break;
        }
        nanosleep(&ts, NULL);
    }
    return done / size;
}
EOF
    if ${CC:-cc} -shared -fPIC -O1 -o "$T/slow.so" "$T/slow.c" -ldl 2>/dev/null &&
        LD_PRELOAD="$T/slow.so" $G --version >/dev/null 2>&1; then
        SHIM="LD_PRELOAD=$T/slow.so"
    else
        echo "kill: note: no C compiler for the slow-write shim; the writes stay fast"
    fi
fi

# Reference renders and the old files.
FMTS="ppm pfm"
if $G render $A --method first_light --size 8x6 -o "$T/probe.png" 2>/dev/null; then
    FMTS="png ppm pfm"
else
    echo "kill: note: no PNG support in this build; PNG not tested"
fi
$G render $A --cache "$T/ref.cache" -o "$T/ref.ppm" || { bad "the reference render failed"; exit 1; }
for e in $FMTS; do
    $G render $A --cache "$T/ref.cache" -o "$T/ref.$e" && $G render $A $OLD -o "$T/old.$e" ||
        { bad "the reference render failed"; exit 1; }
    cmp -s "$T/ref.$e" "$T/old.$e" && { bad "old.$e and ref.$e are the same"; exit 1; }
done
$G render $A $STALE --cache "$T/old.cache" -o "$T/x.ppm" || { bad "the old cache failed"; exit 1; }
cmp -s "$T/ref.cache" "$T/old.cache" && { bad "old and new cache are the same"; exit 1; }

# T: the time of a whole render (precompute, render, writes), the slower
# of two, in milliseconds.
R="$T/run"
tmax=0
for k in 1 2; do
    rm -rf "$R"; mkdir "$R"
    t0=$(date +%s%N)
    env $SHIM $G render $A -o "$R/out.ppm" --cache "$R/c.bin"
    t1=$(date +%s%N)
    dt=$(((t1 - t0) / 1000000))
    [ "$dt" -gt "$tmax" ] && tmax=$dt
done
echo "kill: a whole render takes about $tmax ms${SHIM:+ (with slow writes)}"

# watch PID FILE EXISTED: returns 0 as soon as a write of FILE has begun (a
# FILE.tmp-* exists, or FILE was truncated (EXISTED=1) or created
# (EXISTED=0)), 1 if the process ended first. Builtins only: no fork.
watch() {
    wp=$1; wf=$2; we=$3; wn=0
    while :; do
        for wt in "$wf".tmp-*; do [ -e "$wt" ] && return 0; done
        if [ "$we" = 1 ]; then [ -s "$wf" ] || return 0; else [ -e "$wf" ] && return 0; fi
        st=""
        read -r st 2>/dev/null <"/proc/$wp/stat" || return 1
        case $st in *") Z "* | *") X "*) return 1 ;; esac
        wn=$((wn + 1))
        [ "$wn" -lt 3000000 ] || return 1
    done
}

# kill1 HOW SIG EXT CACHE: HOW is a delay in seconds, "image" or "cache"
# (a targeted kill); CACHE is absent, stale or valid (the --cache file
# before the render).
n_old=0; n_new=0; n_left=0; n_missed=0
kill1() {
    how=$1; sig=$(sig_ok "$2"); e=$3; cs=$4
    rm -rf "$R"; mkdir "$R"
    O="$R/out.$e"; C="$R/c.bin"
    cp "$T/old.$e" "$O"
    case $cs in stale) cp "$T/old.cache" "$C" ;; valid) cp "$T/ref.cache" "$C" ;; esac
    $L env $SHIM $G render $A -o "$O" --cache "$C" 2>"$T/kerr" &
    pid=$!
    case $how in
        image) watch "$pid" "$O" 1 || { n_missed=$((n_missed + 1)); echo "kill: note: the $e render ended before its write was seen"; } ;;
        cache) watch "$pid" "$C" "$([ "$cs" = absent ] && echo 0 || echo 1)" ||
            { n_missed=$((n_missed + 1)); echo "kill: note: the render ended before its cache write was seen"; } ;;
        *) sleep "$how" ;;
    esac
    kill -"$sig" "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    rc=$?
    what="kill -$sig at $how, .$e, cache $cs"
    case $sig in INT) want=130 ;; TERM) want=143 ;; KILL) want=137 ;; esac
    if [ "$rc" -ne 0 ] && [ "$rc" -ne "$want" ]; then
        bad "$what: exit $rc (want 0 or $want): $(head -c 300 "$T/kerr")"
        return
    fi
    # The image: old or new, nothing else.
    if cmp -s "$O" "$T/old.$e"; then
        io=old; n_old=$((n_old + 1))
    elif cmp -s "$O" "$T/ref.$e"; then
        io=new; n_new=$((n_new + 1))
    else
        bad "$what: out.$e is neither the old nor the new image ($(wc -c <"$O" 2>/dev/null || echo no) bytes, want $(wc -c <"$T/old.$e") or $(wc -c <"$T/ref.$e"))"
        return
    fi
    [ "$rc" -eq 0 ] && [ "$io" = old ] && { bad "$what: exit 0 but the old image"; return; }
    # The cache: as it was, or the complete new one.
    if [ ! -e "$C" ] && [ "$cs" = absent ]; then
        co=absent
    elif [ -e "$C" ] && cmp -s "$C" "$T/old.cache" && [ "$cs" = stale ]; then
        co=stale
    elif [ -e "$C" ] && cmp -s "$C" "$T/ref.cache"; then
        co=valid
    else
        bad "$what: the cache is neither as it was ($cs) nor the new one ($(wc -c <"$C" 2>/dev/null || echo no) bytes)"
        return
    fi
    # The cache is written before the image.
    [ "$io" = new ] && [ "$co" != valid ] && { bad "$what: a new image but no new cache"; return; }
    for f in "$R"/*.tmp-*; do [ -e "$f" ] && n_left=$((n_left + 1)); done
    # A following render: a complete cache is reused silently; a stale one
    # gives exactly one notice; an absent one none. Afterwards both files
    # are the new ones and no temporary file is left, not even one of the
    # killed render.
    if ! $G render $A -o "$O" --cache "$C" 2>"$T/ferr"; then
        bad "$what: the following render failed: $(head -c 300 "$T/ferr")"
        return
    fi
    case $co in
        stale)
            if [ "$(wc -l <"$T/ferr")" -ne 1 ] ||
                ! grep -q '^grotto: .*c\.bin: written for other inputs .*; recomputing$' "$T/ferr"; then
                bad "$what: a stale cache should give one notice: $(cat "$T/ferr")"
                return
            fi ;;
        *)
            if [ -s "$T/ferr" ]; then
                bad "$what: the following render printed (cache $co): $(cat "$T/ferr")"
                return
            fi ;;
    esac
    cmp -s "$O" "$T/ref.$e" && cmp -s "$C" "$T/ref.cache" ||
        { bad "$what: the following render did not give the new files"; return; }
    for f in "$R"/*.tmp-*; do
        [ -e "$f" ] && { bad "$what: a temporary file is left after the next write: ${f##*/}"; return; }
    done
    ok
}

# Targeted kills: every signal at the start of each image write (the cache
# valid, so no precompute) and of the cache write (the cache stale).
for s in INT TERM KILL; do
    for e in $FMTS; do kill1 image "$s" "$e" valid; done
    kill1 cache "$s" ppm stale
done
n_targeted=$((pass + failed))

# Random kills: 6 per signal, over formats and cache states.
delays=$(awk -v s="$SEED" -v t="$tmax" 'BEGIN { srand(s); for (i = 0; i < 18; i++) printf "%.3f\n", rand() * 1.2 * t / 1000 }')
i=0
for d in $delays; do
    case $((i % 3)) in 0) s=INT ;; 1) s=TERM ;; *) s=KILL ;; esac
    case $((i / 3 % 3)) in 0) cs=absent ;; 1) cs=stale ;; *) cs=valid ;; esac
    set -- $FMTS
    j=$((i / 9 % $# + 1))
    eval "e=\${$j}"
    kill1 "$d" "$s" "$e" "$cs"
    i=$((i + 1))
done

# A read-only file in the way: it is replaced, as by mv (the directory's
# permissions decide), and the new file has the default mode.
rm -rf "$R"; mkdir "$R"
cp "$T/old.ppm" "$R/ro.ppm"; chmod 444 "$R/ro.ppm"
$G render $A --cache "$T/ref.cache" -o "$R/ro.ppm" && cmp -s "$R/ro.ppm" "$T/ref.ppm" && ok ||
    bad "a read-only file in the way was not replaced"

echo "kill: $((pass + failed)) kills ($n_targeted targeted at a write, $n_missed of them ended before the watcher saw a write); image left old $n_old, new $n_new; $n_left temporary files left by killed renders (each must be gone after the next write)"
echo "kill: $pass passed, $failed failed"
[ "$failed" -eq 0 ]
