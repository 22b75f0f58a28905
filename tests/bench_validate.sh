#!/bin/sh
# Timing of kip-validate's uncertainty (make bench): the shipped kip-up
# take reduced as make demo reduces it (kip-ingest with the strobe clip,
# kip-digitize, kip-smooth with the rods' calibration as the claim's
# floor), then validated with restarts at 0.6, 1.2, 1.8 s: without the
# propagation, with the default Monte Carlo (200 draws) on one thread and
# on the default threads (one per CPU; the target: under 1 s on two cores),
# and by forward sensitivities.  Best of REPS runs (default 3), wall time,
# the whole program.
: "${KIP_BIN:?}"
reps=${REPS:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
HZ=13.44
if ! "$KIP_BIN/kip-ingest" data/kipup.take.avi --strobe-hz $HZ \
  --calibration data/strobe.calib.avi -o "$work/take.json" 2>"$work/err" ||
  ! "$KIP_BIN/kip-digitize" "$work/take.json" -o "$work/angles.sto" 2>>"$work/err" ||
  ! "$KIP_BIN/kip-synth" --rods 10,-35,60,-80 --duration 2 --scene data/scene.ini \
    -o "$work/rods.avi" 2>>"$work/err" ||
  ! "$KIP_BIN/kip-ingest" "$work/rods.avi" --strobe-hz $HZ -o "$work/rods.json" 2>>"$work/err" ||
  ! "$KIP_BIN/kip-digitize" calibrate "$work/rods.json" --rods 10,-35,60,-80 \
    -o "$work/rods.ini" >/dev/null 2>>"$work/err" ||
  ! "$KIP_BIN/kip-smooth" "$work/angles.sto" --columns phi,theta,psi \
    --calibration "$work/rods.ini" -o "$work/smoothed.sto" 2>>"$work/err"; then
  echo "bench_validate: the film failed: $(tail -n 1 "$work/err")"
  exit 0
fi
now() { date +%s.%N; }
best() { # args... -> best wall seconds
  b=""
  r=0
  while [ $r -lt "$reps" ]; do
    t0=$(now)
    "$KIP_BIN/kip-validate" "$work/smoothed.sto" --restart 0.6,1.2,1.8 \
      -o "$work/v.sto" "$@" >/dev/null 2>&1 || return 1
    t1=$(now)
    b=$(awk -v a="$t0" -v c="$t1" -v b="$b" 'BEGIN { d = c - a; if (b == "" || d < b) b = d; printf "%.3f", b }')
    r=$((r + 1))
  done
  echo "$b"
}
n=$(sed -n 's/^nRows=//p' "$work/smoothed.sto")
echo "kip-validate, the shipped kip-up film ($n frames, 4 segments), best of $reps runs:"
echo "  no propagation:                  $(best --propagate none) s"
echo "  Monte Carlo, 200 draws, 1 thread: $(best --threads 1) s"
echo "  Monte Carlo, 200 draws, $(getconf _NPROCESSORS_ONLN 2>/dev/null || echo '?') threads (default): $(best) s   (target: under 1 s on two cores)"
echo "  forward sensitivities:           $(best --propagate sensitivity) s"
echo "  verdict: $(sed -n 's/^verdict=//p' "$work/v.sto" | cut -c1-100)"
