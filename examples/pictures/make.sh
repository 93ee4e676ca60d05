#!/bin/sh
# Regenerates the reference pictures of `jaccli draw` shown in docs/draw.md.
# Run from anywhere: sh examples/pictures/make.sh (needs matplotlib: pip install '.[plot]').
# docs/draw.md shows the same commands; tests/test_draw.py checks that the two agree.
set -e
cd "$(dirname "$0")/../.."
jaccli draw planar-2r -q 30,45 --deg --ellipsoid velocity -o examples/pictures/planar-2r.png
jaccli draw planar-2r -q 30,0 --deg --ellipsoid velocity -o examples/pictures/planar-2r-stretched.png
jaccli draw scara -q 60,-75,0.1,30 --deg --frames -o examples/pictures/scara.png
jaccli draw puma560 -q 0,45,-135,0,45,0 --deg --frames --ellipsoid velocity --view -125,25 -o examples/pictures/puma560.png
jaccli draw panda -q 0,-45,0,-135,0,90,45 --deg --frames -o examples/pictures/panda.png
jaccli path planar-2r -q -1,2 --deg --velocity -1,0 --rows vx,vy --duration 1.5 --steps 30 --json | jaccli draw planar-2r --path --ellipsoid velocity -o examples/pictures/path.png
