#!/bin/sh
# make bench, the digitizer on film kip-synth did not draw: the scenes of
# tests/scenes_other (o_*), drawn by tests/other_take (a renderer of its
# own: shaded, tapering limbs, a lens's blur, shot noise; see its header)
# and scored as tests/bench_digitize.sh scores the bench scenes, two seeds
# each.  None of these takes tuned the digitizer or fitted its error model.
# Pooled (MJPG, two seeds): RMS 0.093 / 0.151 / 0.144 degrees, 97.5 / 96.0
# / 96.1 % of the visible frames valid, one frame of 5366 a degree off
# (o_tp6, tapes wider than the forearm: the arm folded along the torso,
# their tapes merged), but the z-scores' sd 1.72 / 1.28 / 1.30 and
# kip-smooth's values covering the truth in 0.47 of the frames (its rates
# 0.72): a turn of the arm's lines the body's shading beside the tape
# makes, which the sd does not count (digitize/uncert.c says more).  As
# H.264 (KIP_BENCH_VIDEO=mp4, one seed): RMS 0.130 / 0.237 / 0.242, valid
# 96.9 / 91.8 / 93.4 %, 8 frames of 2683 a degree off (at 3.4-5.9 sds) in
# four scenes, the z-scores' sd 1.58 / 1.32 / 1.30.
: "${KIP_BIN:?}"
TB=${KIP_TESTBIN:-$(dirname "$KIP_BIN")/tests}
[ -x "$TB/other_take" ] || { echo "bench_other.sh: no $TB/other_take (make $TB/other_take)" >&2; exit 2; }
echo "kip-digitize on film from another renderer (tests/other_take, tests/scenes_other), ${KIP_BENCH_SEEDS:-2} seeds each:"
KIP_SCENE_DIR=tests/scenes_other sh tests/bench_digitize.sh
