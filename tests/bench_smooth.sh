#!/bin/sh
# Timing of kip-smooth: a 3-column, 150-sample series with GCV selection,
# and one of 2,000 samples; the time should grow linearly with the length.
# The series with X_sd columns (a claimed sd per sample, as kip-digitize
# writes them: the default path, REML with the claim checked and AR(1)
# errors) is the one the target is set for: 3 columns x 2000 samples
# under 20 ms a run.
#
#   KIP_BIN=build/rel/bin sh tests/bench_smooth.sh
#
# Series: three kip-up-like angles at 62.1 Hz with 1 degree of noise.  Each
# size is run REPS times (default 5; the target's series TARGET_REPS times,
# default 15) and the best wall time is reported, with the time per sample
# (and for the target's series the median too);
# the spline (GCV over the whole range of p, band
# solves, propagated error at every sample) should be O(n).  The other
# methods are timed for comparison: the Butterworth filter passes an
# impulse per sample through the filter on a window as long as its impulse
# response, O(n w), for the error propagation and, at every cutoff the GCV
# scan does not rule out from the residual alone, for the traces.
: "${KIP_BIN:?}"
prog="$KIP_BIN/kip-smooth"
reps=${REPS:-5}
target_reps=${TARGET_REPS:-15}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

make_series() { # n out [sd]: with sd, X_sd columns and AR(1) noise
  awk -v n="$1" -v withsd="${3:-}" 'BEGIN {
    srand(1); pi = 3.14159265358979; s = pi / 180; rho = 0.4
    print "bench"; print "version=1"; print "nRows=" n
    print "nColumns=" (withsd ? 7 : 4)
    print "inDegrees=no"; print "endheader"
    print "time\tphi\ttheta\tpsi" (withsd ? "\tphi_sd\ttheta_sd\tpsi_sd" : "")
    u1 = u2 = u3 = 0
    for (i = 0; i < n; i++) {
      t = i / 62.1
      # Box-Muller noise of 1 degree
      g1 = sqrt(-2 * log(1 - rand())) * cos(2 * pi * rand())
      g2 = sqrt(-2 * log(1 - rand())) * cos(2 * pi * rand())
      g3 = sqrt(-2 * log(1 - rand())) * cos(2 * pi * rand())
      sd = s
      if (withsd) { # 0.5-1.5 degrees, AR(1) of lag-one correlation 0.4
        sd = s * (1 + 0.5 * sin(0.7 * t))
        g1 = u1 = rho * u1 + sqrt(1 - rho * rho) * g1
        g2 = u2 = rho * u2 + sqrt(1 - rho * rho) * g2
        g3 = u3 = rho * u3 + sqrt(1 - rho * rho) * g3
      }
      printf "%.6f\t%.6f\t%.6f\t%.6f", t,
        -1.5 * (1 - cos(pi * t / 2.2)) + 0.3 * sin(10 * t) + sd * g1,
        0.3 + 1.3 * (1 - cos(pi * t / 2.2)) + 0.3 * sin(12 * t) + sd * g2,
        0.55 * sin(14.5 * t + 0.3) + sd * g3
      if (withsd)
        printf "\t%.6g\t%.6g\t%.6g", sd, sd, sd
      printf "\n"
    }
  }' >"$2"
}

now() { date +%s.%N; }

# The timer's own cost: date is a program, and the interval between two of
# its readings holds the end of the first date and the start of the second
# (some 4-5 ms on the machine the target is set on, a quarter of it).  The
# least of 15 empty pairs is measured once and subtracted from every run:
# the least, so that what is subtracted is never more than a run's own
# pair cost and the times stay upper bounds.
overhead=$(
  r=0
  while [ $r -lt 15 ]; do
    t0=$(now)
    t1=$(now)
    echo "$t0 $t1"
    r=$((r + 1))
  done | awk '{ d = $2 - $1; if (NR == 1 || d < m) m = d } END { printf "%.6f", m }'
)

