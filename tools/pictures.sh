#!/bin/sh
# The pictures of README and docs/transport.md, rendered by grotto itself:
#   sh tools/pictures.sh            (after make; BUILD=build by default)
# Every picture is one `grotto render` command below, so each can be
# re-made and checked by hand. The grotto's pictures share one cache of
# the precomputed fields (they differ only in camera, sun and AOV, which
# the fields do not depend on), so only the first one pays for it.
set -eu
BUILD=${BUILD:-build}
G=$BUILD/grotto
OUT=docs/img
CACHE=${TMPDIR:-/tmp}/grotto-pictures.cache
mkdir -p "$OUT"
# Pixels are areas: 2 x 2 samples each (render.samples), so the edges of
# the entrance and of the shadows are not stair-stepped.
S="--samples 2"
# The default model: every order of scattering (the glow) and the
# automatic exposure (the log-average luminance as middle grey), as
# `grotto render` gives with no arguments.
R="$G render --quiet $S --cache $CACHE"
# The light through the tunnel reaches the floor when the sun is low
# enough for its refracted beam (47 degrees from the vertical at 12
# degrees of elevation) to pass the 2.5 m of rock under the water.
SUN="--set sun.elevation=20"
HIGH="--set camera.position=2,9,-34 --set camera.look_at=0,-3,-4"
# Inside, 1.2 m above the water, looking back at the entrance (the
# default view): the water glows blue under the vault and lights the walls.
$R $SUN -o $OUT/grotto.png
# The paper's figure 10: a low and a high viewpoint.
$R $SUN --set 'camera.position=2 0.4 -30' --set 'camera.look_at=0 0.2 0' -o $OUT/grotto-low.png
$R $SUN $HIGH -o $OUT/grotto-high.png
# From the boat outside: the cliff and the small entrance at the waterline.
$R demos/outside.ini -o $OUT/outside.png
# The glow against the paper's single scattering, both by the fast path at
# the same exposure (the glow's auto exposure from the high viewpoint).
$R $SUN $HIGH --set image.exposure=10.8 -o $OUT/glow-fast.png
$R $SUN $HIGH --set image.exposure=10.8 --set render.scattering=single -o $OUT/single-fast.png
# The paper's figure 9: the transmitted light by the sun and by the sky
# (single scattering, the paper's parts).
$R $SUN $HIGH --set render.scattering=single --set image.exposure=7 --aov transmission-sun \
    -o $OUT/grotto-fig9-sun.png
$R $SUN $HIGH --set render.scattering=single --set image.exposure=9 --aov transmission-sky \
    -o $OUT/grotto-fig9-sky.png
# The rock under the water casts its shadow (full occlusion, default) or
# not (the paper's test above the water only): transmitted light, single
# scattering.
$G render --quiet $S $SUN $HIGH --set render.scattering=single --set image.exposure=7 \
    --aov transmission -o $OUT/occlusion-full.png
$G render --quiet $S $SUN $HIGH --set render.scattering=single --set image.exposure=7 \
    --set render.occlusion=above_water --aov transmission -o $OUT/occlusion-paper.png
# The glow by the reference integrator (the ruler), at the fast path's
# exposure above. 320 x 240; about 3 min.
$G render --quiet $SUN $HIGH --size 320x240 --method reference --spp 2048 --set image.exposure=10.8 \
    -o $OUT/glow-reference.png
# The open sea (no occluder).
$R demos/open-sea.ini -o $OUT/open-sea.png
rm -f "$CACHE"
echo "pictures: written to $OUT"
