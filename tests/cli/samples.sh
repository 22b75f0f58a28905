# The committed sample motions are what their programs make, and the kip-up
# ends near Table 1's final state.
. tests/cli/lib.sh
d=$KIP_TMP/samples
mkdir -p "$d"
for m in swing kipup; do
  if ! "$KIP_BIN/kip-optimize" simulate --program "data/$m.program.ini" -o "$d/$m.sto" 2>"$d/err"; then
    fail "regenerate_$m" "$(cat "$d/err")"
    continue
  fi
  # Same rows; values equal to 1e-7 (integrator round-off across builds).
  sed '1,/^endheader/d' "data/$m.sto" >"$d/a"
  sed '1,/^endheader/d' "$d/$m.sto" >"$d/b"
  worst=$(paste "$d/a" "$d/b" | awk -F'\t' 'NR > 1 { n = NF / 2;
      for (i = 1; i <= n; i++) { e = $i - $(i + n); if (e < 0) e = -e;
        if (e > w) w = e } } END { printf "%.3g", w + 0 }')
  rows_a=$(wc -l <"$d/a")
  rows_b=$(wc -l <"$d/b")
  if [ "$rows_a" = "$rows_b" ] && awk -v w="$worst" 'BEGIN {exit !(w < 1e-7)}'; then
    pass "regenerate_$m"
  else
    fail "regenerate_$m" "rows $rows_a vs $rows_b, max difference $worst"
  fi
done
# Distance of the kip-up's last row from Table 1's final state (angles rad,
# rates weighted by 0.1, as the search measures it).
dist=$(tail -n 1 data/kipup.sto | awk -F'\t' '{
    a = $2 + 2.84; b = 0.1 * ($3 + 7.05); c = $5 - 2.88;
    d = 0.1 * ($6 - 0.163); e = $8 - 0.436; f = 0.1 * ($9 - 0.108);
    printf "%.4f", sqrt(a*a + b*b + c*c + d*d + e*e + f*f) }')
if awk -v d="$dist" 'BEGIN {exit !(d < 0.1)}'; then
  pass "kipup_reaches_table1 ($dist)"
else
  fail kipup_reaches_table1 "distance $dist"
fi
# The performer is not the default model, and the header says how.
grep -q '^performer=I1\*1.06 I2\*0.93 I3\*1.08.*torso flex 3 deg' data/kipup.sto &&
  pass kipup_header_records_performer || fail kipup_header_records_performer "header"
