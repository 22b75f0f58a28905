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
