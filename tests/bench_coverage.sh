#!/bin/sh
# Honest error bars from film to rates (make bench): kip-synth renders
# the sample kip-up (and swing) under a range of scenes, each take goes
# through kip-ingest, kip-digitize and kip-smooth with their defaults, and
# tests/coverage.c compares the smoothed series with the truth: the +-1 sd
# coverage of the values (the take's truth file) and of the rates (the
# motion it was rendered from, data/kipup.sto or data/swing.sto, at each
# frame's mid-exposure), over the interior frames (all but 10 at either
# end), and the rate error as a percentage of the RMS rate; frames
# kip-smooth left as gaps (--max-gap: no estimate, so neither covered nor
# missed) are counted per angle in the last column.  The target of
# the project: coverage of values and of rates in 0.60-0.76 pooled over
# phi, theta and psi, rate error at most 10 %.  The shipped take is
# measured as the demo reduces it (timed by the strobe clip, smoothed with
# the rods' calibration) and with the defaults alone.
#
#   KIP_BIN=build/rel/bin KIP_TESTBIN=build/rel/tests sh tests/bench_coverage.sh
#
# SMOOTH_ARGS adds options to every kip-smooth run; KEEP=DIR keeps the
# takes and series there.  Each scene takes a few seconds.
: "${KIP_BIN:?}"
: "${KIP_TESTBIN:=$(dirname "$KIP_BIN")/tests}"
cov=$KIP_TESTBIN/coverage
if [ ! -x "$cov" ]; then
  echo "bench_coverage: $cov not built (make bench builds it)" >&2
  exit 1
fi
if [ -n "$KEEP" ]; then
  work=$KEEP
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
HZ=13.44

