#!/bin/sh
# kip-smooth from the command line: options, output format and header,
# bad input and usage errors (docs/formats.md §1, §4.4).  Run from the
# repository root with KIP_BIN (the programs) and KIP_TMP (scratch); prints
# PASS/FAIL lines.
: "${KIP_BIN:?}" "${KIP_TMP:?}"
prog="$KIP_BIN/kip-smooth"
tmp="$KIP_TMP/smooth_cli"
rm -rf "$tmp"
mkdir -p "$tmp"

ok() { echo "PASS $1"; }
ko() {
  echo "FAIL $1${2:+: $2}"
}
check() { # name condition-command...
  name=$1
  shift
  if "$@"; then ok "$name"; else ko "$name"; fi
}

# Public data shipped with the repository (data/benchmarks/README.md).
pezzack=data/benchmarks/pezzack.tsv

# A .sto from the benchmark's TSV (comment lines dropped).
tsv_to_sto() { # in.tsv out.sto
  awk -F'\t' 'BEGIN { OFS = "\t" }
    /^#/ { next }
    $1 == "time" { hdr = $0; nc = NF; next }
    { rows[++n] = $0 }
    END {
      print "pezzack"; print "version=1"; print "nRows=" n
      print "nColumns=" nc; print "inDegrees=no"; print "endheader"
      print hdr; for (i = 1; i <= n; i++) print rows[i]
    }' "$1" >"$2"
}

# A small series: n rows of time, a, b at 62.1 Hz; $3 = awk expression
# for b (may use t and i), a = sin(3t).
series() { # out n b-expr [indegrees]
  awk -v n="$2" -v deg="${4:-no}" 'BEGIN {
    print "test"; print "version=1"; print "nRows=" n; print "nColumns=3"
    print "inDegrees=" deg; print "take=unit"; print "endheader"
    print "time\ta\tb"
    for (i = 0; i < n; i++) { t = i / 62.1; printf "%.6f\t%.9f\t%s\n", t, sin(3 * t), '"$3"' }
  }' >"$1"
}

meta() { # file key -> value
  awk -F= -v k="$2" '$0 == "endheader" { exit } $1 == k { print substr($0, length(k) + 2) }' "$1"
}

columns() { # file -> column line
  awk 'f { print; exit } $0 == "endheader" { f = 1 }' "$1"
}

# ---- help, version ----------------------------------------------------------
"$prog" --help >"$tmp/help" 2>&1
rc=$?
missing=""
for o in --out --columns --method --order --select --gcv-gamma --edf --p \
  --cutoff --filter-order --window --degree --sigma-deg --sigma \
  --monte-carlo --seed --sd --verbose --help --version; do
  grep -q -- "$o" "$tmp/help" || missing="$missing $o"
done
if [ $rc -eq 0 ] && [ -z "$missing" ]; then ok smooth_help; else ko smooth_help "rc=$rc missing:$missing"; fi
check smooth_version sh -c "'$prog' --version | grep -q 'kip-smooth'"

