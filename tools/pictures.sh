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
# Every picture gives its exposure in stops: the default, auto, shows the
# log-average luminance as middle grey, which in these high-contrast views
# washes the lit vault out (docs/scene.md, [image]).
R="$G render --quiet $S --cache $CACHE"
# The light through the tunnel reaches the floor when the sun is low
# enough for its refracted beam (47 degrees from the vertical at 12
# degrees of elevation) to pass the 2.5 m of rock under the water.
SUN="--set sun.elevation=20"
# Inside, 1.2 m above the water, looking back at the entrance (the
# default view): the bright slit above the water, the sunlit floor seen
# through the water near the entrance, dark water under the vault.
$R $SUN --set image.exposure=4 -o $OUT/grotto.png
# The paper's figure 10: a low and a high viewpoint.
$R $SUN --set image.exposure=4 --set 'camera.position=2 0.4 -30' --set 'camera.look_at=0 0.2 0' \
    -o $OUT/grotto-low.png
$R $SUN --set image.exposure=4 --set 'camera.position=2 9 -34' --set 'camera.look_at=0 -3 -4' \
    -o $OUT/grotto-high.png
# The paper's figure 9: the transmitted light by the sun and by the sky.
$R $SUN --set image.exposure=7 --set 'camera.position=2 9 -34' --set 'camera.look_at=0 -3 -4' \
    --aov transmission-sun -o $OUT/grotto-fig9-sun.png
$R $SUN --set image.exposure=9 --set 'camera.position=2 9 -34' --set 'camera.look_at=0 -3 -4' \
    --aov transmission-sky -o $OUT/grotto-fig9-sky.png
# The rock under the water casts its shadow (full occlusion, default) or
# not (the paper's test above the water only): transmitted light.
$G render --quiet $S $SUN --set image.exposure=7 --set 'camera.position=2 9 -34' \
    --set 'camera.look_at=0 -3 -4' --aov transmission -o $OUT/occlusion-full.png
$G render --quiet $S $SUN --set image.exposure=7 --set 'camera.position=2 9 -34' \
    --set 'camera.look_at=0 -3 -4' --set render.occlusion=above_water --aov transmission \
    -o $OUT/occlusion-paper.png
# The glow: light scattered many times (render.scattering = multiple)
# against the paper's single scattering, from the high viewpoint, both by
# the reference integrator (the fast path's multiple scattering is still
# experimental: docs/transport.md), at the same exposure (the multiple
# one's auto exposure, 6.6 stops). 320 x 240; about 2.5 min for the first.
$G render --quiet $SUN --size 320x240 --method reference --spp 2048 --set render.scattering=multiple \
    --set 'camera.position=2 9 -34' --set 'camera.look_at=0 -3 -4' --set image.exposure=6.6 \
    -o $OUT/glow-reference.png
$G render --quiet $SUN --size 320x240 --method reference --spp 256 \
    --set 'camera.position=2 9 -34' --set 'camera.look_at=0 -3 -4' --set image.exposure=6.6 \
    -o $OUT/single-reference.png
# The open sea (no occluder).
$G render --quiet $S demos/open-sea.ini --set image.exposure=0 -o $OUT/open-sea.png
rm -f "$CACHE"
echo "pictures: written to $OUT"
