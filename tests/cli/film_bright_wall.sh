# The tapes' width from the take's first frames: the narrowest they show.
# A 32 frames/s take with the shutter open 0.9 (tests/scenes/t_blur32.ini)
# whose wall is brighter than the performer's dark body (body 20, arm 44,
# tapes 207, wall 160 and 115): its first six frames smear every tape to
# 4.5-5.5 px, and from the first alone the width came out 5.1 px, the
# element twice that kept the wall between the limbs, the bar was put 43
# px off and ten frames were valid tens of degrees off.  The truth is
# kip-synth's; the seed is the scene's own.  Last, a take whose one arm
# tape is covered in most frames (kip-synth --hide), whose bar comes out
# 46 px off from 16 lines: kip-digitize says on stderr that the bar
# stands on few lines.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_bright_wall
rm -rf "$d"
mkdir -p "$d"
sed -e 's/^grey = .*/grey = 20/' -e 's/^tape_grey = .*/tape_grey = 207/' \
  -e 's/^left = .*/left = 160/' -e 's/^right = .*/right = 115/' \
  -e '/^tape_grey/a arm_grey = 44' tests/scenes/t_blur32.ini >"$d/scene.ini"
if ! { film_take "$d/scene.ini" 61 "$d/take" &&
  "$KIP_BIN/kip-digitize" "$d/take.json" -o "$d/angles.sto" 2>>"$d/take.err"; }; then
  fail bright_wall_take "$(cat "$d/take.err")"
  exit 0
fi
# As measured: width 2.72 px (the tape is 2.07 px sharp: 0.028 m at 74
# px/m), the bar at (168.05, 67.95) from 53 lines, no valid angle a degree
# off (39 / 25 / 12 of the 67 frames valid).
w=$(sed -n 's/^tapes=.*width \([0-9.]*\) px.*/\1/p' "$d/angles.sto")
bar=$(sed -n 's/^bar=\([0-9.]*\),\([0-9.]*\) px.*/\1 \2/p' "$d/angles.sto")
bad=$(take_score "$d/angles.sto" "$d/take.truth.sto" | awk '{ print $7 }')
if awk -v w="$w" -v b="$bar" -v bad="$bad" 'BEGIN { split(b, p, " ")
    exit !(w > 1.5 && w < 3.5 && (p[1] - 168)^2 + (p[2] - 68)^2 < 1 && bad == 0) }'; then
  pass bright_wall_tape_width_and_bar
else
  fail bright_wall_tape_width_and_bar "width $w px, bar $bar, $bad valid angles a degree off"
fi

# the bar on few lines: a note naming --bar; none on the take above (53)
sed '/^\[body\]/a arm_tapes = 1' data/scene.ini >"$d/one.ini"
if film_take "$d/one.ini" 5 "$d/hidden" --hide lower_arm,10,110 &&
  "$KIP_BIN/kip-digitize" "$d/hidden.json" -o "$d/hidden.sto" 2>"$d/hidden.err" &&
  grep -q 'note: the bar (.*) is where only [0-9]* tape lines of 132 frames meet.*--bar X,Y' "$d/hidden.err" &&
  ! grep -q 'note: the bar' "$d/take.err"; then
  pass bar_on_few_lines_noted
else
  fail bar_on_few_lines_noted "$(grep '^bar' "$d/hidden.sto" | tr '\n' ' ') $(cat "$d/hidden.err" "$d/take.err")"
fi
