# Dark tapes on a light body (kip-synth: body grey 200, tapes 40, on the
# shipped scene's wall and window): kip-digitize --tapes dark finds them
# in the frames' negative and measures them against kip-synth's truth;
# searched for as white ones, next to no frame has its three angles and a
# note on stderr names --tapes dark (and the reverse on white tapes).
# The seed is fixed.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_dark_tapes
rm -rf "$d"
mkdir -p "$d"
sed -e 's/^grey = .*/grey = 200/' -e 's/^tape_grey = .*/tape_grey = 40/' \
  data/scene.ini >"$d/dark.ini"
for v in dark white; do
  scene=data/scene.ini
  [ $v = dark ] && scene=$d/dark.ini
  "$KIP_BIN/kip-synth" data/kipup.sto --scene "$scene" --seed 5 \
    -o "$d/$v.avi" 2>"$d/err" &&
    "$KIP_BIN/kip-ingest" "$d/$v.avi" --strobe-hz 13.44 -o "$d/$v.json" \
      2>>"$d/err" || fail "dark_tapes_${v}_take" "$(cat "$d/err")"
done
D=$KIP_BIN/kip-digitize
"$D" "$d/dark.json" --tapes dark -o "$d/dark.sto" 2>"$d/dark.err"
rc_dark=$?
"$D" "$d/dark.json" -o "$d/as_white.sto" 2>"$d/as_white.err"
rc_as_white=$?
"$D" "$d/white.json" --tapes dark -o "$d/as_dark.sto" 2>"$d/as_dark.err"
rc_as_dark=$?

# As measured: RMS 0.051 / 0.108 / 0.115 degrees, valid in 131 / 122 /
# 123 of 132 frames (the shipped scene's white tapes on the same seed:
# 0.043 / 0.100 / 0.090, 130 / 129 / 129); the bounds about twice the
# RMS.
if [ $rc_dark -eq 0 ] && [ -s "$d/dark.sto" ]; then
  set -- $(take_rows "$d/dark.sto" "$d/dark.truth.sto" |
    awk '{ for (k = 1; k <= 3; k++) if ($(6 + k) == 0) {
        n[k]++; e = $k - $(9 + k); s[k] += e * e } }
      END { for (k = 1; k <= 3; k++) printf "%.4f ", n[k] ? sqrt(s[k] / n[k]) * 57.29578 : 99
        printf "%d %d %d\n", n[1], n[2], n[3] }')
  if awk -v a="$1" -v b="$2" -v c="$3" -v n1="$4" -v n2="$5" -v n3="$6" \
    'BEGIN { exit !(a <= 0.1 && b <= 0.22 && c <= 0.23 && n1 >= 120 && n2 >= 115 && n3 >= 115) }'; then
    pass dark_tapes_measured
  else
    fail dark_tapes_measured "rms $1 $2 $3 deg, valid $4 $5 $6 of 132"
  fi
else
  fail dark_tapes_measured "exit $rc_dark: $(cat "$d/dark.err")"
fi
if grep -q '^tapes=dark' "$d/dark.sto" && [ ! -s "$d/dark.err" ]; then
  pass dark_tapes_header
else
  fail dark_tapes_header "$(grep '^tapes' "$d/dark.sto"); stderr: $(cat "$d/dark.err")"
fi
# the wrong setting either way: a take of NaN, and a note that says which
if [ $rc_as_white -eq 0 ] && grep -q '^valid_frames=0 of 132' "$d/as_white.sto" &&
  grep -q 'note: 0 of 132 frames have all three angles.*--tapes dark' "$d/as_white.err" &&
  [ $rc_as_dark -eq 0 ] &&
  grep -q 'note: .* frames have all three angles.*leave out --tapes dark' "$d/as_dark.err"; then
  pass dark_tapes_wrong_setting_noted
else
  fail dark_tapes_wrong_setting_noted "exit $rc_as_white, $rc_as_dark: $(grep '^valid_frames' "$d/as_white.sto" "$d/as_dark.sto" | tr '\n' ' ') $(cat "$d/as_white.err" "$d/as_dark.err")"
fi
expect_refusal dark_tapes_bad_value 2 "--tapes 'grey': white or dark" "$d/bad.sto" -- \
  "$D" "$d/white.json" --tapes grey -o "$d/bad.sto"
