#!/bin/sh
# make bench, the digitizer on scenes nobody chose: KIP_SWEEP_SCENES
# (default 12) scenes drawn at random by tests/sweep_scenes.sh (seed
# KIP_SWEEP_SEED, default 8) over kip-synth's scene keys, each rendered
# once and scored as
# tests/bench_digitize.sh scores its scenes (its table, one line per
# scene, then the pooled r_ scenes).  The bench scenes were chosen by
# hand; these show what the digitizer and its error model do on
# combinations no one looked at.  At the default seed (none of its scenes
# used to tune or calibrate anything): no valid angle a degree off,
# 87.4-100 % of the visible frames valid, RMS 0.035 / 0.072 / 0.069
# degrees and the z-scores' sd 0.97 / 1.01 / 1.00 pooled (0.038 / 0.080 /
# 0.079 and 1.02 / 1.01 / 0.99 before a cross-section's pixels weighed by
# the tape's cover, digitize/chain.c's bin_pixels; 0.059 / 0.099 /
# 0.088 and 1.19 / 1.06 / 1.00 before the arm and torso lines were turned
# toward their joints, digitize/uncert.c; 1.51 / 1.20 /
# 1.09 and RMS 0.082 / 0.121 / 0.102 before the tapes' ends were left
# out of the line fit, digitize/chain.c's END_TRIM).  Seed 7's twelfth scene had the arm merged with
# a torso tape folded along it late in the kip-up, valid 4.3 degrees off
# (now left out: digitize/chain.c, dig_chain_folded; tests/cli/
# film_folded.sh); its tenth has one frame of 127 a degree off (theta and
# psi: a dim, textured 320x240 take, its torso tape at a slim body's back
# edge).
# KIP_SWEEP_KEEP=DIR keeps the scenes and each take's angles and truth.
# KIP_SWEEP_SET="KEY=VALUE ..." sets scene keys in every scene drawn, the
# rest as drawn: the ranges reach past the draw's (the shutter
# open 0.9, JPEG quality 95), e.g. KIP_SWEEP_SET="shutter=0.90".  Seeds
# 8, 9 and 10 (36 scenes) so: at JPEG quality 95, no valid angle a degree
# off (one scene had 155 before the arm's reach was taken per frame,
# digitize/assign.c, learn_arm); with the shutter open 0.2, every scene
# timed (one was refused, "no strobe lamp found", before the flash level
# was a whole flash's, ingest/strobe_lamp.c) and none a degree off; one
# arm tape, butt caps, roll 5 degrees with 5 % flicker: none off, the
# z-scores' sd 0.8-1.2 pooled per seed (each of these sets measured again
# with the cover weights: at JPEG quality 95 0.76-1.07, RMS 0.027-0.040 /
# 0.059-0.095 / 0.059-0.090 degrees).  Short: with the shutter open
# 0.9, one frame a degree off in one scene, r_10_11 (3 scenes, one frame
# each, before the cover weights: the torso turning 9-11 degrees in the
# exposure, 4-6 sds off); at 32 frames/s, 4 frames in 3 scenes (5 before;
# r_9_7 2 of 68: its torso tape across the torso's back); on bodies of
# three quarters the width (width_scale=0.75) phi's z-scores' sd
# 0.94-1.24 (1.1-1.5 before the cover weights, 2.0-3.6 before the arm's
# lines were turned toward a bar weighed by the lateral sd their misses
# show: wide tapes nearly filling a slim arm bias the tape's centres
# sideways, digitize/uncert.c's take_bar_lateral), and r_10_12 4 frames
# of 106 a degree off (7 before; its torso tape, 0.068 m toward the back,
# then past the waist's outline: kip-synth draws a tape where the scene
# puts it, and digitize/chain.c's bin_pixels says why such a tape leans).
: "${KIP_BIN:?}"
N=${KIP_SWEEP_SCENES:-12}
SEED=${KIP_SWEEP_SEED:-8}
if [ -n "${KIP_SWEEP_KEEP:-}" ]; then # the scenes, takes' angles and truth kept
  D=$KIP_SWEEP_KEEP
  mkdir -p "$D"
  export KIP_BENCH_KEEP="$D"
else
  D=$(mktemp -d)
  trap 'rm -rf "$D"' EXIT
fi
sh tests/sweep_scenes.sh "$D" "$SEED" "$N"
for kv in ${KIP_SWEEP_SET:-}; do
  case $kv in
  *=*) ;;
  *) echo "bench_sweep.sh: KIP_SWEEP_SET: '$kv' is not KEY=VALUE" >&2; exit 2 ;;
  esac
  for f in "$D"/r_"$SEED"_*.ini; do
    grep -q "^${kv%%=*} = " "$f" || { echo "bench_sweep.sh: KIP_SWEEP_SET: no key '${kv%%=*}' in $f" >&2; exit 2; }
    sed -i "s/^${kv%%=*} = .*/${kv%%=*} = ${kv#*=}/" "$f"
  done
done
echo "kip-digitize on $N scenes drawn at random (tests/bench_sweep.sh, seed $SEED${KIP_SWEEP_SET:+; set: $KIP_SWEEP_SET}):"
KIP_SCENE_DIR=$D KIP_BENCH_SEEDS=1 sh tests/bench_digitize.sh
