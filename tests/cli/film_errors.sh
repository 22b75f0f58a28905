# The film stages refuse bad takes with one line naming the file (and frame
# where there is one), exit 1, and leave their output as it was; usage
# errors exit 2 (docs/formats.md §1).
. tests/cli/lib.sh
d=$KIP_TMP/film_errors
rm -rf "$d"
mkdir -p "$d"
S=$KIP_BIN/kip-synth I=$KIP_BIN/kip-ingest D=$KIP_BIN/kip-digitize
HZ=13.44
out=$d/take.json

head -c 300000 data/kipup.take.avi >"$d/truncated.avi"
expect_refusal truncated_video 1 "truncated.avi: frame [0-9]+: cannot decode \(truncated" \
  "$out" -- "$I" "$d/truncated.avi" --strobe-hz $HZ -o "$out"

garbage_bytes 65536 3 >"$d/corrupt.avi"
expect_refusal corrupt_video 1 "corrupt.avi: not a video OpenCV can open" "$out" -- \
  "$I" "$d/corrupt.avi" --strobe-hz $HZ -o "$out"

mkdir -p "$d/empty"
expect_refusal empty_image_directory 1 "empty: no image files in the directory" \
  "$out" -- "$I" "$d/empty" --strobe-hz $HZ -o "$out"

expect_refusal missing_video 1 "nothing.avi: cannot open" "$out" -- \
  "$I" "$d/nothing.avi" --strobe-hz $HZ -o "$out"

"$S" data/swing.sto --scene data/scene.ini --duration 2 --no-strobe \
  -o "$d/nostrobe.avi" 2>/dev/null
expect_refusal no_strobe 1 "nostrobe.avi: no strobe lamp found" "$out" -- \
  "$I" "$d/nostrobe.avi" --strobe-hz $HZ -o "$out"

expect_refusal strobe_frequency_mismatch 1 \
  "kipup.take.avi: a 20 Hz strobe times it at .* but the file says 62.1 .*--strobe-hz right" \
  "$out" -- "$I" data/kipup.take.avi --strobe-hz 20 -o "$out"

expect_refusal strobe_roi_without_flashes 1 "no strobe flashes in --strobe-roi" \
  "$out" -- "$I" data/kipup.take.avi --strobe-hz $HZ --strobe-roi 100,200,10,10 -o "$out"

"$S" --lamp-only --duration 0.25 --scene data/scene.ini -o "$d/short.avi" 2>/dev/null
expect_refusal too_few_flashes 1 "short.avi: only [0-9] frames? saw a flash: too few" \
  "$out" -- "$I" "$d/short.avi" --strobe-hz $HZ --strobe-roi 11,11,10,10 -o "$out"

# An image sequence with a frame of another size, and one with a copy.
"$S" --lamp-only --duration 1 --scene data/scene.ini -o "$d/seq/%04d.png" 2>/dev/null
sed 's/^width = 320/width = 200/' data/scene.ini >"$d/small.ini"
"$S" --lamp-only --duration 0.1 --scene "$d/small.ini" -o "$d/small/%04d.png" 2>/dev/null
cp -r "$d/seq" "$d/sized"
cp "$d/small/0002.png" "$d/sized/0007.png"
expect_refusal size_change 1 "sized: frame 7: size changes mid-take \(200x240, the take is 320x240\)" \
  "$out" -- "$I" "$d/sized" --strobe-hz $HZ -o "$out"
cp -r "$d/seq" "$d/dup"
cp "$d/dup/0004.png" "$d/dup/0005.png"
expect_refusal duplicated_frame 1 "dup: frame 5 duplicates frame 4" "$out" -- \
  "$I" "$d/dup" --strobe-hz $HZ -o "$out"
# ... which --allow-duplicates keeps, listed in flagged_frames.
if "$I" "$d/dup" --strobe-hz $HZ --strobe-roi 11,11,10,10 --allow-duplicates \
  -o "$d/dup.json" 2>"$d/err" && grep -q '"flagged_frames": \[5\]' "$d/dup.json"; then
  pass duplicated_frame_flagged
else
  fail duplicated_frame_flagged "$(cat "$d/err")"
fi
printf 'not a png' >"$d/dup/0003.png"
expect_refusal unreadable_frame 1 "dup: frame 3: cannot decode .*0003.png" "$out" -- \
  "$I" "$d/dup" --strobe-hz $HZ -o "$out"

expect_refusal ingest_needs_strobe_hz 2 "--strobe-hz F is required" "$out" -- \
  "$I" data/kipup.take.avi -o "$out"
