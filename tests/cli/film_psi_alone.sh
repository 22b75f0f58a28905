# psi is the legs' line against the torso's: where the arm's line was
# left out for its sd (the torso turned from the shoulder it placed, its
# share of the turn weighed with that sd) or for too little of its tape
# (the torso not turned), the torso still measures psi with the legs.  A scene drawn at random (tests/sweep_scenes.sh,
# seed 10, the fourth: 200 frames/s, 320x240 at 66 px/m, wide tapes) whose
# short arm tape is left out in a few dozen frames; against
# kip-synth's truth, psi valid in those, none a degree off.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_psi_alone
rm -rf "$d"
mkdir -p "$d"
cat >"$d/scene.ini" <<'INI'
[image]
width = 320
height = 240
pixels_per_metre = 66
[camera]
frame_rate = 200
shutter = 0.69
subframes = 12
roll_deg = -4.0
noise_sigma = 1.7
vignetting = 0.03
jpeg_quality = 58
seed = 1004
flicker = 0.02
[bar]
x = 154
y = 56
[background]
left = 146
right = 106
window_x = 99
texture = 20
gradient_x = 10
gradient_y = -25
[body]
grey = 87
tape_grey = 214
tape_width = 0.050
torso_tape_offset = 0
arm_tapes = 2
width_scale = 1.01
tape_caps = butt
[strobe]
x = 16
y = 16
radius = 7
off = 70
on = 250
hz = 13.44
flash = 0.0005
INI
if film_take "$d/scene.ini" 1004 "$d/take" --visibility &&
  "$KIP_BIN/kip-digitize" "$d/take.json" -o "$d/take.sto" 2>>"$d/take.err"; then
  # frames with phi left out and psi valid; of those, and of all, psi a
  # degree off; psi valid among the frames whose tapes are 70 % visible
  r=$(take_rows "$d/take.sto" "$d/take.truth.sto" | awk '
    { e = ($3 - $12) * 57.29578; off = $3 != "nan" && (e > 1 || e < -1) }
    $1 == "nan" && $3 != "nan" { alone++; bad_alone += off }
    { bad += off }
    $15 >= 0.7 { vis++; ok += $3 != "nan" }
    END { printf "%d %d %d %d %d\n", alone, bad_alone, bad, ok, vis }')
  set -- $r
  # as measured: 21 such frames (10 left out for the arm's sd, 11 for
  # too little of it), 374 of 382 valid (363 with the first alone, 354
  # with neither); 14, 373 of 382 valid, since a cross-section's pixels
  # weigh by the tape's cover (digitize/chain.c), the arm left out less
  if [ "$1" -ge 10 ] && [ "$2" -eq 0 ] && [ "$3" -eq 0 ] && [ $((100 * $4)) -ge $((96 * $5)) ]; then
    pass psi_without_the_arm
  else
    fail psi_without_the_arm "psi alone in $1 frames ($2 a degree off), $3 off in all, valid $4 of $5"
  fi
else
  fail psi_without_the_arm "$(cat "$d/take.err")"
fi
