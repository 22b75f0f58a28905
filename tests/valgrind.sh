#!/bin/sh
# make valgrind: every stage of the demo once under valgrind's memcheck,
# on the demo's own inputs (DEMO, the output directory of a finished `make
# demo`), each writing into a scratch directory.  A definite leak or any
# memory error fails (--error-exitcode); suppressions are for third-party
# libraries only (tests/valgrind.supp).  The minimum-time kip-ups (sd2,
# sd3, direct) run 3 iterations (a full run would take far too long under
# valgrind): the same code, ending in the not-converged path that writes
# the best iterate; the example problem runs to convergence.
#
#   sh tests/valgrind.sh BIN DEMO SCRATCH [SHIM.so]
# SHIM (tests/valgrind_hwy.c) is preloaded under valgrind only.
set -u
bin=$1 demo=$2 work=$3 shim=${4:-}
cd "$(dirname "$0")/.." || exit 1
rm -rf "$work"
mkdir -p "$work/out" "$work/log"
vg="valgrind -q --leak-check=full --errors-for-leak-kinds=definite
  --show-leak-kinds=definite --error-exitcode=99 --track-fds=no
  --suppressions=tests/valgrind.supp --gen-suppressions=all"
o=$work/out
failed=0 ran=0
summary=""

stage() { # name allowed-exit command...
  name=$1 allowed=$2
  shift 2
  ran=$((ran + 1))
  # shellcheck disable=SC2086
  LD_PRELOAD=$shim $vg --log-file="$work/log/$name.log" "$@" \
    >"$work/log/$name.out" 2>&1
  rc=$?
  if [ $rc -eq 99 ]; then
    verdict="FAIL (leak or memory error, see $work/log/$name.log)"
    failed=1
  elif [ $rc -ne "$allowed" ]; then
    verdict="FAIL (exit $rc, expected $allowed: $(tail -1 "$work/log/$name.out"))"
    failed=1
  else
    verdict="clean"
  fi
  summary="$summary$(printf '%-22s %s' "$name" "$verdict")
"
  echo "$name: $verdict"
}

HZ=13.44
stage synth_rods 0 "$bin/kip-synth" --rods 10,-35,60,-80 --duration 2 \
  --scene data/scene.ini -o "$o/rods.calib.avi"
stage ingest_take 0 "$bin/kip-ingest" data/kipup.take.avi --strobe-hz $HZ \
  --calibration data/strobe.calib.avi -o "$o/kipup.take.json"
stage ingest_rods 0 "$bin/kip-ingest" "$demo/rods.calib.avi" --strobe-hz $HZ \
  -o "$o/rods.calib.json"
stage ingest_subject 0 "$bin/kip-ingest" subject data/subject.ini \
  -o "$o/model.ini"
stage digitize 0 "$bin/kip-digitize" "$demo/kipup.take.json" \
  --overlay "$o/kipup.overlay.pdf" --overlay-png "$o/kipup.overlay.png" \
  -o "$o/kipup.angles.sto"
stage digitize_calibrate 0 "$bin/kip-digitize" calibrate "$demo/rods.calib.json" \
  --rods 10,-35,60,-80 -o "$o/rods.calib.ini"
sd=$(sed -n 's/^angle_sd_deg *= *\([-0-9.eE+]*\).*/\1/p' "$demo/rods.calib.ini")
stage smooth 0 "$bin/kip-smooth" "$demo/kipup.angles.sto" --columns phi,theta,psi \
  ${sd:+--sigma-deg "$sd"} -o "$o/kipup.smoothed.sto"
stage validate_film 0 "$bin/kip-validate" "$demo/kipup.smoothed.sto" \
  --model data/subject.ini --restart 0.6,1.2,1.8 -o "$o/kipup.film.validate.sto"
stage validate_swing 0 "$bin/kip-validate" data/swing.sto \
  --model data/subject.ini -o "$o/swing.validate.sto"
stage validate_restarts 0 "$bin/kip-validate" data/kipup.sto \
  --model data/subject.ini --restart 0.6,1.2,1.8 -o "$o/kipup.restarts.validate.sto"
stage quasi_example 0 "$bin/kip-optimize" --method quasi --problem example \
  --intervals 25 --tf 2.05 -o "$o/quasi.example.2.05.sto"
stage sd2_example 0 "$bin/kip-optimize" --method sd2 --problem example \
  -o "$o/sd2.example.sto"
stage sd2_kipup_3iter 1 "$bin/kip-optimize" --method sd2 --max-iter 3 \
  -o "$o/mintime.sd2.sto"
stage sd3_kipup_3iter 1 "$bin/kip-optimize" --method sd3 --max-iter 3 \
  -o "$o/mintime.sd3.sto"
stage direct_example 0 "$bin/kip-optimize" --method direct --problem example \
  -o "$o/direct.example.sto"
stage direct_example_starts 0 "$bin/kip-optimize" --method direct \
  --problem example --guess collocation --guess collocation \
  -o "$o/direct.example.starts.sto"
stage direct_kipup_3iter 1 "$bin/kip-optimize" --method direct --max-iter 3 \
  -o "$o/mintime.direct.sto"
stage simulate 0 "$bin/kip-optimize" simulate --program data/kipup.program.ini \
  -o "$o/kipup.motion.sto"
stage report 0 "$bin/kip-report" --dir "$demo" --png-dir "$o/figures" \
  -o "$o/report.pdf"
# And one refusal, the path every bad input takes.
stage refusal 1 "$bin/kip-validate" data/limits.ini -o "$o/bad.sto"

echo "valgrind: $ran stages"
printf '%s' "$summary"
[ $failed -eq 0 ]
