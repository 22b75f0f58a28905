# The arm late in a kip-up, the torso folded back along it and its tape not
# told apart (digitize/chain.c, dig_chain_folded): on a scene drawn at
# random (tests/sweep_scenes.sh, seed 7, the twelfth: 480x360, JPEG 52,
# 0.057 m tapes on a slim body), the arm was reported valid 4.3 degrees off
# at a reported sd of 0.36 there, and 0.9 off in another frame.  Now no
# valid phi is a degree off; the frames left out say why (reason 2).
. tests/cli/lib.sh
d=$KIP_TMP/film_folded
rm -rf "$d"
mkdir -p "$d"
sh tests/sweep_scenes.sh "$d" 7 12
"$KIP_BIN/kip-synth" data/kipup.sto --scene "$d/r_7_12.ini" --seed 712 \
  -o "$d/take.avi" 2>"$d/err" &&
  "$KIP_BIN/kip-ingest" "$d/take.avi" --strobe-hz 13.44 -o "$d/take.json" 2>>"$d/err" &&
  "$KIP_BIN/kip-digitize" "$d/take.json" -o "$d/angles.sto" 2>>"$d/err" ||
  fail folded_arm_take "$(cat "$d/err")"
# frames with phi valid more than 1 degree off, valid, with the arm merged
r=$(phi_errors "$d/angles.sto" "$d/take.truth.sto" |
  awk '$1 != "nan" { n++; if ($1 > 1 || $1 < -1) bad++ } $2 == 2 { merged++ }
    END { printf "%d %d %d", bad, n, merged }')
set -- $r
if [ "${1:-x}" = 0 ] && [ "${2:-0}" -ge 110 ] && [ "${3:-0}" -ge 1 ]; then
  pass folded_arm_not_reported
else
  fail folded_arm_not_reported "phi a degree off in $1 of $2 valid frames; $3 merged"
fi
