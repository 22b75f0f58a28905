#!/bin/sh
# make bench, the digitizer on film kip-synth did not draw: the scenes of
# tests/scenes_other (o_*), drawn by tests/other_take (a renderer of its
# own: shaded, tapering limbs, a lens's blur, shot noise; see its header)
# and scored as tests/bench_digitize.sh scores the bench scenes, two seeds
# each.  None of these takes tuned the digitizer or fitted its error model.
: "${KIP_BIN:?}"
TB=${KIP_TESTBIN:-$(dirname "$KIP_BIN")/tests}
[ -x "$TB/other_take" ] || { echo "bench_other.sh: no $TB/other_take (make $TB/other_take)" >&2; exit 2; }
echo "kip-digitize on film from another renderer (tests/other_take, tests/scenes_other), ${KIP_BENCH_SEEDS:-2} seeds each:"
KIP_SCENE_DIR=tests/scenes_other sh tests/bench_digitize.sh