# ---- the Pezzack benchmark end to end -------------------------------------
if [ -f "$pezzack" ]; then
  tsv_to_sto "$pezzack" "$tmp/pez.sto"
  "$prog" "$tmp/pez.sto" -o "$tmp/pez_out.sto" --columns raw,noisy 2>"$tmp/err"
  rc=$?
  want="time	raw	raw_sd	raw_dot	raw_dot_sd	raw_ddot	raw_ddot_sd	noisy	noisy_sd	noisy_dot	noisy_dot_sd	noisy_ddot	noisy_ddot_sd"
  if [ $rc -eq 0 ] && [ "$(columns "$tmp/pez_out.sto")" = "$want" ] &&
    [ "$(meta "$tmp/pez_out.sto" nRows)" = 142 ] && [ ! -s "$tmp/err" ]; then
    ok smooth_pezzack_columns
  else
    ko smooth_pezzack_columns "rc=$rc $(cat "$tmp/err")"
  fi
  bad=""
  for kv in method=spline order=quintic chosen_by=gcv sigma_from=residual \
    "source=$tmp/pez.sto"; do
    k=${kv%%=*}
    v=${kv#*=}
    [ "$(meta "$tmp/pez_out.sto" "$k")" = "$v" ] || bad="$bad $k"
  done
  for k in raw.p noisy.p raw.edf noisy.edf raw.sigma noisy.sigma \
    raw.residual_rms noisy.residual_rms gcv_gamma command; do
    [ -n "$(meta "$tmp/pez_out.sto" "$k")" ] || bad="$bad $k"
  done
  if [ -z "$bad" ]; then ok smooth_pezzack_header; else ko smooth_pezzack_header "keys:$bad"; fi
  # acceleration against the accelerometer, through the file
  data_rows() { awk -F'\t' -v c="$2" 'f { print $c } $1 == "time" { f = 1 }' "$1"; }
  data_rows "$tmp/pez.sto" 4 >"$tmp/acc"
  data_rows "$tmp/pez_out.sto" 6 >"$tmp/est"
  rms=$(paste "$tmp/acc" "$tmp/est" | awk '{ e += ($2 - $1) ^ 2; n++ } END { printf "%.3f", sqrt(e / n) }')
  if awk -v r="$rms" 'BEGIN { exit !(r <= 4.4) }'; then
    ok "smooth_pezzack_raw_accel_rms_$rms"
  else
    ko smooth_pezzack_raw_accel "rms $rms > 4.4"
  fi
  "$prog" "$tmp/pez.sto" -o "$tmp/pez_bw.sto" --columns raw --method butterworth
  rc=$?
  if [ $rc -eq 0 ] && [ "$(meta "$tmp/pez_bw.sto" chosen_by)" = gcv ] &&
    [ -n "$(meta "$tmp/pez_bw.sto" cutoff_hz)" ] && [ -n "$(meta "$tmp/pez_bw.sto" gcv)" ] &&
    [ "$(meta "$tmp/pez_bw.sto" at_bound)" = no ] &&
    [ "$(meta "$tmp/pez_bw.sto" zero_lag_order)" = 4 ] &&
    meta "$tmp/pez_bw.sto" sd | grep -q '^bayes (Wahba 1983' &&
    [ -n "$(meta "$tmp/pez_bw.sto" sd_operator_ratio)" ]; then
    ok smooth_butterworth_gcv
  else
    ko smooth_butterworth_gcv "rc=$rc"
  fi
  "$prog" "$tmp/pez.sto" -o "$tmp/pez_bwr.sto" --columns raw --method butterworth --select residual
  rc=$?
  if [ $rc -eq 0 ] && [ "$(meta "$tmp/pez_bwr.sto" chosen_by)" = residual ] &&
    [ -n "$(meta "$tmp/pez_bwr.sto" cutoff_hz)" ]; then
    ok smooth_butterworth_residual
  else
    ko smooth_butterworth_residual "rc=$rc"
  fi
  "$prog" "$tmp/pez.sto" -o "$tmp/pez_bw2.sto" --columns raw --method butterworth --cutoff 6
  check smooth_butterworth_given [ "$(meta "$tmp/pez_bw2.sto" chosen_by)" = given ]
  "$prog" "$tmp/pez.sto" -o "$tmp/pez_sg.sto" --columns raw --method savgol --window 9 --degree 4
  if [ "$(meta "$tmp/pez_sg.sto" window)" = 9 ] && [ "$(meta "$tmp/pez_sg.sto" degree)" = 4 ] &&
    meta "$tmp/pez_sg.sto" sd | grep -q '^operator' &&
    meta "$tmp/pez_sg.sto" sd_alternative | grep -q '^none'; then
    ok smooth_savgol
  else
    ko smooth_savgol
  fi
else
  ko smooth_pezzack "benchmark $pezzack not found"
fi

# ---- choosing p ------------------------------------------------------------
series "$tmp/s.sto" 120 "0.5*t*t + 0.0174533*sin(97.0*i)"
"$prog" "$tmp/s.sto" -o "$tmp/sig.sto" --sigma-deg 1
if [ "$(meta "$tmp/sig.sto" chosen_by)" = sigma ] && [ "$(meta "$tmp/sig.sto" sigma_from)" = given ] &&
  [ "$(meta "$tmp/sig.sto" sigma)" = 0.0174533 ] && [ "$(meta "$tmp/sig.sto" sigma_deg)" = 1 ]; then
  ok smooth_sigma_deg
else
  ko smooth_sigma_deg "chosen_by=$(meta "$tmp/sig.sto" chosen_by) sigma=$(meta "$tmp/sig.sto" sigma)"
fi
"$prog" "$tmp/s.sto" -o "$tmp/gcv.sto" --sigma-deg 1 --select gcv
check smooth_sigma_with_gcv [ "$(meta "$tmp/gcv.sto" chosen_by)" = gcv ]
"$prog" "$tmp/s.sto" -o "$tmp/edf.sto" --edf 20
if [ "$(meta "$tmp/edf.sto" chosen_by)" = dof ] && [ "$(meta "$tmp/edf.sto" edf)" = 20.0000 ]; then
  ok smooth_edf
else
  ko smooth_edf "edf=$(meta "$tmp/edf.sto" edf)"
fi
"$prog" "$tmp/s.sto" -o "$tmp/cub.sto" --order cubic --p 1e-6 --columns b
if [ "$(meta "$tmp/cub.sto" order)" = cubic ] && [ "$(meta "$tmp/cub.sto" chosen_by)" = given ] &&
  [ "$(meta "$tmp/cub.sto" p)" = 1e-06 ]; then
  ok smooth_given_p
else
  ko smooth_given_p
fi
"$prog" "$tmp/s.sto" -o "$tmp/mc.sto" --monte-carlo 30 --seed 5 --columns a
if [ "$(meta "$tmp/mc.sto" mc_replicates)" = 30 ] && [ -n "$(meta "$tmp/mc.sto" mc_sd_ratio)" ] &&
  columns "$tmp/mc.sto" | grep -q 'a_ddot_mc_sd'; then
  ok smooth_monte_carlo
else
  ko smooth_monte_carlo
fi
# the sd columns: bayes by default (header says so, and why), operator on
# request; the bayes sd is the wider, and the header gives the ratio
"$prog" "$tmp/s.sto" -o "$tmp/bayes.sto" --columns a
"$prog" "$tmp/s.sto" -o "$tmp/bayes2.sto" --columns a --sd bayes
"$prog" "$tmp/s.sto" -o "$tmp/op.sto" --columns a --sd operator
sd_col() { awk -F'\t' -v c="$2" 'f { s += $c * $c; n++ } $1 == "time" { f = 1 } END { printf "%.9g", sqrt(s / n) }' "$1"; }
if meta "$tmp/bayes.sto" sd | grep -q '^bayes (Wahba 1983): measurement error plus the smoothing bias' &&
  meta "$tmp/bayes.sto" sd_alternative | grep -q '^operator' &&
  [ -n "$(meta "$tmp/bayes.sto" sd_operator_ratio)" ] &&
  [ "$(sd_col "$tmp/bayes.sto" 5)" = "$(sd_col "$tmp/bayes2.sto" 5)" ]; then
  ok smooth_sd_bayes_default
else
  ko smooth_sd_bayes_default "sd=$(meta "$tmp/bayes.sto" sd)"
fi
if meta "$tmp/op.sto" sd | grep -q '^operator' &&
  meta "$tmp/op.sto" sd_alternative | grep -q '^bayes' &&
  [ -n "$(meta "$tmp/op.sto" sd_bayes_ratio)" ] &&
  awk -v b="$(sd_col "$tmp/bayes.sto" 5)" -v o="$(sd_col "$tmp/op.sto" 5)" 'BEGIN { exit !(b > o && o > 0) }'; then
  ok smooth_sd_operator
else
  ko smooth_sd_operator "sd=$(meta "$tmp/op.sto" sd)"
fi

# ---- gaps and degrees ------------------------------------------------------
series "$tmp/gap.sto" 80 '(i % 9 == 4 ? "nan" : sprintf("%.9f", cos(2 * t)))'
"$prog" "$tmp/gap.sto" -o "$tmp/gap_out.sto" --columns b
nan_rows=$(awk -F'\t' 'f && ($2 == "nan" || $4 == "nan") { c++ } $1 == "time" { f = 1 } END { print c + 0 }' "$tmp/gap_out.sto")
if [ "$(meta "$tmp/gap_out.sto" samples_fitted)" = 71 ] && [ "$nan_rows" = 0 ] &&
  [ "$(meta "$tmp/gap_out.sto" nRows)" = 80 ]; then
  ok smooth_gaps
else
  ko smooth_gaps "fitted=$(meta "$tmp/gap_out.sto" samples_fitted) nan rows=$nan_rows"
fi
# A gap longer than --max-gap (default 0.1 s) is left as a gap, every
# column of b nan inside it; a short one (2 samples, 0.048 s between its
# neighbours) is bridged; --max-gap 0 bridges both.  b's long gap: rows
# 30-49 (20 samples, 0.34 s between its neighbours); the short: 60-61.
series "$tmp/lgap.sto" 90 '((i >= 30 && i < 50) || i == 60 || i == 61 ? "nan" : sprintf("%.9f", cos(2 * t)))'
"$prog" "$tmp/lgap.sto" -o "$tmp/lgap_out.sto" 2>"$tmp/err"
# rows whose six b columns are all nan, and those with any of them nan
gaps=$(awk -F'\t' 'f { r++; all = 1; any = 0; for (c = 8; c <= 13; c++) { if ($c == "nan") any = 1; else all = 0 }
  if (all) { a++; if (r - 1 < 30 || r - 1 >= 50) out++ } else if (any) mixed++ }
  $1 == "time" { f = 1 } END { print a + 0, out + 0, mixed + 0 }' "$tmp/lgap_out.sto")
acol=$(awk -F'\t' 'f && $2 == "nan" { c++ } $1 == "time" { f = 1 } END { print c + 0 }' "$tmp/lgap_out.sto")
if [ "$gaps" = "20 0 0" ] && [ "$acol" = 0 ] &&
  meta "$tmp/lgap_out.sto" b.gaps_left | grep -q '^1 (20 samples' &&
  meta "$tmp/lgap_out.sto" max_gap_s | grep -q '^0.1 '; then
  ok smooth_long_gap_left
else
  ko smooth_long_gap_left "all-nan rows, outside the gap, partly nan: $gaps; a nan: $acol; $(meta "$tmp/lgap_out.sto" b.gaps_left)"
fi
# A sample or two alone between gaps left as gaps go with them (their
# rates would be the spline's guess); three are kept.  b missing in rows
# 20-39 but row 30 (one gap of 20 samples left, not two), and in rows
# 50-59 and 63-72 (rows 60-62 between them kept: two gaps).
series "$tmp/island.sto" 90 '((i >= 20 && i < 40 && i != 30) || (i >= 50 && i < 73 && (i < 60 || i > 62)) ? "nan" : sprintf("%.9f", cos(2 * t)))'
"$prog" "$tmp/island.sto" -o "$tmp/island_out.sto" 2>"$tmp/err"
left=$(awk -F'\t' 'f { r++; if ($8 == "nan" && $9 == "nan") printf "%d ", r - 1 } $1 == "time" { f = 1 }' "$tmp/island_out.sto" |
  awk '{ for (i = 1; i <= NF; i++) { if ($i == 30) one = 1; if ($i >= 60 && $i <= 62) three = 1 } print NF, one + 0, three + 0 }')
if [ "$left" = "40 1 0" ] && meta "$tmp/island_out.sto" b.gaps_left | grep -q '^3 (40 samples'; then
  ok smooth_island_left_with_its_gaps
else
  ko smooth_island_left_with_its_gaps "rows left, row 30 among them, rows 60-62: $left; $(meta "$tmp/island_out.sto" b.gaps_left)"
fi
# At an end of the series a sample is kept within max_gap / 2 of the data:
# b missing in its first 10 rows, so rows 0-6 (at least 4 periods, 0.064 s,
# from row 10) are left and rows 7-9 (at most 0.048 s) extrapolated.
series "$tmp/egap.sto" 60 '(i < 10 ? "nan" : sprintf("%.9f", cos(2 * t)))'
"$prog" "$tmp/egap.sto" -o "$tmp/egap_out.sto" 2>"$tmp/err"
left=$(awk -F'\t' 'f { r++; if ($8 == "nan") printf "%d ", r - 1 } $1 == "time" { f = 1 }' "$tmp/egap_out.sto")
if [ "$left" = "0 1 2 3 4 5 6 " ]; then ok smooth_end_gap_half; else ko smooth_end_gap_half "left rows: $left"; fi
"$prog" "$tmp/lgap.sto" -o "$tmp/lgap0.sto" --max-gap 0 2>"$tmp/err"
n0=$(awk -F'\t' 'f && ($8 == "nan" || $10 == "nan") { c++ } $1 == "time" { f = 1 } END { print c + 0 }' "$tmp/lgap0.sto")
if [ "$n0" = 0 ] && [ -z "$(meta "$tmp/lgap0.sto" b.gaps_left)" ]; then
  ok smooth_max_gap_zero_bridges
else
  ko smooth_max_gap_zero_bridges "nan rows $n0"
fi
series "$tmp/deg.sto" 60 "57.29578*sin(3*t)" yes
awk -F'\t' -v OFS='\t' '$1 == "time" { $2 = "phi"; $3 = "theta" } { print }' "$tmp/deg.sto" >"$tmp/deg2.sto"
"$prog" "$tmp/deg2.sto" -o "$tmp/deg_out.sto" --columns theta
v=$(awk -F'\t' 'f { print $2; exit } $1 == "time" { f = 1 }' "$tmp/deg_out.sto")
if awk -v v="$v" 'BEGIN { exit !(v > -1e-3 && v < 1e-3) }' &&
  [ "$(meta "$tmp/deg_out.sto" inDegrees)" = no ]; then
  ok smooth_in_degrees
else
  ko smooth_in_degrees "first value $v"
fi

# ---- bad input: exit 1, one line naming the file, no output ----------------
bad_input() { # name file [options]
  name=$1
  file=$2
  shift 2
  rm -f "$tmp/bad_out.sto"
  "$prog" "$file" -o "$tmp/bad_out.sto" "$@" >"$tmp/out" 2>"$tmp/err"
  rc=$?
  lines=$(wc -l <"$tmp/err")
  if [ $rc -eq 1 ] && [ "$lines" -eq 1 ] && grep -q "$file" "$tmp/err" &&
    [ ! -e "$tmp/bad_out.sto" ] && [ ! -s "$tmp/out" ]; then
    ok "$name"
  else
    ko "$name" "rc=$rc lines=$lines: $(cat "$tmp/err")"
  fi
}
series "$tmp/few.sto" 5 "1"
bad_input smooth_too_few_samples "$tmp/few.sto"
grep -q "at least 6" "$tmp/err" && ok smooth_too_few_message || ko smooth_too_few_message "$(cat "$tmp/err")"
series "$tmp/nan.sto" 30 '"nan"'
bad_input smooth_all_nan "$tmp/nan.sto"
grep -q "column 'b'" "$tmp/err" && ok smooth_all_nan_names_column || ko smooth_all_nan_names_column "$(cat "$tmp/err")"
series "$tmp/t.sto" 30 "1"
awk -F'\t' -v OFS='\t' 'f && ++r == 10 { $1 = "0.05" } $1 == "time" { f = 1 } { print }' "$tmp/t.sto" >"$tmp/time.sto"
bad_input smooth_nonincreasing_time "$tmp/time.sto"
bad_input smooth_unknown_column "$tmp/t.sto" --columns a,zz
awk -F'\t' -v OFS='\t' 'f && ++r % 3 == 0 { $1 = $1 + 0.004 } $1 == "time" { f = 1 } { print }' "$tmp/t.sto" >"$tmp/uneven.sto"
bad_input smooth_butterworth_uneven "$tmp/uneven.sto" --method butterworth
bad_input smooth_missing_file "$tmp/none.sto"
awk -F'\t' -v OFS='\t' '$1 == "time" { $3 = "a_dot" } { print }' "$tmp/t.sto" >"$tmp/dup.sto"
bad_input smooth_output_name_collision "$tmp/dup.sto"

# a failed run leaves an existing output alone
echo keep >"$tmp/keep.sto"
"$prog" "$tmp/nan.sto" -o "$tmp/keep.sto" 2>/dev/null
check smooth_failure_keeps_old_output [ "$(cat "$tmp/keep.sto")" = keep ]

# ---- usage errors: exit 2 --------------------------------------------------
usage_error() { # name args...
  name=$1
  shift
  "$prog" "$@" >/dev/null 2>"$tmp/err"
  rc=$?
  if [ $rc -eq 2 ] && [ -s "$tmp/err" ]; then ok "$name"; else ko "$name" "rc=$rc"; fi
}
usage_error smooth_usage_no_args
usage_error smooth_usage_no_out "$tmp/t.sto"
usage_error smooth_usage_unknown_option "$tmp/t.sto" -o "$tmp/u.sto" --frobnicate
usage_error smooth_usage_bad_method "$tmp/t.sto" -o "$tmp/u.sto" --method fourier
usage_error smooth_usage_bad_order "$tmp/t.sto" -o "$tmp/u.sto" --order septic
usage_error smooth_usage_even_window "$tmp/t.sto" -o "$tmp/u.sto" --method savgol --window 8
usage_error smooth_usage_bad_number "$tmp/t.sto" -o "$tmp/u.sto" --sigma-deg x
usage_error smooth_usage_select_sigma_without_sigma "$tmp/t.sto" -o "$tmp/u.sto" --select sigma
usage_error smooth_usage_bayes_not_savgol "$tmp/t.sto" -o "$tmp/u.sto" --method savgol --sd bayes
usage_error smooth_usage_bad_sd "$tmp/t.sto" -o "$tmp/u.sto" --sd wide
usage_error smooth_usage_residual_not_spline "$tmp/t.sto" -o "$tmp/u.sto" --select residual
usage_error smooth_usage_cutoff_and_select "$tmp/t.sto" -o "$tmp/u.sto" --method butterworth --cutoff 6 --select gcv
usage_error smooth_usage_gamma_not_savgol "$tmp/t.sto" -o "$tmp/u.sto" --method savgol --gcv-gamma 0.5
usage_error smooth_usage_missing_value "$tmp/t.sto" -o
usage_error smooth_usage_negative_max_gap "$tmp/t.sto" -o "$tmp/u.sto" --max-gap -1
usage_error smooth_usage_option_of_other_method "$tmp/t.sto" -o "$tmp/u.sto" --cutoff 6

# quiet unless -v; -v reports on stderr only
"$prog" "$tmp/t.sto" -o "$tmp/q.sto" >"$tmp/out" 2>"$tmp/err"
if [ ! -s "$tmp/out" ] && [ ! -s "$tmp/err" ]; then ok smooth_quiet; else ko smooth_quiet; fi
check smooth_input_header_kept [ "$(meta "$tmp/q.sto" in.take)" = unit ]
"$prog" "$tmp/t.sto" -o "$tmp/q.sto" -v >"$tmp/out" 2>"$tmp/err"
if [ ! -s "$tmp/out" ] && grep -q "wrote" "$tmp/err"; then ok smooth_verbose; else ko smooth_verbose; fi
exit 0
