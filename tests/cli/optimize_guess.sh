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
