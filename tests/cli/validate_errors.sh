# kip-validate refuses malformed series with file:line, exit 1, and leaves
# its output untouched; usage errors exit 2.
. tests/cli/lib.sh
d=$KIP_TMP/validate_errors
mkdir -p "$d"
out=$d/validate.sto
V=$KIP_BIN/kip-validate
head='s
version=1
nRows=3
nColumns=6
inDegrees=no
endheader
time	phi	theta	theta_dot	psi	psi_dot'

printf 's\nversion=1\nnRows=3\nbogus line\nendheader\n' >"$d/header.sto"
expect_refusal malformed_header 1 "header.sto:4: malformed header" "$out" -- \
  "$V" "$d/header.sto" -o "$out"

printf '%s\n0\t0\t0\t0\t0\t0\n0.1\t0\t0\t0\t0\n0.2\t0\t0\t0\t0\t0\n' "$head" >"$d/cols.sto"
expect_refusal wrong_column_count 1 "cols.sto:9: wrong column count" "$out" -- \
  "$V" "$d/cols.sto" -o "$out"

printf '%s\n0\t0\t0\t0\t0\t0\n0.1\t0\tabc\t0\t0\t0\n0.2\t0\t0\t0\t0\t0\n' "$head" >"$d/cell.sto"
expect_refusal non_numeric_cell 1 "cell.sto:9: column 'theta': not a number" "$out" -- \
  "$V" "$d/cell.sto" -o "$out"

printf '%s\n0\t0\t0\t0\t0\t0\n0.2\t0\t0\t0\t0\t0\n0.1\t0\t0\t0\t0\t0\n' "$head" >"$d/time.sto"
expect_refusal non_increasing_time 1 "time.sto:10: non-increasing time" "$out" -- \
  "$V" "$d/time.sto" -o "$out"

expect_refusal missing_file 1 "nonexistent.sto: cannot open" "$out" -- \
  "$V" "$d/nonexistent.sto" -o "$out"

sed 's/theta_dot/theta_rate/' data/kipup.sto >"$d/nocol.sto"
expect_refusal missing_column 1 "nocol.sto: no column 'theta_dot'" "$out" -- \
  "$V" "$d/nocol.sto" -o "$out"

awk 'NR==40 {$5="nan"} {print}' OFS='\t' data/kipup.sto >"$d/nan.sto"
expect_refusal nan_angle 1 "nan.sto: row .*theta is nan" "$out" -- \
  "$V" "$d/nan.sto" -o "$out"

# A smoothed series with its sd columns (kip-smooth of the sample
# kip-up), one sd spoiled: refused naming the row and the column.
sm=$d/smoothed.sto
"$KIP_BIN/kip-smooth" data/kipup.sto --columns phi,theta,psi --p 1e-9 -o "$sm" 2>/dev/null
awk -F'\t' -v OFS='\t' 'f && NR == h + 21 { for (i = 1; i <= NF; i++) if (c[i] == "theta_dot_sd") $i = -0.1 }
  f && NR == h + 1 { for (i = 1; i <= NF; i++) c[i] = $i }
  { print } $0 == "endheader" { f = 1; h = NR }' "$sm" >"$d/negsd.sto"
expect_refusal negative_sd 1 \
  "negsd.sto: row 20 \(t = 0.0380 s\): column 'theta_dot_sd' is -0.1: an sd must be positive" \
  "$out" -- "$V" "$d/negsd.sto" -o "$out"
awk -F'\t' -v OFS='\t' 'f && NR == h + 31 { for (i = 1; i <= NF; i++) if (c[i] == "psi_sd") $i = "nan" }
  f && NR == h + 1 { for (i = 1; i <= NF; i++) c[i] = $i }
  { print } $0 == "endheader" { f = 1; h = NR }' "$sm" >"$d/nansd.sto"
expect_refusal nan_sd 1 "nansd.sto: row 30 .*psi_sd is nan" "$out" -- \
  "$V" "$d/nansd.sto" -o "$out"
expect_refusal torques_no_ddot 1 \
  "nocol.sto: no column 'theta_dot' \(kip-validate torques needs" "$out" -- \
  "$V" torques "$d/nocol.sto" -o "$out"
expect_refusal torques_negative_sd 1 \
  "negsd.sto: row 20 .*column 'theta_dot_sd' is -0.1: an sd must not be negative" \
  "$out" -- "$V" torques "$d/negsd.sto" -o "$out"
expect_refusal torques_usage 2 "^kip-validate torques: unknown option '--bogus'" \
  "$out" -- "$V" torques "$sm" --bogus -o "$out"

# A gap kip-smooth left (theta and its sd nan in data rows 40-49): the
# torques of those instants are nan, every other row as without the gap
# (inverse dynamics needs only its own instant).
awk -F'\t' -v OFS='\t' 'f && NR > h + 1 && NR - h - 2 >= 40 && NR - h - 2 < 50 {
    for (i = 1; i <= NF; i++) if (c[i] ~ /^theta/) $i = "nan" }
  f && NR == h + 1 { for (i = 1; i <= NF; i++) c[i] = $i }
  { print } $0 == "endheader" { f = 1; h = NR }' "$sm" >"$d/gap.sto"
if "$V" torques "$sm" -o "$d/tq.sto" 2>"$d/err" &&
  "$V" torques "$d/gap.sto" -o "$d/tqgap.sto" 2>>"$d/err"; then
  r=$(paste "$d/tq.sto" "$d/tqgap.sto" | awk -F'\t' 'f { r++; nc = NF / 2; same = 1; alln = 1
      for (i = 2; i <= nc; i++) { if ($i != $(i + nc)) same = 0; if ($(i + nc) != "nan") alln = 0 }
      if (r - 1 >= 40 && r - 1 < 50) { if (!alln) bad++ } else if (!same) bad++ }
    $1 == "time" { f = 1 } END { print bad + 0 }')
  g=$(sed -n 's/^gap_rows=\([0-9]*\) .*/\1/p' "$d/tqgap.sto")
  if [ "$r" = 0 ] && [ "$g" = 10 ]; then pass torques_gap_rows_nan; else fail torques_gap_rows_nan "rows off: $r, gap_rows=$g"; fi
else
  fail torques_gap_rows_nan "$(cat "$d/err")"
fi

expect_refusal bad_model 1 "limits.ini: missing key 'links.l1'" "$out" -- \
  "$V" data/kipup.sto --model data/limits.ini -o "$out"

expect_refusal usage_no_output 2 "-o are required" "$out" -- \
  "$V" data/kipup.sto
expect_refusal usage_bad_restart 2 "^kip-validate: --restart 'x': not a number$" "$out" -- \
  "$V" data/kipup.sto --restart 0.5,x -o "$out"

# A good run replaces the previous output whole.
if "$V" data/swing.sto -o "$out" 2>/dev/null && head -1 "$out" | grep -q validate; then
  pass good_run_replaces_output
else
  fail good_run_replaces_output "output not written"
fi
"$V" --help | grep -q -- '--restart-every' && pass help || fail help "--help"
"$V" --version | grep -q kipup && pass version || fail version "--version"
