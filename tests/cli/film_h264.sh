# Film compressed as phones and camcorders compress it: the shipped scene
# and a held-out bench scene written by kip-synth as H.264 in MP4 (an
# inter-frame codec at libx264's default quality, some 0.1 Mbit/s here),
# timed by kip-ingest and digitized as any other take, against
# kip-synth's truth.  The seeds are fixed.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_h264
rm -rf "$d"
mkdir -p "$d"
# h264_take SCENE SEED STEM: STEM.mp4, its truth, STEM.json, STEM.sto
h264_take() {
  "$KIP_BIN/kip-synth" data/kipup.sto --scene "$1" --seed "$2" -o "$3.mp4" \
    2>"$3.err" &&
    "$KIP_BIN/kip-ingest" "$3.mp4" --strobe-hz 13.44 -o "$3.json" 2>>"$3.err" &&
    "$KIP_BIN/kip-digitize" "$3.json" -o "$3.sto" 2>>"$3.err"
}
# score NAME STO TRUTH RMS_PHI RMS_THETA RMS_PSI MIN_VALID: no valid angle
# a degree off, the RMS within the bounds, each angle valid in as many
# frames at least
score() {
  set -- "$@" $(take_score "$2" "$3")
  if awk -v b1="$4" -v b2="$5" -v b3="$6" -v m="$7" -v a="$8" -v b="$9" \
    -v c="${10}" -v n1="${11}" -v n2="${12}" -v n3="${13}" -v bad="${14}" \
    'BEGIN { exit !(bad == 0 && a <= b1 && b <= b2 && c <= b3 && n1 >= m && n2 >= m && n3 >= m) }'; then
    pass "$1"
  else
    fail "$1" "rms $8 $9 ${10} deg, valid ${11} ${12} ${13}, ${14} valid angles a degree off"
  fi
}
if h264_take data/scene.ini 5 "$d/sample" && grep -q avc1 "$d/sample.mp4"; then
  # As measured: RMS 0.077 / 0.167 / 0.163 degrees, valid in 131 / 121 /
  # 123 of 132 frames (the same take as MJPG: 0.043 / 0.100 / 0.090, 130
  # / 129 / 129); the bounds about twice the RMS.
  score h264_sample_measured "$d/sample.sto" "$d/sample.truth.sto" 0.15 0.3 0.3 112
else
  fail h264_sample_measured "$(cat "$d/sample.err")"
fi
if h264_take tests/scenes/h_grad640.ini 81 "$d/grad" && grep -q avc1 "$d/grad.mp4"; then
  # As measured: 0.035 / 0.105 / 0.107 degrees, valid 132 / 128 / 128
  score h264_held_out_measured "$d/grad.sto" "$d/grad.truth.sto" 0.07 0.2 0.2 118
else
  fail h264_held_out_measured "$(cat "$d/grad.err")"
fi
expect_refusal h264_other_name 2 "take.mov: want NAME.avi" "$d/take.mov" -- \
  "$KIP_BIN/kip-synth" data/kipup.sto --scene data/scene.ini -o "$d/take.mov"
