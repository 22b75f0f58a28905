# A tape nearly as wide as its limb: the body strip beside it is a pixel
# or two, the top-hat's opening under the tape takes the nearer strip's
# level on each side, and every cross-section's centre moves sideways by
# an amount that changes with the limb's direction.  The arm's lines then
# miss the bar by more than their own sds say, and the turn toward the bar
# (uncert.c, take_bar_lateral) must weigh the bar by the lateral sd the
# take's misses show, not by the 0.041 px of the takes the error model was
# fitted on.  A scene drawn at random (tests/sweep_scenes.sh, seed 10, the
# sixth: 480x360 at 75 frames/s, 0.05 m tapes on a body 0.83 as wide):
# phi's z-scores' sd was 1.40 with the bar at 0.041 px, 0.95 at the 0.088
# px its misses show.  The third scene of the same draw (320x240, its
# tapes' body strips wider) keeps 0.041.
#
# Most of the tilt itself is gone since a cross-section's pixels weigh by
# the share of each the tape covers (digitize/chain.c, bin_pixels): phi
# 0.041 degrees RMS here, 0.083 with the top-hat's weights.  The lines
# still miss the bar by a little more than their sds say (0.045 px), and
# phi's z-scores' sd is 0.87.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_slim_limb
rm -rf "$d"
mkdir -p "$d"
sh tests/sweep_scenes.sh "$d/scenes" 10 6

# digitize SCENE: its take's angles in $d/SCENE.sto
digitize() {
  seed=$(sed -n 's/^seed = \([0-9]*\).*/\1/p' "$d/scenes/$1.ini")
  film_take "$d/scenes/$1.ini" "$seed" "$d/$1" --visibility &&
    "$KIP_BIN/kip-digitize" "$d/$1.json" -o "$d/$1.sto" 2>>"$d/$1.err"
}

# bar_lateral ANGLES: the header's bar_lateral_sd, px
bar_lateral() {
  sed -n 's/^bar_lateral_sd=\([0-9.]*\) px.*/\1/p' "$1"
}

# phi_zsd ANGLES TRUTH: the sd of phi's z-scores (error / reported sd)
# over its valid frames
phi_zsd() {
  take_rows "$1" "$2" | awk '$7 == 0 { e = ($1 - $10) / $4; s += e * e; n++ }
    END { printf "%.3f", n ? sqrt(s / n) : 99 }'
}

if digitize r_10_6; then
  b=$(bar_lateral "$d/r_10_6.sto") z=$(phi_zsd "$d/r_10_6.sto" "$d/r_10_6.truth.sto")
  if awk -v b="$b" -v z="$z" 'BEGIN { exit !(b > 0.041 && z >= 0.75 && z <= 1.2) }'; then
    pass slim_limb_bar_weighed_by_take
  else
    fail slim_limb_bar_weighed_by_take "bar lateral sd $b px, phi z-scores' sd $z"
  fi
  # the issue's targets still: no valid angle a degree off, each RMS within
  # 0.3 degrees (0.041 / 0.076 / 0.072 here), 90 % of the frames valid
  score_take slim_limb_targets "$d/r_10_6.sto" "$d/r_10_6.truth.sto" \
    0.3 0.3 0.3 143 143 143
  # the arm's cross-sections centred on its tape, not tilted by the body
  # strips beside it: phi within 0.06 degrees RMS (0.083 with the
  # top-hat's weights)
  rms=$(take_score "$d/r_10_6.sto" "$d/r_10_6.truth.sto" | cut -d' ' -f1)
  if awk -v r="$rms" 'BEGIN { exit !(r <= 0.06) }'; then
    pass slim_limb_arm_centred
  else
    fail slim_limb_arm_centred "phi $rms degrees RMS over its valid frames"
  fi
  # --max-sd judges the angle as reported too: with the bar weighed
  # loosely the arm's turned line keeps more of its disagreement with it,
  # and its reported sd can exceed the fitted one (at --max-sd 0.15, 4
  # angles were reported above it when only the fitted sd was judged)
  if "$KIP_BIN/kip-digitize" "$d/r_10_6.json" --max-sd 0.15 -o "$d/tight.sto" \
    2>>"$d/r_10_6.err"; then
    big=$(awk -F'\t' '/^endheader/ { h = NR + 1; next }
      h && NR == h { for (i = 1; i <= NF; i++) c[$i] = i; next }
      h && NR > h { for (k = 1; k <= 3; k++) {
        s = $(c[(k == 1 ? "phi" : k == 2 ? "theta" : "psi") "_sd"])
        if (s != "nan") { n++; big += s * 180 / 3.141592653589793 > 0.15 } } }
      END { printf "%d of %d", big, n }' "$d/tight.sto")
    case $big in
    "0 of "[1-9]*) pass slim_limb_reported_sd_within_max_sd ;;
    *) fail slim_limb_reported_sd_within_max_sd "$big valid angles reported above --max-sd 0.15" ;;
    esac
  else
    fail slim_limb_reported_sd_within_max_sd "$(cat "$d/r_10_6.err")"
  fi
else
  fail slim_limb_bar_weighed_by_take "$(cat "$d/r_10_6.err")"
fi

if digitize r_10_3; then
  b=$(bar_lateral "$d/r_10_3.sto")
  if [ "$b" = 0.041 ]; then
    pass wide_strip_bar_as_fitted
  else
    fail wide_strip_bar_as_fitted "bar lateral sd $b px, not the error model's 0.041"
  fi
else
  fail wide_strip_bar_as_fitted "$(cat "$d/r_10_3.err")"
fi