expect_refusal ingest_unknown_option 2 "unknown option '--fast'" "$out" -- \
  "$I" data/kipup.take.avi --strobe-hz $HZ --fast -o "$out"

# kip-digitize: bad manifests.
ang=$d/angles.sto
expect_refusal digitize_missing_take 1 "none.json: cannot open" "$ang" -- \
  "$D" "$d/none.json" -o "$ang"
printf '{"format": "kipup take 1",\n "frames": 3,}\n' >"$d/bad.json"
expect_refusal digitize_malformed_take 1 "bad.json:2:14: trailing comma before '}'" "$ang" -- \
  "$D" "$d/bad.json" -o "$ang"
"$I" data/swing.take.avi --strobe-hz $HZ -o "$d/swing.json" 2>/dev/null
awk '/"frames": 192/ { sub(/192/, "200") } { print }' "$d/swing.json" >"$d/count.json"
expect_refusal digitize_frame_count 1 "frame_times\" has 192 entries, not frames = 200" \
  "$ang" -- "$D" "$d/count.json" -o "$ang"
sed 's|"video": "data/swing.take.avi"|"video": "data/gone.avi"|' "$d/swing.json" >"$d/gone.json"
expect_refusal digitize_missing_video 1 "gone.avi: cannot open" "$ang" -- \
  "$D" "$d/gone.json" -o "$ang"
expect_refusal digitize_usage 2 "calibrate needs --rods" "$ang" -- \
  "$D" calibrate "$d/swing.json"

# kip-synth: scene and usage errors.
vid=$d/take.avi
sed 's/^noise_sigma/noise_sigmaa/' data/scene.ini >"$d/typo.ini"
expect_refusal synth_unknown_scene_key 1 "typo.ini:[0-9]+: .*noise_sigmaa" "$vid" -- \
  "$S" data/swing.sto --scene "$d/typo.ini" -o "$vid"
expect_refusal synth_needs_scene 2 "--scene FILE is required" "$vid" -- \
  "$S" data/swing.sto -o "$vid"
expect_refusal synth_bad_hide 2 "--hide: unknown tape 'head'" "$vid" -- \
  "$S" data/swing.sto --scene data/scene.ini --hide head,1,2 -o "$vid"

# kip-synth: the variety keys are checked like the others.
sed 's/^torso_tape_offset = 0.068.*/torso_tape_offset = 0.068\ntape_caps = square/' data/scene.ini >"$d/caps.ini"
expect_refusal synth_bad_tape_caps 1 "caps.ini:[0-9]+: body.tape_caps: butt or round" "$vid" -- \
  "$S" data/swing.sto --scene "$d/caps.ini" -o "$vid"
sed 's/^torso_tape_offset = 0.068.*/torso_tape_offset = 0.068\ntorso_span = 0.9, 0.1/' data/scene.ini >"$d/span.ini"
expect_refusal synth_bad_span 1 "span.ini:[0-9]+: body.torso_span: want two fractions" "$vid" -- \
  "$S" data/swing.sto --scene "$d/span.ini" -o "$vid"

# kip-ingest: a telecined film (the file says 30 frames/s, the strobe
# times it at 62.1) is refused, the message naming the way to take it.
"$S" data/swing.sto --scene data/scene.ini --frame-rate 62.1 --duration 2 \
  --container-rate 30 -o "$d/tele.avi" 2>/dev/null
expect_refusal telecined_needs_tolerance 1 \
  "tele.avi: .* but the file says 30 .*telecined .*needs --nominal-tolerance [0-9]+" \
  "$out" -- "$I" "$d/tele.avi" --strobe-hz $HZ -o "$out"

# kip-digitize --corrections: the file is read strictly (FILE:LINE).
"$D" "$d/swing.json" -o "$d/swing.angles.sto" 2>/dev/null
hdr='frame	link	x1	y1	x2	y2'
printf '%s\n3\tarm\t1\t2\t3\n' "$hdr" >"$d/c_fields.tsv"
expect_refusal corrections_fields 1 "c_fields.tsv:2: want 6 tab-separated fields" "$ang" -- \
  "$D" "$d/swing.json" --corrections "$d/c_fields.tsv" -o "$ang"
printf '%s\n3\thead\t1\t2\t30\t40\n' "$hdr" >"$d/c_link.tsv"
expect_refusal corrections_link 1 "c_link.tsv:2: link 'head': one of arm, torso, legs" "$ang" -- \
  "$D" "$d/swing.json" --corrections "$d/c_link.tsv" -o "$ang"
