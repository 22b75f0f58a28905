# kip-optimize's starting guesses from a solution file (--guess for
# direct, --sd guess=FILE.sto for steepest descent): a bad file is one line
# naming it, exit 1, and no iterate is written, since none was computed.
. tests/cli/lib.sh
O=$KIP_TMP/optimize_guess
mkdir -p "$O"
B=$KIP_BIN/kip-optimize

no_best() { # name best-file
  if [ -e "$2" ]; then
    fail "$1" "a best iterate $2 was written before any iteration"
  else
    pass "$1"
  fi
}

rm -f "$O/sd.best.sto"
expect_refusal sd_guess_missing 1 "nonexistent.sto: cannot open" "$O/sd.sto" \
  -- "$B" --method sd2 --sd guess="$O/nonexistent.sto" -o "$O/sd.sto"
no_best sd_guess_missing_no_best "$O/sd.best.sto"

# A series without the controls (kip-validate's output) is not a solution.
"$KIP_BIN/kip-validate" data/swing.sto -o "$O/v.sto" 2>/dev/null
rm -f "$O/d.best.sto"
expect_refusal direct_guess_no_controls 1 "v.sto: no column 'phi_dot'" \
  "$O/d.sto" -- "$B" --method direct --guess "$O/v.sto" -o "$O/d.sto"
no_best direct_guess_no_controls_no_best "$O/d.best.sto"
expect_refusal sd_guess_no_controls 1 "v.sto: no column 'phi_dot'" \
  "$O/sd.sto" -- "$B" --method sd3 --sd guess="$O/v.sto" -o "$O/sd.sto"
expect_refusal direct_guess_example 2 "--guess is for the kip-up" \
  "$O/d.sto" -- "$B" --method direct --problem example --guess "$O/v.sto" \
  -o "$O/d.sto"

# Several starts: every file is read before any start runs, so a bad one
# (here the last) is refused at once, naming it, and nothing is written.
rm -f "$O/m.sto" "$O/m.best.sto"
expect_refusal direct_starts_bad_file 1 "nonexistent.sto: cannot open" \
  "$O/m.sto" -- "$B" --method direct --guess collocation \
  --guess data/kipup.sto --guess "$O/nonexistent.sto" -o "$O/m.sto"
no_best direct_starts_bad_file_no_best "$O/m.best.sto"
many=""
for k in $(seq 33); do many="$many --guess collocation"; done
# shellcheck disable=SC2086
expect_refusal direct_starts_too_many 2 "at most 32 --guess starts" "$O/m.sto" \
  -- "$B" --method direct $many -o "$O/m.sto"
expect_refusal direct_starts_range 2 "--starts '33': want a whole number 1-32" \
  "$O/m.sto" -- "$B" --method direct --starts 33 -o "$O/m.sto"
# The example problem from two starts: the mechanics (the starts line, the
# spread, the best kept) on a problem with one minimum, t_f = 2.
"$B" --method direct --problem example --guess collocation \
  --guess collocation -o "$O/ex2.sto" 2>"$O/ex2.err"
if grep -q '^starts=collocation: 2\.0000[0-9]* s (H(t_f) [^,]*, best); collocation: 2\.0000' \
  "$O/ex2.sto" && grep -q '^starts_spread=2 of 2 starts converged' "$O/ex2.sto"
then
  pass direct_starts_example
else
  fail direct_starts_example "$(grep '^starts' "$O/ex2.sto" 2>&1; cat "$O/ex2.err")"
fi
# No start converges: one line saying so (with the last start's reason),
# exit 1, the previous output untouched, and the best iterate kept.
rm -f "$O/nc.best.sto"
expect_refusal direct_starts_none_converged 1 \
  "no start converged \(last: collocation: .*iteration limit" "$O/nc.sto" \
  -- "$B" --method direct --problem example --max-iter 3 \
  --guess collocation --guess collocation -o "$O/nc.sto"
if [ -s "$O/nc.best.sto" ] && grep -q '^starts_spread=0 of 2 starts converged' "$O/nc.best.sto"; then
  pass direct_starts_none_converged_best
else
  fail direct_starts_none_converged_best "no best iterate with the starts' record"
fi
# Every start's outcome is on the starts line: a reason shortened to what
# IPOPT said (no "direct: IPOPT: " before it, nothing from " (" on), and
# where even so they do not fit in a note (2048 bytes), the rest counted
# rather than the line cut off mid-entry.  (Sixteen starts once lost their
# last four there.)  Twelve starts from a file 320 bytes deep: five fit.
if grep -q '^starts=collocation: not converged (iteration limit reached after 3 iterations); collocation: not converged (iteration limit reached after 3 iterations)$' \
  "$O/nc.best.sto"; then
  pass direct_starts_reason_short
else
  fail direct_starts_reason_short "$(grep '^starts=' "$O/nc.best.sto" 2>&1)"
