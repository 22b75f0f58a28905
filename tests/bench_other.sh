#!/bin/sh
# make bench, the digitizer on film kip-synth did not draw: the scenes of
# tests/scenes_other (o_*), drawn by tests/other_take (a renderer of its
# own: shaded, tapering limbs, a lens's blur, shot noise; see its header)
# and scored as tests/bench_digitize.sh scores the bench scenes, two seeds
# each.  None of these takes tuned the digitizer or fitted its error model.
# Pooled (MJPG, two seeds): RMS 0.090 / 0.154 / 0.147 degrees, 90-100 %
# of the visible frames valid in each scene but o_dimbody, two frames of
# 5630 a degree off (one in o_tp6, tapes wider than the forearm: the arm
# folded along the torso, their tapes merged; one in o_dimbody), but the
# z-scores' sd 1.70 / 1.29 / 1.29 and kip-smooth's values covering the
# truth in 0.47 of the frames (its rates 0.72): a turn of the arm's lines the body's
# shading beside the tape makes, which the sd does not count
# (digitize/uncert.c says more).  o_dimbody fails: 47-49 % valid, one
# frame of 264 a degree off.  Its tapes' width is measured at 5.4-10.4 px,
# not 2.9: a shaded limb nearly as bright as the wall has a lit middle
# that the generous first top-hat element keeps as a stroke of its own,
# and the tapes' strokes take in its rims (digitize/tapes.c,
# dig_tape_scale; with --tophat 5 the seed-1 take of a like scene was
# 0.066 / 0.165 / 0.147 degrees RMS, 95 % valid, none off).  As
# H.264 (KIP_BENCH_VIDEO=mp4, one seed): RMS 0.130 / 0.237 / 0.242, valid
# 96.9 / 91.8 / 93.4 %, 8 frames of 2683 a degree off (at 3.4-5.9 sds) in
# four scenes, the z-scores' sd 1.58 / 1.32 / 1.30 (these H.264 figures
# and the --tophat 5 one from before other_take's motion was read through
# lib's kip_hermite, which moved the MJPG figures by at most 0.03 degrees
# per scene).  The 12 random scenes
# (MJPG): RMS 0.080 / 0.121 / 0.101, valid 99.4 / 98.1 / 97.2 %, none a
# degree off, one scene's theta RMS 0.306 and one's psi 67.9 % valid (50
# frames/s, the shutter open 0.83), the z-scores' sd 2.20 / 1.34 / 1.45:
# phi's 2.6-3.8 in three scenes lit by a lamp slanted 20-29 degrees that
# shades the body and not the tapes (tape_light=0; 2.1 and 1.5 in the two
# others so lit), 0.99-1.08 in the three lit from under 8 degrees.
: "${KIP_BIN:?}"
TB=${KIP_TESTBIN:-$(dirname "$KIP_BIN")/tests}
[ -x "$TB/other_take" ] || { echo "bench_other.sh: no $TB/other_take (make $TB/other_take)" >&2; exit 2; }
echo "kip-digitize on film from another renderer (tests/other_take, tests/scenes_other), ${KIP_BENCH_SEEDS:-2} seeds each:"
KIP_SCENE_DIR=tests/scenes_other sh tests/bench_digitize.sh
# and KIP_OTHER_SWEEP (default 12) scenes drawn at random over its keys
# (tests/sweep_other.sh, seed KIP_OTHER_SEED, default 11), one seed each
n=${KIP_OTHER_SWEEP:-12}
if [ "$n" -gt 0 ]; then
  D=$(mktemp -d)
  trap 'rm -rf "$D"' EXIT
  sh tests/sweep_other.sh "$D" "${KIP_OTHER_SEED:-11}" "$n"
  echo "kip-digitize on $n of tests/other_take's scenes drawn at random (tests/sweep_other.sh, seed ${KIP_OTHER_SEED:-11}):"
  KIP_SCENE_DIR=$D KIP_BENCH_SEEDS=1 sh tests/bench_digitize.sh
fi
