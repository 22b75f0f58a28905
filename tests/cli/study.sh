# make study: a study file lists takes; make reduces
# them by make reduce's rules (one reduce_take per take, from the fragment
# kip-report study writes) and draws OUT/study/summary.pdf comparing them.
# Two short takes are rendered fresh (kip-synth, 1.2 s of the sample
# kip-up, other seeds and starts), one without a truth file beside it
# (film); make -j2 study reduces both, the reports and the summary name
# them, a second run has nothing to do, the second take, filmed from the
# performer's other side (kip-synth's camera.mirror) with dark tapes on a
# light body, is digitized with its facing = left and tapes = dark, and
# bad study files are refused
# with one line naming FILE:LINE and nothing written.  Outputs go under
# KIP_TMP only.
. tests/cli/lib.sh
d=$KIP_TMP/study
rm -rf "$d"
mkdir -p "$d/film" "$d/own"
unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
B=$KIP_BIN
build=$(cd "$KIP_BIN/.." && pwd)
# The programs as built: never rebuilt here.
old=""
for p in "$build"/bin/kip-*; do old="$old -o $p"; done

sed -e '/^\[camera\]/a mirror = 1' -e 's/^grey = .*/grey = 200/' \
  -e 's/^tape_grey = .*/tape_grey = 40/' "$KIP_TOP/data/scene.ini" >"$d/mirror.ini"
(cd "$KIP_TOP" && "$B/kip-synth" data/kipup.sto --scene data/scene.ini \
  --duration 1.2 --seed 3 -o "$d/film/kipa.avi" &&
  "$B/kip-synth" data/kipup.sto --scene "$d/mirror.ini" --duration 1.2 \
    --start 0.3 --seed 11 -o "$d/film/kipb.avi" &&
  "$B/kip-synth" --rods 10,-35,60,-80 --duration 1 --scene data/scene.ini \
    -o "$d/film/rods.avi") >"$d/synth.log" 2>&1 ||
  {
    fail study_synth "$(tail -2 "$d/synth.log")"
    exit 0
  }
# The second take without its truth file: film.
mv "$d/film/kipb.avi" "$d/own/kipb.avi"

cat >"$d/study.ini" <<EOF
# two takes of the sample subject
[take kipa]
video = $d/film/kipa.avi
strobe_hz = 13.44
rods = $d/film/rods.avi
rods_deg = 10,-35,60,-80

[take kipb]
video = $d/own/kipb.avi
strobe_hz = 13.44
subject = data/subject.ini
restarts = 0.6
facing = left
tapes = dark
EOF

study() { # log study-file out [make-options]
  log=$1 file=$2 out=$3
  shift 3
  # shellcheck disable=SC2086
  make -C "$KIP_TOP" $old BUILD="$build" OUT="$out" STUDY="$file" "$@" \
    study >"$log" 2>&1
}

start=$(date +%s)
if study "$d/make1.log" "$d/study.ini" "$d/out" -j2; then
  pass "study_runs: $(($(date +%s) - start)) s (two takes, make -j2)"
else
  fail study_runs "$(tail -3 "$d/make1.log")"
  exit 0
fi

missing=""
for f in kipa/report.pdf kipb/report.pdf kipa/validate.sto kipb/torques.sto \
  study/summary.pdf study/study.mk; do
  [ -s "$d/out/$f" ] || missing="$missing $f"
done
if [ -n "$missing" ]; then
  fail study_outputs "missing under $d/out:$missing"
else
  pass study_outputs
fi

summary=$(pdftotext -layout "$d/out/study/summary.pdf" - 2>/dev/null)
case "$summary" in
*kipa*kipb*)
  if echo "$summary" | grep kipb | grep -q "film: no truth" &&
    echo "$summary" | grep kipa | grep -q "75 of 75"; then
    pass study_summary
  else
    fail study_summary "the rows do not say truth/film or the frames: $(echo "$summary" | grep kip | tr '\n' '|')"
  fi
  ;;
*) fail study_summary "the summary does not name both takes" ;;
esac
if grep -q -- "--restart 0.6 " "$d/out/kipb/validate.sto" &&
  grep -q -- "--restart 0.6,1.2,1.8" "$d/out/kipa/validate.sto"; then
  pass study_per_take_keys
else
  fail study_per_take_keys "restarts not taken per take"
fi

