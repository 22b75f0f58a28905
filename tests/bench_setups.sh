#!/bin/sh
# make bench, the digitizer on film of two other setups at once: every
# bench scene of tests/scenes filmed from the performer's other side
# (kip-synth's camera.mirror) with dark tapes on a light body (the scene's
# body and tape greys swapped), digitized with --facing left --tapes dark
# and scored as tests/bench_digitize.sh scores the scenes as they are (one
# seed each: set KIP_BENCH_SEEDS for more).  The same targets hold.
: "${KIP_BIN:?}"
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
for f in tests/scenes/*.ini; do
  body=$(sed -n 's/^grey = \([0-9]*\).*/\1/p' "$f")
  tape=$(sed -n 's/^tape_grey = \([0-9]*\).*/\1/p' "$f")
  sed -e '/^\[camera\]/a mirror = 1' -e "s/^grey = .*/grey = $tape/" \
    -e "s/^tape_grey = .*/tape_grey = $body/" "$f" >"$D/$(basename "$f")"
done
echo "kip-digitize on the bench scenes mirrored, with dark tapes on a light body (tests/bench_setups.sh; --facing left --tapes dark):"
KIP_SCENE_DIR=$D KIP_BENCH_SEEDS=${KIP_BENCH_SEEDS:-1} \
  KIP_DIGITIZE_OPTS="--facing left --tapes dark" sh tests/bench_digitize.sh
