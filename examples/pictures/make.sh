#!/bin/sh
# Regenerates the reference pictures in this folder, shown in docs/draw.md (jaccli draw),
# docs/path.md (path --plot) and docs/singularities.md (singularities --plot); nothing else
# writes them (the tests run the docs' commands in a temporary copy).
# Run from anywhere: sh examples/pictures/make.sh (needs matplotlib: pip install '.[plot]').
# The docs show the same commands; tests/test_draw.py and tests/test_docs.py check that they agree.
set -e
cd "$(dirname "$0")/../.."
jaccli draw planar-2r -q 30,45 --deg --ellipsoid velocity -o examples/pictures/planar-2r.png
jaccli draw planar-2r -q 30,0 --deg --ellipsoid velocity -o examples/pictures/planar-2r-stretched.png
jaccli draw scara -q 60,-75,0.1,30 --deg --frames -o examples/pictures/scara.png
jaccli draw puma560 -q 0,45,-135,0,45,0 --deg --frames --ellipsoid velocity --view -125,25 -o examples/pictures/puma560.png
jaccli draw panda -q 0,-45,0,-135,0,90,45 --deg --frames -o examples/pictures/panda.png
jaccli path planar-2r -q -1,2 --deg --velocity -1,0 --rows vx,vy --duration 1.5 --steps 30 --json | jaccli draw planar-2r --path --ellipsoid velocity -o examples/pictures/path.png
jaccli path panda -q -0.5,0.7,-2,-2.2,-2.3,2.5,2.1 --velocity -0.18,0.03,0.1 --task position --duration 1.5 --null-space manipulability --gain 20 --compare --plot examples/pictures/path-null-space.png
jaccli singularities planar-2r --rows vx,vy --grid q1,q2 --plot examples/pictures/singularities-planar-2r.png
jaccli singularities examples/spherical-rrp.yaml --rows vx,vy,vz --grid q2,d3 --plot examples/pictures/singularities-rrp.png
jaccli singularities puma560 -q 0,0,0,0,30,0 --deg --grid q2,q3 --plot examples/pictures/singularities-puma560.png