# kipb's mirrored film of dark tapes measured facing left, tapes dark:
# its angles as the conventions have them (theta positive through the
# kip-up), and no note that a setting may be wrong
neg=$(awk -F'\t' '/^endheader/ { h = NR + 1 } h && NR == h { for (i = 1; i <= NF; i++) if ($i == "theta") c = i }
  h && NR > h && $c != "nan" { n++; if ($c < 0) neg++ } END { printf "%d of %d", neg, n }' "$d/out/kipb/angles.sto")
if grep -q '^facing=left' "$d/out/kipb/angles.sto" &&
  grep -q '^facing=right' "$d/out/kipa/angles.sto" &&
  grep -q '^tapes=dark' "$d/out/kipb/angles.sto" &&
  grep -q '^tapes=white' "$d/out/kipa/angles.sto" &&
  ! grep -q 'note:' "$d/make1.log" &&
  [ "${neg%% of*}" = 0 ] && [ "${neg##*of }" -ge 60 ]; then
  pass study_facing
else
  fail study_facing "kipb: $(grep '^facing\|^tapes' "$d/out/kipb/angles.sto" | tr '\n' ' '); theta negative in $neg frames; $(grep note "$d/make1.log")"
fi

# The second run: nothing to do, no file rewritten.
stamp=$(ls -lR --time-style=+%s.%N "$d/out" | md5sum)
if study "$d/make2q.log" "$d/study.ini" "$d/out" -q; then
  pass study_up_to_date
else
  fail study_up_to_date "make -q: something to rebuild"
fi
study "$d/make2.log" "$d/study.ini" "$d/out" -j2
if grep -q "^kip-" "$d/make2.log"; then
  fail study_second_run "reran: $(grep '^kip-' "$d/make2.log" | tr '\n' '|')"
elif [ "$(ls -lR --time-style=+%s.%N "$d/out" | md5sum)" != "$stamp" ]; then
  fail study_second_run "files changed"
else
  pass study_second_run
fi

# With rods, the take's spline is weighted by its rods' calibration (the
# rods' clip timed with the take's own strobe_hz).
if [ -s "$d/out/kipa/rods.calib.ini" ] &&
  grep -q -- "--calibration $d/out/kipa/rods.calib.ini" \
    "$d/out/kipa/smoothed.sto" && [ ! -e "$d/out/kipb/rods.calib.ini" ]; then
  pass study_rods
else
  fail study_rods "kipa's spline not weighted by its rods, or kipb has rods"
fi

# A changed study file: the fragment is made again, and only what the
# change touches reruns (kipb's restarts: its validation and report, and
# the summary; nothing of kipa).
sleep 1
sed 's/^restarts = 0.6$/restarts = 0.5/' "$d/study.ini" >"$d/study.new" &&
  mv "$d/study.new" "$d/study.ini"
study "$d/make3.log" "$d/study.ini" "$d/out" -j2
if grep -q "STUDY_kipb_RESTARTS := 0.5" "$d/out/study/study.mk" &&
  grep -q "^kip-validate  $d/out/kipb/smoothed.sto, restarted at 0.5 s" \
    "$d/make3.log" && grep -q "^kip-report    $d/out/study/summary.pdf" \
    "$d/make3.log" && ! grep -q "out/kipa/" "$d/make3.log"; then
  pass study_changed_file
else
  fail study_changed_file "$(grep '^kip-' "$d/make3.log" | tr '\n' '|')"
fi

# Bad study files: one line from kip-report naming FILE:LINE, make fails,
# nothing written into the output root.
bad() { # name pattern file-text
  printf '%s\n' "$3" >"$d/bad.ini"
  rm -rf "$d/outbad"
  if study "$d/bad.log" "$d/bad.ini" "$d/outbad"; then
    fail "$1" "make study succeeded"
  elif [ "$(grep -c '^kip-report study:' "$d/bad.log")" -ne 1 ] ||
    ! grep '^kip-report study:' "$d/bad.log" | grep -Eq -- "$2"; then
    fail "$1" "$(tr '\n' '|' <"$d/bad.log")"
  elif [ -e "$d/outbad" ]; then
    fail "$1" "wrote $(find "$d/outbad" | tr '\n' ' ')"
  else
    pass "$1"
  fi
}
bad study_unknown_key "bad.ini:3: unknown key 'strobe'" "[take a]
video = $d/film/kipa.avi
strobe = 13.44"
bad study_missing_video "bad.ini:1: take 'a' has no video" "[take a]
strobe_hz = 13.44"
bad study_duplicate_take "bad.ini:4: take 'a' twice \(first on line 1\)" "[take a]
video = $d/film/kipa.avi
strobe_hz = 13.44
[take a]
video = $d/own/kipb.avi"
bad study_bad_facing "bad.ini:1: take 'a': facing 'up': right or left" "[take a]
video = $d/film/kipa.avi
strobe_hz = 13.44
facing = up"
bad study_bad_tapes "bad.ini:1: take 'a': tapes 'grey': white or dark" "[take a]
video = $d/film/kipa.avi
strobe_hz = 13.44
tapes = grey"
bad study_bad_section "bad.ini:1: want a section \[take NAME\]" "[kip a]
video = x"

# No STUDY: a usage error.
# shellcheck disable=SC2086
if make -C "$KIP_TOP" $old BUILD="$build" OUT="$d/out3" study \
  >"$d/make5.log" 2>&1; then
  fail study_needs_file "make study without STUDY succeeded"
elif grep -q "give the study file" "$d/make5.log" && [ ! -e "$d/out3" ]; then
  pass study_needs_file
else
  fail study_needs_file "$(tail -2 "$d/make5.log")"
fi