# scene NAME MOTION FPS SHUTTER NOISE ROLL SEED JPEG: a copy of
# data/scene.ini with the camera's keys replaced.
scene() {
  awk -v fps="$3" -v sh="$4" -v no="$5" -v ro="$6" -v se="$7" -v jq="$8" '
    /^\[/ { sec = $0 }
    sec == "[camera]" && /^frame_rate *=/ { print "frame_rate = " fps; next }
    sec == "[camera]" && /^shutter *=/ { print "shutter = " sh; next }
    sec == "[camera]" && /^noise_sigma *=/ { print "noise_sigma = " no; next }
    sec == "[camera]" && /^roll_deg *=/ { print "roll_deg = " ro; next }
    sec == "[camera]" && /^seed *=/ { print "seed = " se; next }
    sec == "[camera]" && /^jpeg_quality *=/ { print "jpeg_quality = " jq; next }
    { print }' data/scene.ini >"$work/$1.scene.ini"
}

# evaluate NAME SMOOTHED TRUTH MOTION ANGLES LABEL: one table line, and
# the pooled sums appended to $work/pool.
evaluate() {
  name=$1
  "$cov" "$2" "$3" "$4" "$5" >"$work/$name.cov" || return 1
  awk -v label="$6" -v valid="$7" '
    $1 == "sums" { n += $2; iv += $3; ir += $4; e2 += $5; t2 += $6; next }
    { for (i = 2; i <= NF; i++) { split($i, kv, "="); v[$1, kv[1]] = kv[2] } }
    END {
      printf "%-34s %-9s %5.3f %5.3f  %5.3f/%5.3f/%5.3f  %5.3f/%5.3f/%5.3f  %5.2f  %4.1f/%4.1f/%4.1f  z %4.2f/%4.2f/%4.2f  left %d/%d/%d\n",
        label, valid, iv / n, ir / n,
        v["phi", "cov_val"], v["theta", "cov_val"], v["psi", "cov_val"],
        v["phi", "cov_rate"], v["theta", "cov_rate"], v["psi", "cov_rate"],
        100 * sqrt(e2 / t2),
        v["phi", "rate_err_pct"], v["theta", "rate_err_pct"], v["psi", "rate_err_pct"],
        v["phi", "z_rate_sd"], v["theta", "z_rate_sd"], v["psi", "z_rate_sd"],
        v["phi", "left"], v["theta", "left"], v["psi", "left"]
    }' "$work/$name.cov"
  grep '^sums' "$work/$name.cov" >>"$work/pool"
}

valid_frames() {
  sed -n 's/^valid_frames=\([0-9]*\) of \([0-9]*\).*/\1\/\2/p' "$1"
}

# take NAME MOTION FPS SHUTTER NOISE ROLL SEED JPEG
take() {
  name=$1 motion=$2
  scene "$@"
  if ! "$KIP_BIN/kip-synth" "$motion" --scene "$work/$name.scene.ini" \
    -o "$work/$name.avi" 2>"$work/$name.err" ||
    ! "$KIP_BIN/kip-ingest" "$work/$name.avi" --strobe-hz $HZ \
      -o "$work/$name.json" 2>>"$work/$name.err" ||
    ! "$KIP_BIN/kip-digitize" "$work/$name.json" \
      -o "$work/$name.angles.sto" 2>>"$work/$name.err" ||
    ! "$KIP_BIN/kip-smooth" "$work/$name.angles.sto" $SMOOTH_ARGS \
      -o "$work/$name.smoothed.sto" 2>>"$work/$name.err"; then
    printf '%-34s failed: %s\n' "$name" "$(tail -n 1 "$work/$name.err")"
    return
  fi
  evaluate "$name" "$work/$name.smoothed.sto" "$work/$name.truth.sto" \
    "$motion" "$work/$name.angles.sto" \
    "$name $3fps sh$4 n$5 r$6" "$(valid_frames "$work/$name.angles.sto")"
}

echo "kip-smooth error bars on kip-synth takes (interior frames; value, rate: +-1 sd coverage; rate error % of RMS rate)"
echo "smoother: kip-smooth ANGLES $SMOOTH_ARGS (defaults otherwise)"
printf '%-34s %-9s %-5s %-5s  %-17s  %-17s  %-5s  %-14s  %-16s  %s\n' \
  "scene (fps, shutter, noise, roll)" valid val rate "val phi/th/psi" \
  "rate phi/th/psi" "err%" "err% phi/th/psi" "rate z-sd" "left as gaps"
: >"$work/pool"
#    name     motion          fps   shutter noise roll seed jpeg
take k62     data/kipup.sto  62.1  0.5     2     2.5  11   85
take k32a    data/kipup.sto  32    0.3     1     0    12   85
take k32b    data/kipup.sto  32    0.9     4     -3   13   85
take k62b    data/kipup.sto  62.1  0.8     5     -1.5 14   60
take k100a   data/kipup.sto  100   0.3     2     4    15   85
take k100b   data/kipup.sto  100   0.9     6     1    16   70
take s32     data/swing.sto  32    0.5     2     2.5  17   85
pooled() {
  awk -v label="$1" '{ n += $2; iv += $3; ir += $4; e2 += $5; t2 += $6 }
    END { printf "%-34s %-9s %5.3f %5.3f  %38s %5.2f\n", label, "", iv / n, ir / n, "", 100 * sqrt(e2 / t2) }' "$work/pool"
}
pooled "pooled over the scenes"

# The smoother alone: each take's angles replaced by the truth plus
# Gaussian noise of exactly the sd kip-digitize claims (seeded, valid
# samples only), so that the claim is honest and white by construction
# and what is left is kip-smooth's (its check of the claim, its prior).
# Measured so: at 62.1 and 100 frames/s it covers within the band; at 32
# frames/s the kip-up's torque switches and stop impacts fall between the
# samples, and the rates' bars are too narrow even for an honest claim.
echo "the smoother alone: the truth plus white noise at the claimed sd, smoothed by kip-smooth ANGLES $SMOOTH_ARGS"
honest() {
  awk -v seed="$3" '
    function gauss(u, v) {
      u = rand(); v = rand()
      return sqrt(-2 * log(u > 1e-300 ? u : 1e-300)) * cos(6.283185307179586 * v)
    }
    BEGIN { srand(seed); n = 0; m = 0 }
    FNR == 1 { file++ }
    file == 1 && $1 == "time" { body = 1; next }
    file == 1 && body { tv[n, 1] = $2; tv[n, 2] = $3; tv[n, 3] = $4; n++; next }
    file == 1 { next }
    !inrows { print
      if ($1 == "time") {
        inrows = 1; FS = OFS = "\t"
        for (i = 1; i <= NF; i++) col[$i] = i
        split("phi theta psi", nm, " ")
      }
      next }
    { j = m++
      for (a = 1; a <= 3; a++)
        if ($(col[nm[a] "_reason"]) == 0)
          $(col[nm[a]]) = tv[j, a] + $(col[nm[a] "_sd"]) * gauss()
      print }' "$1" "$2"
}
: >"$work/pool"
seed=100
for name in k62 k32a k32b k62b k100a k100b s32; do
  seed=$((seed + 1)) # each take its own noise
  [ -s "$work/$name.angles.sto" ] || continue
  motion=data/kipup.sto
  [ "$name" = s32 ] && motion=data/swing.sto
  honest "$work/$name.truth.sto" "$work/$name.angles.sto" $seed >"$work/$name.honest.sto"
  if "$KIP_BIN/kip-smooth" "$work/$name.honest.sto" $SMOOTH_ARGS \
    -o "$work/$name.honest.smoothed.sto" 2>"$work/$name.honest.err"; then
    evaluate "$name.honest" "$work/$name.honest.smoothed.sto" \
      "$work/$name.truth.sto" "$motion" "$work/$name.honest.sto" \
      "$name, honest white claim" ""
  else
    printf '%-34s failed: %s\n' "$name" "$(tail -n 1 "$work/$name.honest.err")"
  fi
done
pooled "pooled, honest white claims"

# The shipped take, as make demo reduces it, and with the defaults alone.
d=$work/shipped
mkdir -p "$d"
if "$KIP_BIN/kip-ingest" data/kipup.take.avi --strobe-hz $HZ \
  --calibration data/strobe.calib.avi -o "$d/take.json" 2>"$d/err" &&
  "$KIP_BIN/kip-digitize" "$d/take.json" -o "$d/angles.sto" 2>>"$d/err" &&
  "$KIP_BIN/kip-synth" --rods 10,-35,60,-80 --duration 2 --scene data/scene.ini \
    -o "$d/rods.avi" 2>>"$d/err" &&
  "$KIP_BIN/kip-ingest" "$d/rods.avi" --strobe-hz $HZ -o "$d/rods.json" 2>>"$d/err" &&
  "$KIP_BIN/kip-digitize" calibrate "$d/rods.json" --rods 10,-35,60,-80 \
    -o "$d/rods.calib.ini" >/dev/null 2>>"$d/err" &&
  "$KIP_BIN/kip-smooth" "$d/angles.sto" --columns phi,theta,psi $SMOOTH_ARGS \
    --calibration "$d/rods.calib.ini" -o "$d/demo.sto" 2>>"$d/err" &&
  "$KIP_BIN/kip-smooth" "$d/angles.sto" $SMOOTH_ARGS -o "$d/defaults.sto" 2>>"$d/err"; then
  : >"$work/pool"
  v=$(valid_frames "$d/angles.sto")
  evaluate shipped_demo "$d/demo.sto" data/kipup.take.truth.sto data/kipup.sto \
    "$d/angles.sto" "shipped take, as make demo" "$v"
  evaluate shipped_defaults "$d/defaults.sto" data/kipup.take.truth.sto \
    data/kipup.sto "$d/angles.sto" "shipped take, defaults only" "$v"
  echo "  (rods' angle sd: $(sed -n 's/^angle_sd_deg = \([0-9.e+-]*\).*/\1/p' "$d/rods.calib.ini") deg)"
else
  echo "shipped take: failed: $(tail -n 1 "$d/err")"
fi
echo "raw digitizing error per link (interior valid frames): RMS rad, lag-1 autocorrelation, z-score sd against X_sd where angles.sto has it"
for f in "$work"/*.cov; do
  awk -v s="$(basename "$f" .cov)" '$1 != "sums" {
      for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
      line = line sprintf("  %s %.4f %+.2f %s", $1, v["raw_rms"], v["raw_lag1"], ("raw_z_sd" in v) ? "z" v["raw_z_sd"] : "")
      delete v
    }
    END { printf "  %-18s%s\n", s, line }' "$f"
done
exit 0
