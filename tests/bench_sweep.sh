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
# 87.4-100 % of the visible frames valid, RMS 0.038 / 0.080 / 0.079
# degrees and the z-scores' sd 1.02 / 1.01 / 0.99 pooled (0.059 / 0.099 /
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
echo "kip-digitize on $N scenes drawn at random (tests/bench_sweep.sh, seed $SEED):"
KIP_SCENE_DIR=$D KIP_BENCH_SEEDS=1 sh tests/bench_digitize.sh