run_times() { # file args... -> one wall time a line, the timer's cost off
  f=$1
  shift
  r=0
  while [ $r -lt "$reps" ]; do
    t0=$(now)
    "$prog" "$f" -o "$work/out.sto" "$@" || exit 1
    t1=$(now)
    awk -v a="$t0" -v b="$t1" -v o="$overhead" 'BEGIN { printf "%.6f\n", b - a - o }'
    r=$((r + 1))
  done
}

best_time() { # file args... -> seconds (best of reps)
  run_times "$@" | sort -n | head -n 1
}

best_median() { # file args... -> "best median" seconds of reps
  run_times "$@" | sort -n | awk '{ t[NR] = $1 } END {
    m = NR % 2 ? t[(NR + 1) / 2] : 0.5 * (t[NR / 2] + t[NR / 2 + 1])
    printf "%.4f %.4f", t[1], m }'
}

make_series 150 "$work/s150.sto"
make_series 2000 "$work/s2000.sto"
make_series 8000 "$work/s8000.sto"
make_series 150 "$work/d150.sto" sd
make_series 2000 "$work/d2000.sto" sd
make_series 8000 "$work/d8000.sto" sd

report() { # label args...
  label=$1
  shift
  pre=${PRE:-s}
  a=$(best_time "$work/${pre}150.sto" "$@")
  b=$(best_time "$work/${pre}2000.sto" "$@")
  awk -v l="$label" -v a="$a" -v b="$b" 'BEGIN {
    printf "%-34s 150 samples %7.4f s (%6.1f us/sample)   2000 samples %7.4f s (%6.1f us/sample)   ratio %.1f (linear: 13.3)\n",
      l, a, 1e6 * a / 450, b, 1e6 * b / 6000, b / a
  }'
}

echo "kip-smooth bench: 3 columns at 62.1 Hz, best of $reps runs ($target_reps for X_sd columns; wall time, whole program)"
echo "timer's own cost (least of 15 empty pairs of date calls, subtracted from every time): $overhead s"
best=$(
  r=0
  while [ $r -lt "$reps" ]; do
    t0=$(now)
    "$prog" --version >/dev/null
    t1=$(now)
    awk -v a="$t0" -v b="$t1" -v o="$overhead" 'BEGIN { printf "%.6f\n", b - a - o }'
    r=$((r + 1))
  done | sort -n | head -n 1
)
echo "program start-up alone (--version): $best s"

reps0=$reps
reps=$target_reps
PRE=d report "spline quintic, X_sd columns (REML)" --method spline
reps=$reps0
PRE=d report "  the same, --rho 0" --method spline --rho 0
report "spline quintic, robust GCV" --method spline
report "spline quintic, plain GCV" --method spline --gcv-gamma 1
report "spline cubic, robust GCV" --method spline --order cubic
report "spline quintic, --sigma-deg 1" --method spline --sigma-deg 1
report "butterworth, robust GCV" --method butterworth
report "butterworth, residual analysis" --method butterworth --select residual
report "savgol 7/3" --method savgol

# Start-up and reading dominate at 150 samples; the slope shows between
# 2000 and 8000 samples (4x the samples: linear means 4x the time).
a=$(best_time "$work/s2000.sto")
b=$(best_time "$work/s8000.sto")
awk -v a="$a" -v b="$b" 'BEGIN {
  printf "spline quintic, robust GCV: 2000 -> 8000 samples %.4f -> %.4f s, ratio %.2f (linear: 4)\n", a, b, b / a
}'
reps=$target_reps
set -- $(best_median "$work/d2000.sto")
b=$(best_time "$work/d8000.sto")
awk -v a="$1" -v m="$2" -v b="$b" 'BEGIN {
  printf "spline quintic, X_sd columns (REML): 2000 -> 8000 samples %.4f -> %.4f s, ratio %.2f (linear: 4); 2000 samples: median %.4f s; target 3 x 2000 under 0.020 s\n", a, b, b / a, m
}'
