#!/bin/sh
# make bench, film part: the strobe timing over many seeds (error,
# reported sd, coverage of truth within 2 sd) and kip-digitize's throughput
# beside the time OpenCV needs only to decode the same take.
# KIP_FILM_SEEDS (default 40) sets the number of seeds per case.
: "${KIP_BIN:?}"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
N=${KIP_FILM_SEEDS:-40}
HZ=13.44
S=$KIP_BIN/kip-synth I=$KIP_BIN/kip-ingest D=$KIP_BIN/kip-digitize

num() { sed -n "s/^  \"$2\": \([-0-9.eE+]*\),*$/\1/p" "$1"; }

# study RATE KIND: KIND take = 2.5 s of the swing with the lamp in shot
# (about half the flashes fall in the closed shutter); calib = 10 s, lamp
# only.
study() {
  fr=$1 kind=$2 seed=1
  : >"$T/res"
  while [ $seed -le "$N" ]; do
    if [ "$kind" = take ]; then
      "$S" data/swing.sto --scene data/scene.ini --frame-rate "$fr" \
        --duration 2.5 --seed $seed -o "$T/c.avi" 2>/dev/null
    else
      "$S" --lamp-only --duration 10 --scene data/scene.ini --frame-rate "$fr" \
        --seed $seed -o "$T/c.avi" 2>/dev/null
    fi
    if "$I" "$T/c.avi" --strobe-hz $HZ -o "$T/c.json" 2>"$T/err"; then
      echo "$(num "$T/c.json" frame_rate) $(num "$T/c.json" frame_rate_sd)" >>"$T/res"
    else
      echo "refused $(cat "$T/err")" >>"$T/res"
    fi
    seed=$((seed + 1))
  done
  awk -v F="$fr" -v K="$kind" '
    /^refused/ { bad++; next }
    { e = ($1 - F) / F * 100; z = ($1 - F) / $2; n++
      if (z < 0) z = -z; if (z <= 2) c++
      ae = e < 0 ? -e : e; if (ae > m) m = ae; s += e * e; sd += $2 / F * 100 }
    END { printf "  %5s frames/s, %-5s: %2d seeds: rms error %.4f %%, max %.4f %%, mean sd %.4f %%, truth within 2 sd in %d/%d%s\n",
          F, K, n + bad, n ? sqrt(s / n) : 0, m, n ? sd / n : 0, c, n,
          bad ? sprintf(" (%d refused)", bad) : "" }' "$T/res"
}

echo "kip-ingest frame rate from the strobe ($HZ Hz), over $N seeds:"
for fr in 32 62.1; do
  study $fr take
  study $fr calib
done

best() { # best of 5: the smallest frames/s figure is the noisiest
  sort -g | tail -1
}
# ratio TAKE.json LABEL: kip-digitize's time, chain fit and all, over the
# time it takes only to decode the same take (best of 5 each)
ratio() {
  dig=$(for i in 1 2 3 4 5; do "$D" "$1" -o "$T/k.sto" -v 2>&1 |
    sed -n 's/.*digitized in .*: \([0-9.]*\) frames\/s/\1/p'; done | best)
  dec=$(for i in 1 2 3 4 5; do "$D" --decode-only "$1" |
    sed -n 's/.*: \([0-9.]*\) frames\/s/\1/p'; done | best)
  echo "kip-digitize, $2:"
  echo "  digitize:     $dig frames/s (decode, tapes, references, chain fit, sd, output)"
  echo "  decode only:  $dec frames/s"
  awk -v a="$dig" -v b="$dec" 'BEGIN { printf "  digitize costs %.2f x decode (target: at most 1.5)\n", b / a }'
}
"$I" data/kipup.take.avi --strobe-hz $HZ --calibration data/strobe.calib.avi \
  -o "$T/k.json" 2>/dev/null
ratio "$T/k.json" "sample kip-up ($(num "$T/k.json" frames) frames at 62.1 frames/s, 320x240 MJPG)"
"$S" data/kipup.sto --scene tests/scenes/t_hd.ini -o "$T/hd.avi" 2>/dev/null &&
  "$I" "$T/hd.avi" --strobe-hz $HZ -o "$T/hd.json" 2>/dev/null &&
  ratio "$T/hd.json" "the kip-up at 1280x720 (tests/scenes/t_hd.ini, 250 px/m)"
"$S" data/kipup.sto --scene data/scene.ini --seed 5 -o "$T/k264.mp4" 2>/dev/null &&
  "$I" "$T/k264.mp4" --strobe-hz 13.44 -o "$T/k264.json" 2>/dev/null &&
  ratio "$T/k264.json" "the sample scene as H.264 MP4 (320x240)"
exit 0
