# A link's turn over the exposure (its smear's share of the sd) comes from
# its neighbouring frames' fits; where it has none within two frames (a
# frame alone between frames the link was lost in) the turn is not
# measured, which is not the same as none.  On the sample scene, the
# torso's fits in the two frames either side of one frame rejected by
# hand: that frame's torso still claims a turn (the take's, near its own
# as its neighbours measure it) and an sd near the one it has with them.
. tests/cli/lib.sh
d=$KIP_TMP/film_turn_unknown
rm -rf "$d"
mkdir -p "$d"
F=66 # the torso turning 0.15 rad/frame, a fast stretch of the kip-up
if film_take data/scene.ini 11 "$d/take" &&
  KIP_DIGITIZE_TRACE=$d/with.trace "$KIP_BIN/kip-digitize" "$d/take.json" \
    -o "$d/with.sto" 2>>"$d/take.err"; then
  {
    echo "# kipup corrections 1: take.json"
    for j in $((F - 2)) $((F - 1)) $((F + 1)) $((F + 2)); do
      printf '%d\ttorso\tnan\tnan\tnan\tnan\n' $j
    done
  } >"$d/reject.tsv"
  if KIP_DIGITIZE_TRACE=$d/alone.trace "$KIP_BIN/kip-digitize" "$d/take.json" \
    --corrections "$d/reject.tsv" -o "$d/alone.sto" 2>>"$d/take.err"; then
    # the trace's blur (turn over the exposure, rad) and sd of the torso
    # in frame F, with its neighbours and alone
    set -- $(awk -v F=$F '$1 == F && $2 == 1 { printf "%s %s %s ", $3, $15, $18 }' \
      "$d/with.trace" "$d/alone.trace")
    # as measured: a turn of 0.077 rad with them, 0.084 alone (0 before);
    # sd 0.00123 and 0.00128 rad (0.00098 before)
    if [ "$1" = 0 ] && [ "$4" = 0 ] &&
      awk -v b1="$2" -v s1="$3" -v b2="$5" -v s2="$6" 'BEGIN {
        exit !(b2 >= 0.5 * b1 && b1 > 0.02 && s2 >= 0.9 * s1 && s2 <= 1.3 * s1) }'; then
      pass turn_not_measured_is_not_none
    else
      fail turn_not_measured_is_not_none "frame $F torso: with its neighbours reason $1 turn $2 sd $3, alone reason $4 turn $5 sd $6"
    fi
  else
    fail turn_not_measured_is_not_none "$(cat "$d/take.err")"
  fi
else
  fail turn_not_measured_is_not_none "$(cat "$d/take.err")"
fi
