#!/bin/sh
# make bench: the direct method's wall time (its targets: the kip-up in
# under 2 s on two cores, under 3 s on one; 16 starts in under 30 s).
# The example, then the kip-up from collocation's guess (the default
# start), three runs with the default threads (one per CPU) and one on a
# single thread (--threads 1); with KIP_LONG=1 also the demo's three starts
# (collocation, the sample kip-up motion, sd2's solution) in one run, for
# the spread of their local minima.
: "${KIP_BIN:?}"
T=${KIP_TMP:-$(mktemp -d)}
meta() { sed -n "s/^$2=//p" "$1" | head -1; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.1f", b - a}'; }
t0=$(date +%s.%N)
"$KIP_BIN/kip-optimize" --method direct --problem example -o "$T/dex.sto" 2>/dev/null
t1=$(date +%s.%N)
echo "kip-optimize --method direct, example: $(secs "$t0" "$t1") s, tf $(meta "$T/dex.sto" tf)"
ncpu=$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)
for run in 1 2 3 single; do
  if [ "$run" = single ]; then th=1 target=3; else th=$ncpu target=2; fi
  t0=$(date +%s.%N)
  "$KIP_BIN/kip-optimize" --method direct --threads "$th" -o "$T/dkip.sto" 2>/dev/null
  t1=$(date +%s.%N)
  echo "kip-optimize --method direct, kip-up (run $run, $th threads): $(secs "$t0" "$t1") s (target $target s), tf $(meta "$T/dkip.sto" tf), replay $(meta "$T/dkip.sto" replay_terminal_error)"
done
# The 16-start search (target: under 30 s): collocation's guess at six
# final times and ten bang-bang programs, a process per CPU.
t0=$(date +%s.%N)
"$KIP_BIN/kip-optimize" --method direct --starts 16 -o "$T/d16.sto" 2>/dev/null
t1=$(date +%s.%N)
echo "kip-optimize --method direct --starts 16: $(secs "$t0" "$t1") s (target 30 s); $(meta "$T/d16.sto" starts_spread)"
if [ -n "${KIP_LONG:-}" ]; then
  "$KIP_BIN/kip-optimize" --method sd2 -o "$T/sd2.sto" 2>/dev/null
  t0=$(date +%s.%N)
  "$KIP_BIN/kip-optimize" --method direct --guess collocation \
    --guess data/kipup.sto --guess "$T/sd2.sto" -o "$T/dg.sto" 2>&1 | tail -1
  t1=$(date +%s.%N)
  echo "kip-optimize --method direct, three starts: $(secs "$t0" "$t1") s; $(meta "$T/dg.sto" starts); $(meta "$T/dg.sto" starts_spread)"
fi