printf '%s\n999\tarm\t1\t2\t30\t40\n' "$hdr" >"$d/c_frame.tsv"
expect_refusal corrections_frame 1 "c_frame.tsv:2: frame '999': not a frame of the take \(0 to 191\)" \
  "$ang" -- "$D" "$d/swing.json" --corrections "$d/c_frame.tsv" -o "$ang"
printf '%s\n3\tarm\t1\t2\t30\t40\n3\tarm\t1\t2\t31\t40\n' "$hdr" >"$d/c_twice.tsv"
expect_refusal corrections_twice 1 "c_twice.tsv:3: frame 3, arm: corrected twice" "$ang" -- \
  "$D" "$d/swing.json" --corrections "$d/c_twice.tsv" -o "$ang"
printf '%s\n3\tarm\t1\tnan\t30\t40\n' "$hdr" >"$d/c_nan.tsv"
expect_refusal corrections_half_nan 1 "c_nan.tsv:2: give both ends, or four nan" "$ang" -- \
  "$D" "$d/swing.json" --corrections "$d/c_nan.tsv" -o "$ang"
expect_refusal corrections_missing 1 "none.tsv: cannot open" "$ang" -- \
  "$D" "$d/swing.json" --corrections "$d/none.tsv" -o "$ang"

# kip-digitize --calibration: the rods' INI, strictly.
printf '[digitize]\nangle_sd_deg = 0.04\n' >"$d/calib_nosd.ini"
expect_refusal digitize_calibration_no_sd 1 "calib_nosd.ini: missing key 'angle_sd'" "$ang" -- \
  "$D" "$d/swing.json" --calibration "$d/calib_nosd.ini" -o "$ang"

# kip-digitize review: a display is needed, the angles must be the take's,
# and its operands are two; nothing is written when it cannot start.
rvc=$d/review.corrections.tsv
cp "$d/swing.angles.sto" "$d/review.sto"
expect_refusal review_no_display 1 "DISPLAY is not set" "$rvc" -- \
  env -u DISPLAY "$D" review "$d/swing.json" "$d/review.sto" --corrections "$rvc"
awk '/^endheader/ { h = NR + 1 } !h || NR <= h + 12' "$d/swing.angles.sto" |
  sed 's/^nRows=.*/nRows=12/' >"$d/short.sto"
expect_refusal review_wrong_angles 1 "short.sto: 12 rows, but the take .*swing.json has 192 frames" \
  "$rvc" -- env DISPLAY=:0 "$D" review "$d/swing.json" "$d/short.sto" --corrections "$rvc"
expect_refusal review_needs_angles 2 "kip-digitize review: missing ANGLES.sto" "$rvc" -- \
  "$D" review "$d/swing.json"

# A take with no window edge behind the performer (the wall one grey) is
# refused, and the message names the remedy; --vertical gives the camera's
# roll instead, and phi is then measured from it as from the edge: within
# 0.1 degree RMS of the truth when the roll given is the scene's own.
awk '/^\[/ { sec = $0 } sec == "[background]" && /^right *=/ { print "right = 95"; next }
  { print }' data/scene.ini >"$d/noedge.ini"
"$S" data/swing.sto --scene "$d/noedge.ini" --duration 1.5 -o "$d/noedge.avi" 2>/dev/null
"$I" "$d/noedge.avi" --strobe-hz $HZ -o "$d/noedge.json" 2>/dev/null
expect_refusal digitize_no_vertical 1 \
  "noedge.avi: no vertical reference: .*; give --vertical DEG, .*the camera's roll" \
  "$ang" -- "$D" "$d/noedge.json" -o "$ang"
expect_refusal digitize_vertical_range 2 "--vertical '60': want DEG \(-45 to 45\)" \
  "$ang" -- "$D" "$d/noedge.json" --vertical 60 -o "$ang"
roll=$(sed -n 's/^roll_deg *= *\([-0-9.]*\).*/\1/p' data/scene.ini)
if "$D" "$d/noedge.json" --vertical "$roll" -o "$d/noedge.sto" 2>"$d/err" &&
  grep -q "^vertical=given: $roll deg" "$d/noedge.sto"; then
  rms=$(phi_errors "$d/noedge.sto" "$d/noedge.truth.sto" |
    awk '$1 != "nan" { s += $1 * $1; n++ } END { printf "%.4f %d", n ? sqrt(s / n) : 99, n }')
  if awk -v r="$rms" 'BEGIN { split(r, a, " "); exit !(a[1] <= 0.1 && a[2] >= 80) }'; then
    pass digitize_vertical_given
  else
    fail digitize_vertical_given "phi RMS error (deg) and frames: $rms"
  fi
else
  fail digitize_vertical_given "$(cat "$d/err")"
fi
