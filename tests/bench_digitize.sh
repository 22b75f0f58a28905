#!/bin/sh
# make bench, the digitizer on film it was not tuned on: every scene of
# tests/scenes/ (t_*: used to tune the digitizer and to calibrate its error
# model; h_*: held out of both) rendered by kip-synth with the tapes'
# visibility, timed by kip-ingest, digitized, and scored against the truth:
#
#   rms_*     RMS error over the valid frames, degrees, per angle
#   valid_*   valid frames among those whose tapes (the ones the angle is
#             measured from) are at least 70 % visible, %
#   wrong     frames with a valid angle more than 1 degree off, % of all
#   zsd_*     sd of error / reported sd over the valid frames (when the
#             angles carry phi_sd theta_sd psi_sd)
#
# then, for the scenes whose tapes smeared over more than two tape widths
# in some exposures (kip-synth's smear_* truth), the valid share of the
# visible frames apart for the sharp frames and the smeared ones;
# and then per scene how well the reported sd ranks the valid angles by
# their error (Spearman's rho), beside what an honest sd would rank; last,
# the angles smoothed by kip-smooth with its defaults and its error bars
# scored as tests/bench_coverage.sh scores them (tests/coverage.c, when
# built): +-1 sd coverage of the values and of the rates over the interior
# frames, pooled over the seeds and the three angles (target 0.60-0.76),
# and the rate error in % of the RMS rate (target at most 10).
#
# The targets (the issue's): rms <= 0.3, valid >= 95, wrong <= 0.5, zsd
# 0.9-1.1.  KIP_BENCH_SEEDS (default 2) seeds per scene;
# KIP_BENCH_SCENES (default: all) a list of scene names; KIP_SCENE_DIR
# (default tests/scenes) where they are (tests/bench_sweep.sh's random
# scenes: its own title then, and their pool, r_); KIP_BENCH_KEEP=DIR
# keeps each take's angles and truth there (the error model's calibration,
# tests/calibrate_sd.sh, reads them); KIP_DIGITIZE_OPTS options for
# kip-digitize (tests/bench_setups.sh: --facing left --tapes dark);
# KIP_BENCH_VIDEO the container kip-synth writes (avi, MJPG, default; mp4,
# H.264: tests/bench_h264.sh).  A scene file *.keys (tests/scenes_other)
# is drawn by tests/other_take, a renderer kip-synth shares no code with
# (tests/bench_other.sh), from its KEY=VALUE lines.
: "${KIP_BIN:?}"
S=$KIP_BIN/kip-synth I=$KIP_BIN/kip-ingest D=$KIP_BIN/kip-digitize
TB=${KIP_TESTBIN:-$(dirname "$KIP_BIN")/tests}
SM=$KIP_BIN/kip-smooth COV=$TB/coverage OT=$TB/other_take
T=$(mktemp -d)
. tests/take_rows.sh
trap 'rm -rf "$T"' EXIT
N=${KIP_BENCH_SEEDS:-2}
EXT=${KIP_BENCH_VIDEO:-avi}
KEEP=${KIP_BENCH_KEEP:-}
[ -n "$KEEP" ] && mkdir -p "$KEEP"
SD=${KIP_SCENE_DIR:-tests/scenes}
scenes=${KIP_BENCH_SCENES:-$(for f in "$SD"/*.ini "$SD"/*.keys; do
  case $f in */subject_* | *'*'*) continue ;; esac
  basename "$f" | sed 's/\.[a-z]*$//'
done)}

# render SCENE_FILE SEED VIDEO: the sample kip-up filmed in the scene, with
# the tapes' visibility in VIDEO's truth
render() {
  case $1 in
  *.keys) "$OT" data/kipup.sto -o "$3" $(grep -v '^#' "$1" | grep -v '^seed=') seed="$2" ;;
  *) "$S" data/kipup.sto --scene "$1" --seed "$2" --visibility -o "$3" ;;
  esac
}

# frames ANGLES TRUTH TAKE: one line per frame and angle into $T/frames:
# take, frame, angle, error (deg; nan where not measured), reported sd
# (deg), the visible fraction of the tapes it is measured from, reason,
# those tapes' smear over the exposure (tape widths).
frames() {
  take_rows "$1" "$2" | awk -v take="$3" '
    BEGIN { nm[1] = "phi"; nm[2] = "theta"; nm[3] = "psi"; pi = 3.141592653589793 }
    {
      for (k = 1; k <= 3; k++) {
        m = $k; sd = $(3 + k); t = $(9 + k)
        e = "nan"
        if (m != "nan") {
          e = m - t
          e -= 2 * pi * int(e / (2 * pi) + (e > 0 ? 0.5 : -0.5))
          e = sprintf("%.6f", e * 180 / pi)
        }
        s = sd == "nan" ? "nan" : sprintf("%.6f", sd * 180 / pi)
        printf "%s\t%d\t%s\t%s\t%s\t%.4f\t%s\t%s\n", take, NR - 1, nm[k], e, s, $(12 + k), $(6 + k), $(15 + k)
      }
    }' >>"$T/frames"
}

