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
film_take "$d/dark.ini" 5 "$d/dark" || fail dark_tapes_dark_take "$(cat "$d/dark.err")"
film_take data/scene.ini 5 "$d/white" || fail dark_tapes_white_take "$(cat "$d/white.err")"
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
  score_take dark_tapes_measured "$d/dark.sto" "$d/dark.truth.sto" 0.1 0.22 0.23 120 115 115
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
# The bench's 800x600 scene (tests/scenes/h_front800.ini) filmed from the
# other side with its body and tape greys swapped (tests/bench_setups.sh):
# the take's second half, tracked from its own start, finds the legs'
# line 2.0-2.4 px from the hip, which a joint tolerance learned at 1.85 px
# (below the tape's width, 4.75 px) kept out in every frame there: psi
# valid in 124 frames.  As measured now: 0.009 / 0.016 / 0.022 degrees,
# valid 190 / 172 / 171 of 191.
body=$(sed -n 's/^grey = \([0-9]*\).*/\1/p' tests/scenes/h_front800.ini)
tape=$(sed -n 's/^tape_grey = \([0-9]*\).*/\1/p' tests/scenes/h_front800.ini)
sed -e '/^\[camera\]/a mirror = 1' -e "s/^grey = .*/grey = $tape/" \
  -e "s/^tape_grey = .*/tape_grey = $body/" tests/scenes/h_front800.ini >"$d/front.ini"
if film_take "$d/front.ini" 111 "$d/front" &&
  "$D" "$d/front.json" --facing left --tapes dark -o "$d/front.sto" 2>>"$d/front.err"; then
  score_take dark_tapes_front800_legs "$d/front.sto" "$d/front.truth.sto" 0.03 0.05 0.05 180 160 160
else
  fail dark_tapes_front800_legs "$(cat "$d/front.err")"
fi
