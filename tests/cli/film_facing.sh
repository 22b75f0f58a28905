# Film taken from the performer's other side (kip-synth's camera.mirror:
# every frame flipped left to right, the truth as the conventions have it):
# kip-digitize --facing left measures it as well as the shipped scene's
# film, and without the option its angles are the mirrored ones and it
# says so on stderr.  The truth is kip-synth's; the seed is fixed.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_facing
rm -rf "$d"
mkdir -p "$d"
sed '/^\[camera\]/a mirror = 1' data/scene.ini >"$d/mirror.ini"
film_take data/scene.ini 5 "$d/plain" || fail facing_plain_take "$(cat "$d/plain.err")"
film_take "$d/mirror.ini" 5 "$d/mirror" || fail facing_mirror_take "$(cat "$d/mirror.err")"

D=$KIP_BIN/kip-digitize
"$D" "$d/mirror.json" --facing left -o "$d/left.sto" 2>"$d/left.err"
rc_left=$?
"$D" "$d/mirror.json" -o "$d/right.sto" 2>"$d/right.err"
rc_right=$?
"$D" "$d/plain.json" -o "$d/plain.sto" 2>"$d/plain.err"
rc_plain=$?

# As measured: RMS 0.042 / 0.098 / 0.089 degrees mirrored with --facing
# left (131 / 129 / 129 of 132 frames valid), 0.043 / 0.100 / 0.090 on the
# same take unmirrored (130 / 129 / 129); the bounds about twice those.
if [ $rc_left -eq 0 ] && [ -s "$d/left.sto" ]; then
  score_take facing_left_measures_mirrored_film "$d/left.sto" "$d/mirror.truth.sto" 0.1 0.2 0.2 125 125 125
else
  fail facing_left_measures_mirrored_film "exit $rc_left: $(cat "$d/left.err")"
fi

# the same fit, facing right: every angle the negative, every sd the same
if [ $rc_right -eq 0 ] && [ -s "$d/right.sto" ]; then
  take_rows "$d/left.sto" "$d/mirror.truth.sto" >"$d/left.rows"
  take_rows "$d/right.sto" "$d/mirror.truth.sto" >"$d/right.rows"
  # take_rows' 18 fields of each, side by side
  r=$(paste -d' ' "$d/left.rows" "$d/right.rows" |
    awk '{ for (k = 1; k <= 3; k++) {
        if ($k == "nan" || $(18 + k) == "nan") { if ($k != $(18 + k)) bad++; continue }
        if ($k + $(18 + k) != 0 || $(3 + k) != $(21 + k)) bad++; n++ } }
      END { printf "%d %d", bad, n }')
  set -- $r
  if [ "${1:-x}" = 0 ] && [ "${2:-0}" -ge 375 ]; then
    pass facing_right_is_the_mirror
  else
    fail facing_right_is_the_mirror "$1 of $2 angles not the negative of --facing left's"
  fi
else
  fail facing_right_is_the_mirror "exit $rc_right: $(cat "$d/right.err")"
fi
echo "$(grep -c 'note: theta is negative.*--facing left' "$d/right.err") \
$(grep -c . "$d/plain.err") $(grep -c . "$d/left.err") $rc_plain" >"$d/notes"
if [ "$(cat "$d/notes")" = "1 0 0 0" ]; then
  pass facing_hint_on_stderr
else
  fail facing_hint_on_stderr "notes (mirrored, plain, --facing left; plain's exit) $(cat "$d/notes"): $(cat "$d/right.err" "$d/plain.err")"
fi
if grep -q '^facing=left' "$d/left.sto" && grep -q '^facing=right' "$d/plain.sto"; then
  pass facing_in_header
else
  fail facing_in_header "$(grep '^facing' "$d/left.sto" "$d/plain.sto")"
fi
expect_refusal facing_bad_value 2 "--facing 'up': right or left" "$d/bad.sto" -- \
  "$D" "$d/plain.json" --facing up -o "$d/bad.sto"
