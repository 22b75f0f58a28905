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
if h264_take data/scene.ini 5 "$d/sample" && grep -q avc1 "$d/sample.mp4"; then
  # As measured: RMS 0.073 / 0.175 / 0.172 degrees, valid in 131 / 129 /
  # 129 of 132 frames (with MJPG's error model 0.077 / 0.167 / 0.163 and
  # 131 / 121 / 123; the same take as MJPG: 0.043 / 0.097 / 0.087, 131 /
  # 128 / 128); the bounds about twice the RMS, and 125 frames.
  score_take h264_sample_measured "$d/sample.sto" "$d/sample.truth.sto" 0.15 0.3 0.3 125 125 125
else
  fail h264_sample_measured "$(cat "$d/sample.err")"
fi
if h264_take tests/scenes/h_grad640.ini 81 "$d/grad" && grep -q avc1 "$d/grad.mp4"; then
  # As measured: 0.034 / 0.111 / 0.113 degrees, valid 132 / 129 / 129
  score_take h264_held_out_measured "$d/grad.sto" "$d/grad.truth.sto" 0.07 0.2 0.2 118 118 118
else
  fail h264_held_out_measured "$(cat "$d/grad.err")"
fi
# The codec is read from the video and named in the header, and its sd
# follows the error model's weights for film whose frames are predicted
# from others: over the two takes, the z-scores' sd per angle within
# 0.85-1.15 (as measured 0.96 / 1.07 / 1.03; with MJPG's weights 1.19 /
# 0.98 / 0.87).
zsd=$(for t in sample grad; do take_rows "$d/$t.sto" "$d/$t.truth.sto"; done |
  awk '{ for (k = 1; k <= 3; k++) if ($k != "nan") { z = ($k - $(9 + k)) / $(3 + k); s[k] += z * z; n[k]++ } }
    END { printf "%.3f %.3f %.3f\n", sqrt(s[1] / n[1]), sqrt(s[2] / n[2]), sqrt(s[3] / n[3]) }')
if grep -q '^codec=avc1 (predicts frames from others' "$d/sample.sto" &&
  echo "$zsd" | awk '{ for (k = 1; k <= 3; k++) if ($k < 0.85 || $k > 1.15) exit 1 }'; then
  pass h264_sd_honest
else
  fail h264_sd_honest "z-scores' sd $zsd; $(grep '^codec' "$d/sample.sto")"
fi
expect_refusal h264_other_name 2 "take.mov: want NAME.avi" "$d/take.mov" -- \
  "$KIP_BIN/kip-synth" data/kipup.sto --scene data/scene.ini -o "$d/take.mov"
# --error-model overrides the codec's kind: inter-frame is what auto chose
# for this H.264 take (the same rows), intra-frame claims less (MJPG's
# weights: the arm's sd smaller in most frames), and the header says the
# weights were chosen by hand.
em() {
  "$KIP_BIN/kip-digitize" "$d/sample.json" --error-model "$1" -o "$d/em_$1.sto" 2>"$d/em_$1.err" &&
    sed '1,/^endheader/d' "$d/em_$1.sto" >"$d/em_$1.rows"
}
if em inter-frame && em intra-frame &&
  sed '1,/^endheader/d' "$d/sample.sto" | cmp -s - "$d/em_inter-frame.rows"; then
  # phi_sd is column 5 of 16: in how many frames intra-frame's is smaller
  narrower=$(paste "$d/em_inter-frame.rows" "$d/em_intra-frame.rows" |
    awk -F'\t' 'NR > 1 && $5 != "nan" && $21 != "nan" { n++; if ($21 < $5) m++ } END { printf "%d %d\n", m, n }')
  if grep -q '^codec=avc1 (--error-model intra-frame' "$d/em_intra-frame.sto" &&
    echo "$narrower" | awk '{ exit !($2 > 100 && $1 > 0.8 * $2) }'; then
    pass h264_error_model_chosen
  else
    fail h264_error_model_chosen "phi_sd smaller in $narrower frames; $(grep '^codec' "$d/em_intra-frame.sto")"
  fi
else
  fail h264_error_model_chosen "inter-frame's rows differ from auto's: $(cat "$d/em_inter-frame.err" "$d/em_intra-frame.err")"
fi
expect_refusal h264_error_model_unknown 2 "--error-model 'mp4': auto, intra-frame or inter-frame" "$d/none.sto" -- \
  "$KIP_BIN/kip-digitize" "$d/sample.json" --error-model mp4 -o "$d/none.sto"
