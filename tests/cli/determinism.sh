# Determinism: the demo run twice from clean, into the same
# directory (outputs record their paths), gives byte-identical files, with
# no exception: the demo sets SOURCE_DATE_EPOCH, so kip-optimize leaves out
# its clock readings (wall_seconds, timing) and every PDF carries a fixed
# creation date (lib/kip_plot.c).
# By default the stages that take seconds: the film (ingest, digitize with
# its overlay PDF and PNG, the rods' calibration, smooth, validate), the
# validations and the example problem (quasi, sd2).  KIP_LONG=1 runs the
# whole `make demo` (the minimum-time kip-ups, its longest stages, and the
# report: PDF and PNGs).  Under SANITIZE=1 (ASan binaries) the film
# part only.  The second run is interrupted once in the middle (SIGINT to
# make and its stage, as ^C would) and then completed: an interrupted run
# must leave nothing that changes what the next one writes.
. tests/cli/lib.sh
d=$KIP_TMP/determinism
rm -rf "$d"
mkdir -p "$d"
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
build=$(cd "$KIP_BIN/.." && pwd)
out=$d/out

# The programs as built: never rebuilt here (another stage's edit in
# progress must not break this test or change the binaries under it).
old=""
for p in "$build"/bin/kip-*; do old="$old -o $p"; done

sanitized=0
ldd "$KIP_BIN/kip-smooth" 2>/dev/null | grep -q libasan && sanitized=1

film="$out/kipup.film.validate.sto $out/kipup.overlay.pdf $out/kipup.overlay.png"
fast="$film $out/swing.validate.sto $out/kipup.validate.sto
  $out/kipup.restarts.validate.sto $out/quasi.example.2.25.sto
  $out/quasi.example.2.05.sto $out/quasi.example.2.005.sto
  $out/sd2.example.sto"
if [ "${KIP_LONG:-0}" = 1 ]; then
  what="the whole demo"
  targets=demo
elif [ $sanitized = 1 ]; then
  what="the film stages (SANITIZE=1; KIP_LONG=1 for the whole demo)"
  targets=$film
else
  what="the fast stages (KIP_LONG=1 for the whole demo)"
  targets=$fast
fi

run_make() { # log targets...
  log=$1
  shift
  # shellcheck disable=SC2086
  make -s -C "$KIP_TOP" $old BUILD="$build" OUT="$out" "$@" >"$log" 2>&1
}

# First run, whole.
# shellcheck disable=SC2086
if ! run_make "$d/make1.log" $targets; then
  fail determinism_first_run "$(tail -3 "$d/make1.log")"
  exit 0
fi
mv "$out" "$d/first"

# Second run: interrupted (SIGINT to make and its stages, as ^C sends it to
# the terminal's process group) as soon as a stage has a temporary open in
# the output directory, then completed.  perl puts make in a process group
# of its own and gives it the default SIGINT (a background job of a script
# starts with SIGINT ignored).
hidden() { find "$out" -mindepth 1 -name '.*' 2>/dev/null | tr '\n' ' '; }
# shellcheck disable=SC2086
perl -e 'setpgrp(0, 0); $SIG{INT} = "DEFAULT"; exec @ARGV or die' \
  make -s -C "$KIP_TOP" $old BUILD="$build" OUT="$out" $targets \
  >"$d/make2a.log" 2>&1 &
pid=$!
seen="" n=0
while [ $n -lt 30000 ] && kill -0 $pid 2>/dev/null; do
  seen=$(hidden)
  [ -n "$seen" ] && break
  sleep 0.01
  n=$((n + 1))
done
perl -e 'kill "INT", -$ARGV[0]' "$pid" # dash's kill takes no -PGID
wait $pid
interrupted=$?
left=$(hidden)
if [ -z "$seen" ]; then
  fail determinism_interrupt "no stage was seen mid-write (make exit $interrupted)"
elif [ -n "$left" ]; then
  fail determinism_interrupt "interrupted during $seen; left behind: $left"
else
  pass "determinism_interrupt: SIGINT during $(basename $seen), make exit $interrupted, nothing left behind"
fi
# shellcheck disable=SC2086
if ! run_make "$d/make2.log" $targets; then
  fail determinism_second_run "$(tail -3 "$d/make2.log")"
  exit 0
fi

diffs="" n=0
for f in $(cd "$d/first" && find . -type f | sort); do
  n=$((n + 1))
  a=$d/first/$f b=$out/$f
  if [ ! -f "$b" ]; then
    diffs="$diffs $f(missing)"
  elif ! cmp -s "$a" "$b"; then
    diffs="$diffs $f"
  fi
done
extra=$(cd "$out" && find . -type f | sort | while read -r f; do
  [ -f "$d/first/$f" ] || printf ' %s(new)' "$f"
done)
if [ $n -eq 0 ]; then
  fail determinism "the first run wrote nothing"
elif [ -n "$diffs$extra" ]; then
  fail determinism "$what: differ:$diffs$extra"
else
  pass "determinism: $what, $n files byte-identical (the second run interrupted, then completed)"
fi
