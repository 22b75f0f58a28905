# IPOPT reads ./ipopt.opt when it finds one; kip-optimize sets every option
# itself, so a stray options file in the user's directory must not change
# the answer (here it would stop IPOPT after one iteration).
. tests/cli/lib.sh
O=$KIP_TMP/optimize_ipopt_opt
mkdir -p "$O"
printf 'max_iter 1\ntol 1e-1\n' >"$O/ipopt.opt"
(cd "$O" && "$KIP_BIN/kip-optimize" --method direct --problem example \
  -o ex.sto 2>ex.err)
rc=$?
tf=$(sed -n 's/^tf=//p' "$O/ex.sto" 2>/dev/null)
if [ "$rc" -eq 0 ] && awk -v t="$tf" 'BEGIN {exit !(t > 1.9999 && t < 2.0001)}'
then
  pass ipopt_opt_ignored
else
  fail ipopt_opt_ignored "exit $rc, tf '$tf': $(cat "$O/ex.err")"
fi