fi
deep=$O/$(printf 'd%.0s' $(seq 150))/$(printf 'e%.0s' $(seq 150))
mkdir -p "$deep" && cp data/kipup.sto "$deep/g.sto"
twelve=""
for k in $(seq 12); do twelve="$twelve --guess $deep/g.sto"; done
# shellcheck disable=SC2086
"$B" --method direct $twelve --max-iter 1 -o "$O/deep.sto" 2>/dev/null
line=$(grep '^starts=' "$O/deep.best.sto" 2>/dev/null)
listed=$(printf '%s\n' "$line" | grep -o 'g\.sto: not converged (iteration limit reached after 1 iterations)' | wc -l)
more=$(printf '%s\n' "$line" | sed -n 's/.*; and \([0-9]*\) more starts$/\1/p')
if [ "$listed" -ge 1 ] && [ -n "$more" ] && [ $((listed + more)) -eq 12 ]; then
  pass direct_starts_line_counts_the_rest
else
  fail direct_starts_line_counts_the_rest "listed $listed, more '$more': $(printf '%s' "$line" | tail -c 200)"
fi
# A start file whose first mesh (the collocation from it) runs out of
# iterations: one line, exit 1, IPOPT's last iterate kept with its header
# (under SANITIZE=1 this also guards the header's notes, which once read
# the stats of a mesh that had not been solved).
rm -f "$O/gl.best.sto"
expect_refusal direct_guess_iteration_limit 1 "iteration limit reached after 3" \
  "$O/gl.sto" -- "$B" --method direct --guess data/kipup.sto --max-iter 3 \
  -o "$O/gl.sto"
if [ -s "$O/gl.best.sto" ] && grep -q '^transcription=' "$O/gl.best.sto"; then
  pass direct_guess_iteration_limit_best
else
  fail direct_guess_iteration_limit_best "no best iterate with its header"
fi
# --threads shares the intervals' work (shooting integrations, collocation
# Hessians) among threads; every interval is computed alone, so the output
# must be the same to the last digit whatever the split.  Three iterations
# of each kind of mesh: collocation from its guess, shooting from a file.
same_but_command() { # name file1 file2
  grep -v '^command=\|^wall_seconds=' "$2" >"$2.cmp" 2>/dev/null
  grep -v '^command=\|^wall_seconds=' "$3" >"$3.cmp" 2>/dev/null
  if [ -s "$2" ] && [ -s "$3" ] && cmp -s "$2.cmp" "$3.cmp"; then
    pass "$1"
  else
    fail "$1" "$2 and $3 differ: $(diff "$2.cmp" "$3.cmp" 2>&1 | head -3)"
  fi
}
for start in collocation data/kipup.sto; do
  tag=$(basename "$start" .sto)
  for t in 1 3; do
    "$B" --method direct --guess "$start" --max-iter 3 --threads $t \
      -o "$O/th$t.$tag.sto" 2>/dev/null
  done
  same_but_command "direct_threads_same_$tag" "$O/th1.$tag.best.sto" \
    "$O/th3.$tag.best.sto"
done
# In a search of several starts each start runs in a process of its own,
# and the last ones running borrow the cores that finished ones leave
# (direct_par_lend): the best start's rows must be those it gives alone.
# Three starts on two cores, so that the third, begun when the first
# ends, finishes alone and borrows (checked with a count of the lent
# calls: three, in each of five runs; with two starts they end together).
"$B" --method direct --guess collocation --guess data/kipup.sto \
  --guess data/kipup.sto --max-iter 3 --threads 2 -o "$O/lend.sto" 2>/dev/null
rows() { sed '1,/^endheader/d' "$1" 2>/dev/null; }
if [ -n "$(rows "$O/lend.best.sto")" ] &&
  { [ "$(rows "$O/lend.best.sto")" = "$(rows "$O/th1.collocation.best.sto")" ] ||
    [ "$(rows "$O/lend.best.sto")" = "$(rows "$O/th1.kipup.best.sto")" ]; }; then
  pass direct_starts_rows_as_alone
else
  fail direct_starts_rows_as_alone "the three-start search's rows match no start's own"
fi
expect_refusal direct_threads_bad 2 "^kip-optimize: --threads '0': want a whole number 1-64$" \
  "$O/tb.sto" -- "$B" --method direct --threads 0 -o "$O/tb.sto"
# Steepest descent stalled from its default start (the sample kip-up's
# torque program; a penalty ceiling of 10 makes it stall at once): the one
# line says what to do, start it from a motion that reaches the final
# state.  An iteration limit is not a stall and gets no such hint.
expect_refusal sd_stall_hint 1 \
  "local minimum of the terminal error; best iterate in .*; steepest descent depends on its start: try --sd guess=FILE.sto" \
  "$O/st.sto" -- "$B" --method sd2 --tf 2.12 --sd K_max=10 -o "$O/st.sto"
"$B" --method sd2 --max-iter 2 -o "$O/st2.sto" 2>"$O/st2.err"
if grep -q "did not converge in 2 iterations" "$O/st2.err" &&
  ! grep -q "depends on its start" "$O/st2.err"; then
  pass sd_iteration_limit_no_hint
else
  fail sd_iteration_limit_no_hint "$(cat "$O/st2.err")"
fi
