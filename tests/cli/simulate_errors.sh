# kip-optimize simulate: bad program files are refused with file:line.
. tests/cli/lib.sh
d=$KIP_TMP/simulate_errors
mkdir -p "$d"
out=$d/motion.sto
S="$KIP_BIN/kip-optimize simulate"

sed 's/^level = 0.3515, 0.3365, 0.3515, 0.3365, 0.3515/level = 0.3515, 1.5, 0.3515, 0.3365, 0.3515/' data/swing.program.ini >"$d/level.ini"
expect_refusal level_out_of_range 1 "level.ini:[0-9]+: shoulder level 1.5 outside" "$out" -- \
  $S --program "$d/level.ini" -o "$out"
sed 's/^phi_dot .*$//' data/kipup.program.ini >"$d/missing.ini"
expect_refusal missing_initial 1 "missing.ini: missing key 'initial.phi_dot'" "$out" -- \
  $S --program "$d/missing.ini" -o "$out"
printf 'typo_key = 3\n' | cat data/swing.program.ini - >"$d/typo.ini"
expect_refusal unknown_key 1 "typo.ini:[0-9]+: unknown key 'performer.typo_key'" "$out" -- \
  $S --program "$d/typo.ini" -o "$out"
sed 's/^lower = -90, 15, 5 .*$/lower = 190, 15, 5/' data/limits.ini >"$d/limits.ini"
sed 's/^upper = 150, 10, -15 .*$/upper = 150, 10, -15\nupper_cap = -3/' data/limits.ini >"$d/cap.ini"
expect_refusal cap_sign 1 "cap.ini:[0-9]+: shoulder.upper_cap must be positive" "$out" -- \
  $S --program data/kipup.program.ini --limits "$d/cap.ini" -o "$out"
expect_refusal usage 2 "required" "$out" -- $S -o "$out"
