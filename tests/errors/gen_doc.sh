#!/bin/sh
# Writes docs/errors.md from tests/errors/table.txt (the one source of
# truth; tests/errors/run.sh checks that the doc matches):
#   sh tests/errors/gen_doc.sh > docs/errors.md
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
cat <<'HEAD'
# Bad input: what grotto says

Every kind of bad input tried, with the exact message grotto prints and
its exit status (0 success, 1 runtime failure, 2 usage or input error).
Each row is run by `tests/errors/run.sh` (part of `make test`), which checks
the exit status, that stderr is exactly that one line (`*` stands for any
text), and that a failed command leaves no file behind: no image, no cache,
no temporary file. This page is generated from `tests/errors/table.txt` by
`sh tests/errors/gen_doc.sh > docs/errors.md`; edit the table, not the page.

The inputs are made by `tests/errors/run.sh`, each named after its row
(`s-nan.ini`, `o-zero.obj` with the scene `o-zero.ini` naming it, ...).
In the commands, `$F` is `--size 16x12 --method first_light --quiet` and
`$P` is `--size 16x12 --quiet --set render.rays=8 --set
render.floor_grid=4,4 --set render.volume_grid=4,4,2` (a tiny precompute,
for the cache rows).

What grotto does with inputs that are odd but not wrong:

- **Camera inside the rock** (`s-rock`): rendered without a warning. The
  camera sees the inside of the rock, as a real camera would; whether a
  point is inside an arbitrary (possibly open) OBJ mesh is not decidable
  reliably, so grotto does not guess.
- **Sun below the horizon** (`s-sunbelow`): rendered without a warning:
  elevation may be in [-90, 90] (docs/scene.md); the sun then lights
  nothing above the water and its refracted beam is gone.
- **Zero-area triangles** (`o-zeroarea`): accepted; a ray never hits them,
  so they hide nothing.
- **A PFM with more data than its size** (`e-trailing`): accepted, the
  rest is ignored.
- **A damaged, truncated, stale or other-version cache** (`c-*`): one
  notice, then the fields are recomputed and the file rewritten; the image
  is the same as without a cache. A file that is not a grotto cache at all
  (`c-foreign`: here the scene file itself) or cannot be read (`c-dir`) is
  left as it is, never overwritten.
- **An output in a missing directory** (`a-outdir`): found before the
  render starts, not after it.

| id | what is tried | command | exit | message |
|---|---|---|---|---|
HEAD
esc() { printf '%s' "$1" | sed 's/|/\\|/g; s/^[[:space:]]*//; s/[[:space:]]*$//'; }
while IFS= read -r line; do
    case $line in '' | '#'*) continue ;; esac
    id=$(esc "${line%%|*}"); r=${line#*|}
    code=$(esc "${r%%|*}"); r=${r#*|}
    msg=$(esc "${r%%|*}"); r=${r#*|}
    what=$(esc "${r%%|*}"); r=${r#*|}
    cmd=$(esc "$r")
    [ -n "$msg" ] && msg="\`$msg\`" || msg="(nothing)"
    printf '| %s | %s | `%s` | %s | %s |\n' "$id" "$what" "$cmd" "$code" "$msg"
done <"$HERE/table.txt"
n=$(grep -c -v -E '^(#|$)' "$HERE/table.txt")
printf '\n%s rows.\n' "$n"
