#!/bin/sh
# Steepest descent (kip-optimize --method sd1|sd2|sd3): the time of one
# sd2 iteration on the kip-up (the issue's target: under 30 ms on one
# core), over the first five iterations (whose line searches take about
# eight forward passes each) and over each full run (about three), and the
# full runs, which are too long for `make check`.  Run by `make bench`
# (tests/bench.sh) with KIP_BIN set.
: "${KIP_BIN:?}"
T=${KIP_TMP:-$(mktemp -d)}
hdr() { sed -n "s/^$2=//p" "$1" | head -n 1; }
echo "kip-optimize --method sd2, kip-up, one iteration (n = 1000 intervals):"
"$KIP_BIN/kip-optimize" --method sd2 --max-iter 5 -o "$T/sd.sto" >/dev/null 2>&1
f="$T/sd.best.sto"
[ -f "$T/sd.sto" ] && f="$T/sd.sto"
echo "  $(hdr "$f" timing)"
for m in sd2 sd3 sd1; do
  t0=$(date +%s.%N)
  "$KIP_BIN/kip-optimize" --method $m -o "$T/$m.sto" >"$T/$m.log" 2>&1
  rc=$?
  t1=$(date +%s.%N)
  f="$T/$m.sto"
  [ $rc -ne 0 ] && f="$T/$m.best.sto"
  echo "kip-optimize --method $m, kip-up (exit $rc, $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s):"
  if [ -f "$f" ]; then
    echo "  tf $(hdr "$f" tf) s, terminal error $(hdr "$f" terminal_error), replay $(hdr "$f" replay_terminal_error), iterations $(hdr "$f" iterations)"
    echo "  $(hdr "$f" timing)"
    echo "  u1: $(hdr "$f" arcs_u1)"
    echo "  u2: $(hdr "$f" arcs_u2)"
  fi
  [ $rc -ne 0 ] && sed 's/^/  /' "$T/$m.log" | tail -n 1
done
exit 0