# table FRAMES: one row per scene (takes TAKE.sSEED pooled).
table() {
  awk -F'\t' '
    { sc = $1; sub(/\.s[0-9]+$/, "", sc)
      if (!(sc in seen)) { seen[sc] = 1; order[++ns] = sc }
      k = $3 == "phi" ? 1 : $3 == "theta" ? 2 : 3
      if (k == 1) fr[sc]++
      ok = $4 != "nan"
      if ($6 >= 0.7) { nv[sc, k]++; if (ok) vv[sc, k]++ }
      if (!ok) next
      e = $4 + 0; s2[sc, k] += e * e; n[sc, k]++
      if (e > 1 || e < -1) bad[sc, $1, $2] = 1
      if ($5 != "nan" && $5 > 0) { z = e / $5; z2[sc, k] += z * z; nz[sc, k]++ }
    }
    END {
      for (key in bad) { split(key, p, SUBSEP); wrong[p[1]]++ }
      for (i = 1; i <= ns; i++) {
        sc = order[i]
        printf "  %-13s %5d", sc, fr[sc]
        for (k = 1; k <= 3; k++) printf " %6.3f", n[sc, k] ? sqrt(s2[sc, k] / n[sc, k]) : 99
        printf " "
        for (k = 1; k <= 3; k++) printf " %6.1f", nv[sc, k] ? 100 * vv[sc, k] / nv[sc, k] : 100
        printf "  %6.2f ", 100 * wrong[sc] / fr[sc]
        for (k = 1; k <= 3; k++) printf " %6s", nz[sc, k] ? sprintf("%.2f", sqrt(z2[sc, k] / nz[sc, k])) : "-"
        printf "\n"
      }
    }' "$1"
}

. tests/rank_sd.sh

# smears FRAMES: per scene with smeared tapes, the valid share of the
# visible frames (as valid_* counts them) apart for those whose tapes
# smeared over at most SHARP tape widths in the exposure and those
# smeared more: where a take falls short of 95 % for want of sharp tapes.
SHARP=2
smears() {
  awk -F'\t' -v lim=$SHARP '
    $8 == "nan" || $8 == "" || $6 < 0.7 { next }
    { sc = $1; sub(/\.s[0-9]+$/, "", sc)
      if (!(sc in seen)) { seen[sc] = 1; order[++ns] = sc }
      k = $3 == "phi" ? 1 : $3 == "theta" ? 2 : 3
      b = $8 > lim; n[sc, b, k]++; if ($4 != "nan") v[sc, b, k]++; any[sc] += b }
    END {
      for (i = 1; i <= ns; i++) {
        sc = order[i]
        if (!any[sc]) continue
        printf "  %-13s", sc
        for (b = 0; b <= 1; b++) {
          printf " "
          for (k = 1; k <= 3; k++) printf " %11s", n[sc, b, k] ? sprintf("%.1f (%d)", 100 * v[sc, b, k] / n[sc, b, k], n[sc, b, k]) : "-"
        }
        printf "\n"
      }
    }' "$1"
}

# ranks FRAMES: per scene, how well the reported sd ranks the valid angles
# by their true error: Spearman's rho of sd and |error|, and the rho an
# honest sd of the same values would give (tests/rank_sd.sh).
ranks() {
  for sc in $(awk -F'\t' '{ sub(/\.s[0-9]+$/, "", $1); print $1 }' "$1" | sort -u); do
    awk -F'\t' -v sc="$sc" '{ t = $1; sub(/\.s[0-9]+$/, "", t) }
      t == sc && $4 != "nan" && $5 != "nan" { e = $4 < 0 ? -$4 : $4; print $5, e }' \
      "$1" >"$T/rk"
    [ -s "$T/rk" ] || continue
    printf '  %-13s %6d  %5s  %5s\n' "$sc" "$(wc -l <"$T/rk")" \
      "$(spearman "$T/rk")" "$(honest_spearman "$T/rk" "$T/rk2")"
  done
}

