# make reduce: a take of one's own, reduced by the
# demo's rules into OUT/NAME/ and reported with kip-report --take-only.  A
# short take is rendered fresh (kip-synth, 1.2 s of the sample kip-up,
# timed by its own flashes), reduced once with a rods calibration take
# (RODS) and once without; the report exists and is a PDF with a notes
# page naming what it left out, every stage's output is there, and a
# second make with the same arguments has nothing to do.  Nothing is
# written into the repository's out/.
. tests/cli/lib.sh
d=$KIP_TMP/reduce
rm -rf "$d"
mkdir -p "$d/film"
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
B=$KIP_BIN
build=$(cd "$KIP_BIN/.." && pwd)
# The programs as built: never rebuilt here.
old=""
for p in "$build"/bin/kip-*; do old="$old -o $p"; done

(cd "$KIP_TOP" && "$B/kip-synth" data/kipup.sto --scene data/scene.ini \
  --duration 1.2 -o "$d/film/kip03.avi" &&
  "$B/kip-synth" --rods 10,-35,60,-80 --duration 1 --scene data/scene.ini \
    -o "$d/film/rods.avi") >"$d/synth.log" 2>&1 ||
  {
    fail reduce_synth "$(tail -2 "$d/synth.log")"
    exit 0
  }

reduce() { # log make-arguments...
  log=$1
  shift
  # shellcheck disable=SC2086
  make -C "$KIP_TOP" $old BUILD="$build" OUT="$d/out" reduce \
    TAKE="$d/film/kip03.avi" STROBE_HZ=13.44 "$@" >"$log" 2>&1
}

check_outputs() { # name dir
  missing=""
  for f in take.json angles.sto overlay.png smoothed.sto validate.sto \
    torques.sto report.pdf; do
    [ -s "$2/$f" ] || missing="$missing $f"
  done
  if [ -n "$missing" ]; then
    fail "$1" "missing in $2:$missing"
  elif [ "$(head -c 4 "$2/report.pdf")" != "%PDF" ]; then
    fail "$1" "$2/report.pdf is not a PDF"
  elif ! pdftotext -f 2 -l 2 "$2/report.pdf" - 2>/dev/null |
    grep -q "Notes: what was not made"; then
    fail "$1" "no notes page naming the figures left out"
  elif ! pdftotext -f 1 -l 1 "$2/report.pdf" - 2>/dev/null |
    grep -q "synthetic"; then
    fail "$1" "the title page does not say the take is synthetic"
  else
    pass "$1: $(pdfinfo "$2/report.pdf" | awk '/^Pages:/ { print $2 }') pages"
  fi
}

# With a rods calibration take.
start=$(date +%s)
if reduce "$d/make1.log" RODS="$d/film/rods.avi"; then
  pass "reduce_runs: $(($(date +%s) - start)) s"
else
  fail reduce_runs "$(tail -3 "$d/make1.log")"
  exit 0
fi
check_outputs reduce_outputs "$d/out/kip03"
if [ -s "$d/out/kip03/rods.calib.ini" ] &&
  grep -q -- "--calibration $d/out/kip03/rods.calib.ini" \
    "$d/out/kip03/smoothed.sto"; then
  pass reduce_rods
else
  fail reduce_rods "the spline was not weighted by the rods' calibration"
fi
if grep -q '"roi_in_take": true' "$d/out/kip03/take.json"; then
  pass reduce_self_timed
else
  fail reduce_self_timed "without CALIB the take did not time itself"
fi

# The second run: nothing to do (make -q), and no file rewritten.
stamp=$(ls -l --time-style=+%s.%N "$d/out/kip03" | md5sum)
# shellcheck disable=SC2086
if make -q -C "$KIP_TOP" $old BUILD="$build" OUT="$d/out" reduce \
  TAKE="$d/film/kip03.avi" STROBE_HZ=13.44 RODS="$d/film/rods.avi"; then
  pass reduce_up_to_date
else
  fail reduce_up_to_date "make -q: something to rebuild"
fi
reduce "$d/make2.log" RODS="$d/film/rods.avi"
if grep -q "^kip-" "$d/make2.log"; then
  fail reduce_second_run "reran: $(grep '^kip-' "$d/make2.log" | tr '\n' '|')"
elif [ "$(ls -l --time-style=+%s.%N "$d/out/kip03" | md5sum)" != "$stamp" ]; then
  fail reduce_second_run "files changed"
else
  pass reduce_second_run
fi

# Touching the take reruns the chain from ingest.
sleep 1
touch "$d/film/kip03.avi"
reduce "$d/make3.log" RODS="$d/film/rods.avi"
if grep -q "^kip-ingest" "$d/make3.log" && grep -q "^kip-report" "$d/make3.log" &&
  ! grep -q "calibrate" "$d/make3.log"; then
  pass reduce_incremental
