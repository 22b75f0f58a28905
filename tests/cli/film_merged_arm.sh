# The arm's two tapes, found apart in some frames and as one stroke in
# others (the gap at the elbow closed): the arm's reach is its far end
# either way.  A scene drawn at random (tests/sweep_scenes.sh, seed 10,
# the tenth: 100 frames/s, 320x240 at 72 px/m, wide tapes on a slim arm)
# at JPEG quality 95, where half the frames show the arm as one stroke:
# taking the lower tape's end for the arm's there put the shoulder at 25
# px from the bar (46 as the take's other renderings have it), the upper
# arm tape became the torso, and 46 of the take's 212 frames were valid.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_merged_arm
rm -rf "$d"
mkdir -p "$d"
cat >"$d/scene.ini" <<'INI'
[image]
width = 320
height = 240
pixels_per_metre = 72
[camera]
frame_rate = 100
shutter = 0.33
subframes = 12
roll_deg = -1.7
noise_sigma = 0.8
vignetting = 0.22
jpeg_quality = 95
seed = 1010
flicker = 0
[bar]
x = 148
y = 76
[background]
left = 148
right = 196
window_x = 118
texture = 0
gradient_x = -12
gradient_y = -6
[body]
grey = 53
tape_grey = 236
tape_width = 0.050
torso_tape_offset = 0
arm_tapes = 2
width_scale = 0.89
tape_caps = round
[strobe]
x = 16
y = 16
radius = 7
off = 70
on = 250
hz = 13.44
flash = 0.0005
INI
if film_take "$d/scene.ini" 1010 "$d/take" &&
  "$KIP_BIN/kip-digitize" "$d/take.json" -o "$d/take.sto" 2>>"$d/take.err"; then
  # as measured: 0.08 / 0.16 / 0.12 degrees RMS, valid in 200 / 189 / 190
  # frames, none a degree off
  score_take arm_one_stroke_or_two "$d/take.sto" "$d/take.truth.sto" \
    0.3 0.3 0.3 180 170 170
else
  fail arm_one_stroke_or_two "$(cat "$d/take.err")"
fi
