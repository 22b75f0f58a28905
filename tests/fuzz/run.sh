#!/bin/sh
# make fuzz: run each fuzz target for FUZZ_SECONDS under libFuzzer (ASan +
# UBSan), seeded from data/ and tests/fuzz/{corpus,regress}/<target>/, and
# print the executions per target.  Any crash, hang (-timeout), leak,
# memory blow-up (-rss_limit_mb, -malloc_limit_mb) or broken promise fails
# the run; libFuzzer keeps the input that did it under
# BUILD/fuzz/run/artifacts/<target>/, to be fixed and then copied into
# tests/fuzz/regress/<target>/ (make check replays that directory).
#
#   sh tests/fuzz/run.sh BINDIR TARGET...    (FUZZ_SECONDS, default 60)
set -u
bindir=$1
shift
secs=${FUZZ_SECONDS:-60}
top=$(cd "$(dirname "$0")/../.." && pwd)
bindir=$(cd "$bindir" && pwd)
export KIP_TOP="$top"
cd "$top" || exit 1
run=$bindir/run
mkdir -p "$run"
# The targets' own scratch files, removed at the end.
# On tmpfs when there is one: a file there costs a few system calls, not a
# disk write (several times the executions of the path-based targets).
scratch=${TMPDIR:-/tmp}
[ -d /dev/shm ] && [ -w /dev/shm ] && scratch=/dev/shm
KIP_FUZZ_TMP=$(mktemp -d "$scratch/kipfuzz.XXXXXX")
export KIP_FUZZ_TMP
trap 'rm -rf "$KIP_FUZZ_TMP"' EXIT

# Seeds from data/: the files the parsers read in the demo.  Series are cut
# to their first rows so that a seed is small enough to mutate quickly.
data_seeds() { # target dir
  case $1 in
  sto)
    for f in data/*.sto; do
      awk '/^nRows=/ { print "nRows=30"; next }
           { print }
           /^endheader/ { h = NR }
           h && NR > h + 31 { exit }' "$f" >"$2/data_$(basename "$f")"
    done
    ;;
  ini) cp data/*.ini "$2/" ;;
  subject | model) cp data/subject.ini "$2/" ;;
  limits) cp data/limits.ini "$2/" ;;
  program) cp data/*.program.ini "$2/" ;;
  bc) cp data/table1.ini "$2/" ;;
  scene) cp data/scene.ini "$2/" ;;
  esac
}

failed=0
summary=""
for t in "$@"; do
  seeds=$run/seeds/$t corpus=$run/corpus/$t art=$run/artifacts/$t
  rm -rf "$seeds" "$art"
  mkdir -p "$seeds" "$corpus" "$art"
  data_seeds "$t" "$seeds"
  for kept in tests/fuzz/corpus/"$t" tests/fuzz/regress/"$t"; do
    [ -d "$kept" ] && cp "$kept"/* "$seeds/" 2>/dev/null
  done
  echo "fuzz_$t: $secs s"
  # The first directory collects what the fuzzer finds (kept between runs);
  # the seeds are only read.
  "$bindir/fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=1024 -max_len=8192 -print_final_stats=1 \
    -artifact_prefix="$art/" "$corpus" "$seeds" >"$run/$t.log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$run/$t.log")
  if [ $rc -ne 0 ] || ls "$art" | grep -q .; then
    failed=1
    echo "FAIL fuzz_$t (exit $rc): see $run/$t.log"
    grep -E '^==[0-9]+==|SUMMARY|broken promise|runtime error|Test unit written' \
      "$run/$t.log" | head -8
    summary="$summary$(printf '%-14s %12s  FAIL' "fuzz_$t" "${execs:-?}")
"
  else
    summary="$summary$(printf '%-14s %12s  ok' "fuzz_$t" "${execs:-?}")
"
  fi
done
echo "target         executions in $secs s"
printf '%s' "$summary"
[ $failed -eq 0 ]