else
  fail reduce_incremental "$(tr '\n' '|' <"$d/make3.log")"
fi

# Without RODS, into another output root: the smoothing's own sigma.
# shellcheck disable=SC2086
if make -C "$KIP_TOP" $old BUILD="$build" OUT="$d/out2" reduce \
  TAKE="$d/film/kip03.avi" STROBE_HZ=13.44 >"$d/make4.log" 2>&1; then
  check_outputs reduce_without_rods "$d/out2/kip03"
else
  fail reduce_without_rods "$(tail -3 "$d/make4.log")"
fi

# No TAKE: a usage error, not the demo.
# shellcheck disable=SC2086
if make -C "$KIP_TOP" $old BUILD="$build" OUT="$d/out3" reduce \
  >"$d/make5.log" 2>&1; then
  fail reduce_needs_take "make reduce without TAKE succeeded"
elif grep -q "give the take" "$d/make5.log" && [ ! -e "$d/out3" ]; then
  pass reduce_needs_take
else
  fail reduce_needs_take "$(tail -2 "$d/make5.log")"
fi

# kip-report on the take's directory: without --take-only a missing input
# is still refused, as the demo's report refuses it; with --take-only a
# malformed one is too (only missing files are left out).
r=$d/out2/kip03
film_args="--dir $r --take $r/take.json --angles $r/angles.sto"
film_args="$film_args --overlay-png $r/overlay.png --smoothed $r/smoothed.sto"
film_args="$film_args --film-validate $r/validate.sto"
film_args="$film_args --rods-calib $r/rods.calib.ini"
# shellcheck disable=SC2086
expect_refusal reduce_report_default_refuses 1 \
  "needs $r/swing.validate.sto: .*cannot open" "$d/default.pdf" -- \
  sh -c "cd '$KIP_TOP' && exec '$B/kip-report' $film_args -o '$d/default.pdf'"
cp "$r/smoothed.sto" "$d/smoothed.good"
printf 'smoothed\nversion=1\nendheader\ntime\tphi\n0\tabc\n' >"$r/smoothed.sto"
expect_refusal reduce_report_take_only_malformed 1 \
  "smoothed.sto" "$d/malformed.pdf" -- \
  sh -c "cd '$KIP_TOP' && exec '$B/kip-report' --take-only $film_args -o '$d/malformed.pdf'"
cp "$d/smoothed.good" "$r/smoothed.sto"

# A take without a truth file beside it is film: its report says so, and
# Figure 18 (which needs the link angles only a synthetic take's truth
# carries) is left out with that reason.
mkdir -p "$d/own"
cp "$d/film/kip03.avi" "$d/own/kip04.avi"
# shellcheck disable=SC2086
if make -C "$KIP_TOP" $old BUILD="$build" OUT="$d/out4" reduce \
  TAKE="$d/own/kip04.avi" STROBE_HZ=13.44 >"$d/make6.log" 2>&1; then
  title=$(pdftotext -f 1 -l 1 "$d/out4/kip04/report.pdf" - 2>/dev/null | tr '\n' ' ')
  notes=$(pdftotext -f 2 -l 2 "$d/out4/kip04/report.pdf" - 2>/dev/null | tr '\n' ' ')
  case "$title" in
  *"is film: no truth file"*)
    case "$notes" in
    *"Figure 18"*"no truth file beside it"*) pass reduce_film_take ;;
    *) fail reduce_film_take "the notes page does not say why Figure 18 is left out" ;;
    esac
    ;;
  *) fail reduce_film_take "the title page does not call the take film" ;;
  esac
else
  fail reduce_film_take "$(tail -3 "$d/make6.log")"
fi

# A take as phones and camcorders write it (H.264 in MP4): the same
# reduction, the angles digitized by the error model for such film.
if (cd "$KIP_TOP" && "$B/kip-synth" data/kipup.sto --scene data/scene.ini \
  --duration 1.2 -o "$d/film/kip05.mp4") >"$d/synth5.log" 2>&1 &&
  # shellcheck disable=SC2086
  make -C "$KIP_TOP" $old BUILD="$build" OUT="$d/out5" reduce \
    TAKE="$d/film/kip05.mp4" STROBE_HZ=13.44 >"$d/make7.log" 2>&1; then
  if grep -q '^codec=avc1 (predicts frames from others' "$d/out5/kip05/angles.sto"; then
    check_outputs reduce_h264 "$d/out5/kip05"
  else
    fail reduce_h264 "$(grep '^codec' "$d/out5/kip05/angles.sto")"
  fi
else
  fail reduce_h264 "$(tail -3 "$d/synth5.log" "$d/make7.log")"
fi
