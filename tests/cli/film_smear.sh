# kip-digitize's smear= header and its note: how far each tape smeared
# over the exposure, from the fitted tapes' motion, against kip-synth's
# truth (--visibility's smear_*, in tape widths: times the scene's tape
# width and scale, px).  On the sample scene, which loses next to no
# frame, the 90th percentile is the truth's (as measured within 3 % per
# link); at 32 frames/s with the shutter open 0.9 the fastest frames are
# the lost ones and it is a lower bound (78-100 % of the truth's), and a
# note says the tapes smeared and what would film them better.
. tests/cli/lib.sh
d=$KIP_TMP/film_smear
rm -rf "$d"
mkdir -p "$d"
# smear_take SCENE STEM: STEM.avi with its truth, STEM.json, STEM.sto
smear_take() {
  "$KIP_BIN/kip-synth" data/kipup.sto --scene "$1" --visibility -o "$2.avi" 2>"$2.err" &&
    "$KIP_BIN/kip-ingest" "$2.avi" --strobe-hz 13.44 -o "$2.json" 2>>"$2.err" &&
    "$KIP_BIN/kip-digitize" "$2.json" -o "$2.sto" 2>"$2.notes"
}
# compare SCENE STEM: per link, the header's px over the truth's 90th
# percentile px: "arm torso legs"
compare() {
  w=$(awk '$1 == "tape_width" { tw = $3 } $1 == "pixels_per_metre" { p = $3 } END { print tw * p }' "$1")
  for k in arm torso legs; do
    sed '1,/^endheader/d' "$2.truth.sto" | awk -F'\t' -v want=$k -v w="$w" '
      NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
      { v = want == "arm" ? ($(c["smear_lower_arm"]) + $(c["smear_upper_arm"])) / 2 : $(c["smear_" want]); print v * w }' |
      sort -g | awk '{ a[NR] = $1 } END { print a[int(0.9 * (NR - 1)) + 1] }'
  done | tr '\n' ' ' >"$2.truth_p90"
  sed -n 's/^smear=.*): arm \([0-9.]*\), torso \([0-9.]*\), legs \([0-9.]*\),.*/\1 \2 \3/p' "$2.sto" |
    paste -d' ' - "$2.truth_p90" | awk '{ printf "%.3f %.3f %.3f\n", $1 / $4, $2 / $5, $3 / $6 }'
}
if smear_take data/scene.ini "$d/sample"; then
  r=$(compare data/scene.ini "$d/sample")
  if echo "$r" | awk 'NF == 3 { for (k = 1; k <= 3; k++) if ($k < 0.9 || $k > 1.1) exit 1; ok = 1 } END { exit !ok }' &&
    ! grep -q "smeared" "$d/sample.notes"; then
    pass smear_sample_measured
  else
    fail smear_sample_measured "measured / truth: '$r'; $(cat "$d/sample.notes")"
  fi
else
  fail smear_sample_measured "$(cat "$d/sample.err" "$d/sample.notes")"
fi
if smear_take tests/scenes/t_blur32.ini "$d/blur"; then
  r=$(compare tests/scenes/t_blur32.ini "$d/blur")
  if echo "$r" | awk 'NF == 3 { for (k = 1; k <= 3; k++) if ($k < 0.5 || $k > 1.1) exit 1; ok = 1 } END { exit !ok }' &&
    grep -q "note: tapes smeared in the exposure: .*legs .* of its widths (lost in .*shutter is open 0.9 of each frame at 32 frames/s" "$d/blur.notes"; then
    pass smear_32fps_noted
  else
    fail smear_32fps_noted "measured / truth: '$r'; $(cat "$d/blur.notes")"
  fi
else
  fail smear_32fps_noted "$(cat "$d/blur.err" "$d/blur.notes")"
fi
