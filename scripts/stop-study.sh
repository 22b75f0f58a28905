#!/bin/sh
# The minimum time against the joint stops' torque bound (docs/model.md
# §5.4): the direct method with --stop-torque-max T for each T, from the
# smallest the boundary states allow to none, each run started from the
# previous one's solution, and the table of what each gives.
#
# Usage: stop-study.sh KIP_OPTIMIZE OUTDIR T1,T2,...,none
# Writes OUTDIR/stop-study.tsv (and OUTDIR/stop-study/mintime.stopsT.sto
# for each T: a folder of their own, since each run starts from the one
# before and so is not the make target of the same name, which make demo
# may be writing at the same time under -j):
#   T_ftlb  tf_s  tf_sd_s  converged  stop_torque_max_ftlb  shoulder_lo_rad
#   hip_lo_rad  hip_hi_rad  replay_terminal_error
# A T below what the boundary states carry is refused by kip-optimize and
# recorded as "refused".
set -u
opt=$1 dir=$2 list=$3
mkdir -p "$dir/stop-study"
tmp=$dir/.stop-study.tsv.$$
trap 'rm -f "$tmp"' EXIT
meta() { sed -n "s/^$2=//p" "$1" | head -1; }
# shoulder_lo 0.1950, hip_lo 0.0000, hip_hi 1.2451 (...) -> the one asked
pen() { meta "$1" stop_penetration_rad | tr ',' '\n' |
  awk -v k="$2" '$1 == k { print $2 }'; }
printf 'T_ftlb\ttf_s\ttf_sd_s\tconverged\tstop_torque_max_ftlb\tshoulder_lo_rad\thip_lo_rad\thip_hi_rad\treplay_terminal_error\n' >"$tmp"
guess=""
for T in $(echo "$list" | tr ',' ' '); do
  out=$dir/stop-study/mintime.stops$T.sto
  if [ "$T" = none ]; then bound=""; else bound="--stop-torque-max $T"; fi
  # shellcheck disable=SC2086
  if "$opt" --method direct $bound ${guess:+--guess "$guess"} -o "$out" \
    2>"$dir/.stop-study.err"; then
    guess=$out
    printf '%s\t%s\t%s\tyes\t%s\t%s\t%s\t%s\t%s\n' "$T" "$(meta "$out" tf)" \
      "$(meta "$out" tf_sd | awk '{print $1}')" \
      "$(meta "$out" stop_torque_max_ftlb | awk '{print $1}')" \
      "$(pen "$out" shoulder_lo)" "$(pen "$out" hip_lo)" "$(pen "$out" hip_hi)" \
      "$(meta "$out" replay_terminal_error)" >>"$tmp"
  else
    printf '%s\tnan\tnan\trefused\tnan\tnan\tnan\tnan\tnan\n' "$T" >>"$tmp"
    echo "stop-study: T = $T: $(head -1 "$dir/.stop-study.err")" >&2
  fi
  echo "stop-study: T = $T ft-lb done" >&2
done
rm -f "$dir/.stop-study.err"
mv "$tmp" "$dir/stop-study.tsv"
trap - EXIT