# smoothed TAKE: kip-smooth's error bars on the take's angles, its sums
# (tests/coverage.c's) into $T/cov, one line per angle, the scene first.
: >"$T/cov"
smoothed() {
  [ -x "$COV" ] || return 0
  "$SM" "$T/$1.sto" -o "$T/$1.sm.sto" 2>/dev/null &&
    "$COV" "$T/$1.sm.sto" "$T/$1.truth.sto" data/kipup.sto "$T/$1.sto" \
      2>/dev/null | awk -v sc="${1%.s*}" '$1 == "sums" { print sc, $0 }' >>"$T/cov"
}

[ "$SD" = tests/scenes ] &&
  echo "kip-digitize on the bench scenes (tests/scenes; t_ tuning and calibration, h_ held out), $N seeds each:"
printf '  %-13s %5s %6s %6s %6s  %6s %6s %6s  %6s  %6s %6s %6s\n' scene frames \
  rms_ph rms_th rms_ps val_ph val_th val_ps wrong zsd_ph zsd_th zsd_ps
: >"$T/frames"
: >"$T/times"
for sc in $scenes; do
  f=$SD/$sc.ini
  [ -f "$f" ] || f=$SD/$sc.keys
  [ -f "$f" ] || { echo "  $sc: no $SD/$sc.ini"; continue; }
  seed0=$(sed -n 's/^seed *= *\([0-9]*\).*/\1/p' "$f")
  i=0
  : >"$T/one"
  while [ $i -lt "$N" ]; do
    seed=$((seed0 + 1000 * i))
    take=$sc.s$seed
    i=$((i + 1))
    if ! render "$f" $seed "$T/$take.$EXT" 2>"$T/err"; then
      echo "  $take: rendering: $(cat "$T/err")"
      continue
    fi
    if ! "$I" "$T/$take.$EXT" --strobe-hz 13.44 -o "$T/$take.json" 2>"$T/err"; then
      echo "  $take: kip-ingest: $(cat "$T/err")"
    elif "$D" "$T/$take.json" ${KIP_DIGITIZE_OPTS:-} -o "$T/$take.sto" \
      2>"$T/err"; then
      frames "$T/$take.sto" "$T/$take.truth.sto" "$take"
      grep "^$take	" "$T/frames" >>"$T/one"
      smoothed "$take"
      [ -n "$KEEP" ] && cp "$T/$take.sto" "$T/$take.truth.sto" "$KEEP/"
    else
      echo "  $take: kip-digitize: $(cat "$T/err")"
    fi
    rm -f "$T/$take.$EXT"
  done
  [ -s "$T/one" ] && table "$T/one"
done
pool() { awk -F'\t' -v p="$1" -v OFS='\t' 'index($1, p) == 1 { $2 = $1 "/" $2; $1 = p "all.s0"; print }' "$T/frames"; }
for p in t_ h_ r_ o_; do
  pool $p >"$T/pool"
  [ -s "$T/pool" ] || continue
  echo "  all $p scenes:"
  table "$T/pool"
done
echo "valid % (of how many visible frames) where the angle's tapes smeared over at most $SHARP tape widths in the exposure (sharp), and where more (scenes with such frames):"
printf '  %-13s  %11s %11s %11s  %11s %11s %11s\n' scene "sharp: ph" th ps "smeared: ph" th ps
smears "$T/frames"
echo "how the reported sd ranks the valid angles by their error (Spearman's rho of sd and |error|; an honest sd's):"
printf '  %-13s %6s  %5s  %5s\n' scene angles rho honest
ranks "$T/frames"
if [ -s "$T/cov" ]; then
  echo "kip-smooth (defaults) on these angles: +-1 sd coverage over the interior frames, pooled over seeds and angles (target 0.60-0.76; rate error at most 10 % of the RMS rate):"
  printf '  %-13s %6s  %6s %6s  %6s\n' scene frames values rates err%
  awk '{ n[$1] += $3; iv[$1] += $4; ir[$1] += $5; e2[$1] += $6; t2[$1] += $7
         N += $3; IV += $4; IR += $5 }
    END { for (sc in n) printf "  %-13s %6d  %6.3f %6.3f  %6.2f\n", sc, n[sc], iv[sc] / n[sc], ir[sc] / n[sc], 100 * sqrt(e2[sc] / t2[sc]) | "sort"
          close("sort")
          printf "  %-13s %6d  %6.3f %6.3f\n", "pooled", N, IV / N, IR / N }' "$T/cov"
fi
[ -n "$KEEP" ] && cp "$T/frames" "$KEEP/frames.tsv"
exit 0
