# The failure modes of README.md "Failure modes": one case per
# row that no other script covers yet (the table names the cases in
# film_errors.sh, validate_errors.sh, simulate_errors.sh and smooth.sh that
# cover the rest).  Each refusal: the exit code of docs/formats.md §1, one
# line on stderr naming the input, the previous output untouched and no
# temporary beside it (expect_refusal, tests/cli/lib.sh).
. tests/cli/lib.sh
d=$KIP_TMP/failure_modes
rm -rf "$d"
mkdir -p "$d"
B=$KIP_BIN
HZ=13.44
sto=$d/out.sto
avi=$d/out.avi
json=$d/out.json
ini=$d/out.ini
pdf=$d/out.pdf

# ---- missing file: every stage --------------------------------------------
none=$d/none
expect_refusal missing_motion_synth 1 "none.sto: cannot open" "$avi" -- \
  "$B/kip-synth" "$none.sto" --scene data/scene.ini -o "$avi"
expect_refusal missing_scene_synth 1 "none.ini: cannot open" "$avi" -- \
  "$B/kip-synth" data/swing.sto --scene "$none.ini" -o "$avi"
expect_refusal missing_subject_ingest 1 "none.ini: cannot open" "$ini" -- \
  "$B/kip-ingest" subject "$none.ini" -o "$ini"
expect_refusal missing_model_validate 1 "none.ini: cannot open" "$sto" -- \
  "$B/kip-validate" data/swing.sto --model "$none.ini" -o "$sto"
expect_refusal missing_bc_optimize 1 "none.ini: cannot open" "$sto" -- \
  "$B/kip-optimize" --method sd2 --bc "$none.ini" -o "$sto"
expect_refusal missing_limits_optimize 1 "none.ini: cannot open" "$sto" -- \
  "$B/kip-optimize" --method sd2 --limits "$none.ini" -o "$sto"
expect_refusal missing_program_simulate 1 "none.ini: cannot open" "$sto" -- \
  "$B/kip-optimize" simulate --program "$none.ini" -o "$sto"
mkdir -p "$d/noinputs"
expect_refusal missing_input_report 1 \
  "needs .*noinputs/[a-z.0-9]+sto: .*cannot open" "$pdf" -- \
  "$B/kip-report" --dir "$d/noinputs" -o "$pdf"

# ---- empty file: every stage ------------------------------------------------
e=$d/empty
for x in avi json sto ini; do : >"$e.$x"; done
expect_refusal empty_video_ingest 1 "empty.avi: not a video OpenCV can open" \
  "$json" -- "$B/kip-ingest" "$e.avi" --strobe-hz $HZ -o "$json"
expect_refusal empty_take_digitize 1 "empty.json:1: unexpected end of file" \
  "$sto" -- "$B/kip-digitize" "$e.json" -o "$sto"
expect_refusal empty_series_smooth 1 "empty.sto:1: empty file" "$sto" -- \
  "$B/kip-smooth" "$e.sto" -o "$sto"
expect_refusal empty_series_validate 1 "empty.sto:1: empty file" "$sto" -- \
  "$B/kip-validate" "$e.sto" -o "$sto"
expect_refusal empty_motion_synth 1 "empty.sto:1: empty file" "$avi" -- \
  "$B/kip-synth" "$e.sto" --scene data/scene.ini -o "$avi"
expect_refusal empty_scene_synth 1 "empty.ini: missing key" "$avi" -- \
  "$B/kip-synth" data/swing.sto --scene "$e.ini" -o "$avi"
expect_refusal empty_subject_ingest 1 "empty.ini: missing key 'subject\." \
  "$ini" -- "$B/kip-ingest" subject "$e.ini" -o "$ini"
expect_refusal empty_model_validate 1 "empty.ini: missing key 'links\." "$sto" -- \
  "$B/kip-validate" data/swing.sto --model "$e.ini" -o "$sto"
expect_refusal empty_bc_optimize 1 "empty.ini: missing key 'initial\." "$sto" -- \
  "$B/kip-optimize" --method sd2 --bc "$e.ini" -o "$sto"
expect_refusal empty_limits_optimize 1 "empty.ini: missing key" "$sto" -- \
  "$B/kip-optimize" --method sd2 --limits "$e.ini" -o "$sto"
expect_refusal empty_program_simulate 1 "empty.ini: missing key" "$sto" -- \
  "$B/kip-optimize" simulate --program "$e.ini" -o "$sto"
# A directory opens like a file but does not read.
expect_refusal directory_as_series 1 "failure_modes: read error" "$sto" -- \
  "$B/kip-smooth" "$d" -o "$sto"
expect_refusal directory_as_model 1 "failure_modes: read error" "$sto" -- \
  "$B/kip-validate" data/swing.sto --model "$d" -o "$sto"

# ---- truncated and undecodable video after kip-ingest: kip-digitize -------
"$B/kip-synth" data/swing.sto --scene data/scene.ini --duration 1 \
  -o "$d/sw.avi" 2>/dev/null
"$B/kip-ingest" "$d/sw.avi" --strobe-hz $HZ -o "$d/sw.json" 2>/dev/null
cp "$d/sw.avi" "$d/sw.full.avi"
# An inconsistent manifest (kip_take's checks): times that disagree with
# the frame rate, a take that timed itself with another clip's length.
awk '/"frame_times"/ { sub(/, [0-9.e-]+,/, ", 0.5,") } { print }' "$d/sw.json" \
  >"$d/times.json"
expect_refusal take_frame_times_disagree 1 \
  "times.json: \"frame_times\"\[1\]: 0.5 is not 1 / frame_rate = [0-9.]+ s" "$sto" -- \
  "$B/kip-digitize" "$d/times.json" -o "$sto"
sed 's/"timing_frames": [0-9]*/"timing_frames": 61/' "$d/sw.json" >"$d/timing.json"
expect_refusal take_timing_frames 1 \
  "timing.json: \"timing_frames\" = 61, but the take \([0-9]+ frames\) timed itself" \
  "$sto" -- "$B/kip-digitize" "$d/timing.json" -o "$sto"
head -c 150000 "$d/sw.full.avi" >"$d/sw.avi"
expect_refusal truncated_video_digitize 1 \
  "sw.avi: frame [0-9]+: cannot decode \(truncated" "$sto" -- \
  "$B/kip-digitize" "$d/sw.json" -o "$sto"
garbage_bytes 65536 7 >"$d/sw.avi"
expect_refusal undecodable_video_digitize 1 "sw.avi: not a video OpenCV can open" \
  "$sto" -- "$B/kip-digitize" "$d/sw.json" -o "$sto"

# ---- zero and one strobe flash: kip-ingest ---------------------------------
# The lamp flashes first at 46 ms, in frame 7: 0.1 s sees none, 0.15 s one.
"$B/kip-synth" --lamp-only --duration 0.1 --scene data/scene.ini \
  -o "$d/zero.avi" 2>/dev/null
expect_refusal zero_flashes 1 "zero.avi: no strobe flashes in --strobe-roi" \
  "$json" -- "$B/kip-ingest" "$d/zero.avi" --strobe-hz $HZ \
  --strobe-roi 11,11,10,10 -o "$json"
"$B/kip-synth" --lamp-only --duration 0.15 --scene data/scene.ini \
  -o "$d/one.avi" 2>/dev/null
expect_refusal one_flash 1 "one.avi: only 1 frame saw a flash: too few" \
  "$json" -- "$B/kip-ingest" "$d/one.avi" --strobe-hz $HZ \
  --strobe-roi 11,11,10,10 -o "$json"

# ---- all tapes lost: kip-digitize, then kip-smooth -------------------------
# Tapes as grey as the body: nothing on film to measure.  kip-digitize may
# refuse such a take itself; today it writes NaN rows with their reason
# codes (valid_frames=0), and kip-smooth refuses the series.
sed 's/^tape_grey *=.*/tape_grey = 48/' data/scene.ini >"$d/notape.ini"
grep -q '^grey = 48' "$d/notape.ini" || fail all_tapes_lost "body grey is not 48 in data/scene.ini"
"$B/kip-synth" data/kipup.sto --scene "$d/notape.ini" --duration 1 \
  -o "$d/notape.avi" 2>/dev/null
"$B/kip-ingest" "$d/notape.avi" --strobe-hz $HZ -o "$d/notape.json" 2>/dev/null
ang=$d/notape.angles.sto
printf 'previous\n' >"$ang"
"$B/kip-digitize" "$d/notape.json" -o "$ang" 2>"$d/dig.err"
rc=$?
if [ $rc -eq 1 ] && [ "$(wc -l <"$d/dig.err")" -eq 1 ] &&
  grep -q notape "$d/dig.err" && [ "$(cat "$ang")" = previous ]; then
  pass all_tapes_lost_digitize_refuses
elif [ $rc -eq 0 ] && grep -q '^valid_frames=0 of' "$ang"; then
  expect_refusal all_tapes_lost 1 "notape.angles.sto: column 'phi': [0-9]+ valid samples" \
    "$d/notape.smoothed.sto" -- "$B/kip-smooth" "$ang" --columns phi,theta,psi \
    -o "$d/notape.smoothed.sto"
else
  fail all_tapes_lost "kip-digitize exit $rc: $(cat "$d/dig.err") $(grep valid_frames "$ang")"
fi

# ---- NaN and inf in a series -------------------------------------------------
awk 'BEGIN { OFS = "\t" } f == 1 { n++ } f == 1 && n == 30 { $5 = "inf" }
     /^endheader/ { print; f = 1; getline; print; next } { print }' data/kipup.sto >"$d/inf.sto"
expect_refusal inf_cell_smooth 1 "inf.sto:[0-9]+: column 'theta': infinite value" \
  "$sto" -- "$B/kip-smooth" "$d/inf.sto" -o "$sto"
expect_refusal inf_cell_validate 1 "inf.sto:[0-9]+: column 'theta': infinite value" \
  "$sto" -- "$B/kip-validate" "$d/inf.sto" -o "$sto"
expect_refusal inf_cell_synth 1 "inf.sto:[0-9]+: column 'theta': infinite value" \
  "$avi" -- "$B/kip-synth" "$d/inf.sto" --scene data/scene.ini -o "$avi"
awk 'BEGIN { OFS = "\t" } f == 1 { n++ } f == 1 && n == 30 { $1 = "nan" }
     /^endheader/ { print; f = 1; getline; print; next } { print }' data/kipup.sto >"$d/nantime.sto"
expect_refusal nan_time 1 "nantime.sto:[0-9]+: non-increasing time nan" "$sto" -- \
  "$B/kip-smooth" "$d/nantime.sto" -o "$sto"
awk 'BEGIN { OFS = "\t" } f == 1 { n++ } f == 1 && n == 30 { $5 = "nan" }
     /^endheader/ { print; f = 1; getline; print; next } { print }' data/kipup.sto >"$d/nan.sto"
expect_refusal nan_angle_synth 1 "nan.sto: .*nan" "$avi" -- \
  "$B/kip-synth" "$d/nan.sto" --scene data/scene.ini -o "$avi"

# ---- non-increasing time -----------------------------------------------------
awk 'BEGIN { OFS = "\t" } f == 1 { n++ } f == 1 && n == 30 { $1 = prev }
     f == 1 { prev = $1 } /^endheader/ { print; f = 1; getline; print; next } { print }' \
  data/kipup.sto >"$d/repeat.sto"
expect_refusal repeated_time_synth 1 "repeat.sto:[0-9]+: non-increasing time" "$avi" -- \
  "$B/kip-synth" "$d/repeat.sto" --scene data/scene.ini -o "$avi"
expect_refusal repeated_time_smooth 1 "repeat.sto:[0-9]+: non-increasing time" "$sto" -- \
  "$B/kip-smooth" "$d/repeat.sto" -o "$sto"

# ---- a series shorter than the smoother needs --------------------------------
printf 'm\nversion=1\nnRows=3\nnColumns=2\ninDegrees=no\nendheader\ntime\ta\n0\t0\n0.1\t1\n0.2\t0\n' \
  >"$d/three.sto"
expect_refusal short_series_butterworth 1 \
  "three.sto: column 'a': 3 valid samples; butterworth needs at least" "$sto" -- \
  "$B/kip-smooth" "$d/three.sto" --method butterworth -o "$sto"
expect_refusal short_series_savgol 1 \
  "three.sto: column 'a': 3 valid samples; savgol needs at least" "$sto" -- \
  "$B/kip-smooth" "$d/three.sto" --method savgol -o "$sto"
printf 'm\nversion=1\nnRows=0\nnColumns=2\ninDegrees=no\nendheader\ntime\ta\n' >"$d/norows.sto"
expect_refusal no_rows_smooth 1 "norows.sto: no data rows" "$sto" -- \
  "$B/kip-smooth" "$d/norows.sto" -o "$sto"
awk '/^nRows=/ { print "nRows=1"; next } { print } f { exit }
     /^endheader/ { getline; print; f = 1 }' data/kipup.sto >"$d/onerow.sto"
expect_refusal short_series_validate 1 "onerow.sto: 1 rows; at least [0-9]+ are needed" \
  "$sto" -- "$B/kip-validate" "$d/onerow.sto" -o "$sto"

# ---- a model with a negative mass or inertia -------------------------------
"$B/kip-ingest" subject data/subject.ini -o "$d/model.ini" >/dev/null 2>&1
sed 's/^m2 *= *\([0-9.]*\)/m2  = -\1/' "$d/model.ini" >"$d/negmass.ini"
sed 's/^I3 *= *\([0-9.]*\)/I3  = -\1/' "$d/model.ini" >"$d/neginertia.ini"
expect_refusal negative_mass_validate 1 "negmass.ini: m2 = -[0-9.]+: must be positive" \
  "$sto" -- "$B/kip-validate" data/swing.sto --model "$d/negmass.ini" -o "$sto"
expect_refusal negative_mass_optimize 1 "negmass.ini: m2 = -[0-9.]+: must be positive" \
  "$sto" -- "$B/kip-optimize" --method sd2 --model "$d/negmass.ini" -o "$sto"
expect_refusal negative_inertia_simulate 1 "neginertia.ini: I3 = -[0-9.]+: must be positive" \
  "$sto" -- "$B/kip-optimize" simulate --program data/swing.program.ini \
  --model "$d/neginertia.ini" -o "$sto"
sed 's/^weight *=.*/weight = -150/' data/subject.ini >"$d/negweight.ini"
expect_refusal negative_weight_subject 1 "negweight.ini:[0-9]+: subject.weight: must be positive" \
  "$ini" -- "$B/kip-ingest" subject "$d/negweight.ini" -o "$ini"
# A weight that reads fine but leaves Barter's regressions: named too.
sed 's/^weight *=.*/weight = 20/' data/subject.ini >"$d/light.ini"
expect_refusal light_subject_model 1 "light.ini: weight 20.0 lb is outside the range of Barter" \
  "$sto" -- "$B/kip-validate" data/swing.sto --model "$d/light.ini" -o "$sto"

# ---- limits with the lower above the upper ------------------------------------
# Swapped polynomials, and a lower bound written positive.
awk '/^\[shoulder\]/ { s = 1 } /^\[hip\]/ { s = 0 }
     s && /^upper *=/ { sub(/^upper/, "lower"); print; next }
     s && /^lower *=/ { sub(/^lower/, "upper"); print; next }
     s && /_cap/ { next } { print }' data/limits.ini >"$d/swapped.ini"
sed 's/^lower = -150, -60, 25 .*$/lower = 150, 60, 25/' data/limits.ini >"$d/poslower.ini"
expect_refusal limits_swapped_optimize 1 \
  "swapped.ini: shoulder lower limit above upper limit at" "$sto" -- \
  "$B/kip-optimize" --method sd2 --limits "$d/swapped.ini" -o "$sto"
expect_refusal limits_swapped_simulate 1 \
  "swapped.ini: shoulder lower limit above upper limit at" "$sto" -- \
  "$B/kip-optimize" simulate --program data/swing.program.ini \
  --limits "$d/swapped.ini" -o "$sto"
expect_refusal limits_positive_lower 1 "poslower.ini: hip lower limit above upper limit at" \
  "$sto" -- "$B/kip-optimize" --method sd2 --limits "$d/poslower.ini" -o "$sto"
if "$B/kip-optimize" simulate --program data/swing.program.ini \
  --limits data/limits.ini -o "$d/ok.sto" 2>"$d/err"; then
  pass limits_shipped_accepted
else
  fail limits_shipped_accepted "$(cat "$d/err")"
fi

# ---- unreachable boundary conditions ---------------------------------------
# The example's (0,0) -> (1,0) takes 2 s at least: not in 1.9 s.
expect_refusal unreachable_bc_example 1 "t_f = 1.9.*best iterate in .*out.best.sto" \
  "$sto" -- "$B/kip-optimize" --method quasi --problem example --intervals 25 \
  --tf 1.9 -o "$sto"
if [ "${KIP_LONG:-0}" = 1 ]; then
  # theta = 6.5 rad at the end: beyond any kip-up (about 10 s of descent).
  sed 's/^theta     = 2.88/theta     = 6.5/' data/table1.ini >"$d/far.ini"
  expect_refusal unreachable_bc_kipup 1 "terminal error stays at .*best iterate in" \
    "$sto" -- "$B/kip-optimize" --method sd2 --bc "$d/far.ini" -o "$sto"
fi

# ---- an optimizer out of iterations ------------------------------------------
rm -f "$d/out.best.sto"
expect_refusal out_of_iterations_sd2 1 \
  "sd2 did not converge in 2 iterations: terminal error .*best iterate in .*out.best.sto" \
  "$sto" -- "$B/kip-optimize" --method sd2 --max-iter 2 -o "$sto"
if [ -s "$d/out.best.sto" ] && head -1 "$d/out.best.sto" | grep -q .; then
  pass out_of_iterations_best_iterate_whole
else
  fail out_of_iterations_best_iterate_whole "no $d/out.best.sto"
fi

# ---- an output directory that cannot be written ------------------------------
# Under a regular file (ENOTDIR: works for root too), every stage.
: >"$d/file"
nd=$d/file/sub
ndcheck() { # name pattern command... (no previous output can exist there)
  name=$1 pattern=$2
  shift 2
  "$@" >/dev/null 2>"$d/nd.err"
  rc=$?
  if [ $rc -eq 1 ] && [ "$(wc -l <"$d/nd.err")" -eq 1 ] &&
    grep -Eq -- "$pattern" "$d/nd.err" && [ ! -s "$d/file" ]; then
    pass "$name"
  else
    fail "$name" "exit $rc: $(cat "$d/nd.err")"
  fi
}
ndcheck notdir_synth "file/sub/k.avi: cannot create output: Not a directory" \
  "$B/kip-synth" data/swing.sto --scene data/scene.ini --duration 0.2 -o "$nd/k.avi"
ndcheck notdir_synth_png "file/sub/seq: cannot create output: Not a directory" \
  "$B/kip-synth" data/swing.sto --scene data/scene.ini --duration 0.2 \
  -o "$nd/seq/%04d.png"
ndcheck notdir_ingest "file/sub/t.json: cannot create output: Not a directory" \
  "$B/kip-ingest" "$d/sw.full.avi" --strobe-hz $HZ -o "$nd/t.json"
ndcheck notdir_ingest_subject "file/sub/m.ini: cannot create output: Not a directory" \
  "$B/kip-ingest" subject data/subject.ini -o "$nd/m.ini"
cp "$d/sw.full.avi" "$d/sw.avi"
ndcheck notdir_digitize "file/sub/a.sto: cannot create output: Not a directory" \
  "$B/kip-digitize" "$d/sw.json" -o "$nd/a.sto"
ndcheck notdir_smooth "file/sub/s.sto: cannot create output: Not a directory" \
  "$B/kip-smooth" data/swing.sto --columns phi -o "$nd/s.sto"
ndcheck notdir_validate "file/sub/v.sto: cannot create output: Not a directory" \
  "$B/kip-validate" data/swing.sto -o "$nd/v.sto"
ndcheck notdir_optimize "file/sub/q[a-z.]*.sto: cannot create output: Not a directory" \
  "$B/kip-optimize" --method quasi --problem example --intervals 25 --tf 2.25 \
  -o "$nd/q.sto"
ndcheck notdir_simulate "file/sub/m.sto: cannot create output: Not a directory" \
  "$B/kip-optimize" simulate --program data/swing.program.ini -o "$nd/m.sto"

# A read-only directory holding the previous output.  Root ignores the
# mode, so as root the stage runs as nobody (setpriv); the inputs are
# world-readable.
ro=$(mktemp -d "${TMPDIR:-/tmp}/kip-ro.XXXXXX")
chmod 755 "$ro"
printf 'previous\n' >"$ro/s.sto"
printf 'previous\n' >"$ro/k.avi"
chmod 555 "$ro"
as_user=""
if [ "$(id -u)" -eq 0 ]; then
  as_user="setpriv --reuid=65534 --regid=65534 --clear-groups"
fi
expect_refusal readonly_dir_smooth 1 "s.sto: cannot create output: Permission denied" \
  "$ro/s.sto" -- $as_user "$B/kip-smooth" data/swing.sto --columns phi -o "$ro/s.sto"
expect_refusal readonly_dir_synth 1 "k.avi: cannot create output: Permission denied" \
  "$ro/k.avi" -- $as_user "$B/kip-synth" data/swing.sto --scene data/scene.ini \
  --duration 0.2 --truth "$d/ro.truth.sto" -o "$ro/k.avi"
chmod 755 "$ro"
rm -rf "$ro"

# A full disk: every write past a file-size limit fails (EFBIG, SIGXFSZ
# ignored), as past the end of a full disk (ENOSPC); the stage sees the
# failed write, refuses, and keeps the previous output.
full() { # blocks command...
  blocks=$1
  shift
  sh -c 'trap "" XFSZ; ulimit -f "$0"; exec "$@"' "$blocks" "$@"
}
expect_refusal full_disk_simulate 1 "out.sto: write failed: File too large" "$sto" -- \
  full 64 "$B/kip-optimize" simulate --program data/swing.program.ini -o "$sto"
expect_refusal full_disk_smooth 1 "out.sto: write failed: File too large" "$sto" -- \
  full 64 "$B/kip-smooth" data/swing.sto --columns phi -o "$sto"
expect_refusal full_disk_ingest 1 "out.json: write failed: File too large" "$json" -- \
  full 2 "$B/kip-ingest" "$d/sw.full.avi" --strobe-hz $HZ -o "$json"
# OpenCV's video writer reports nothing: kip_vwriter reads the take back.
# The video and its truth commit together: the truth file, small enough
# to be written, must not replace the previous one beside the old video.
printf 'previous truth\n' >"$d/full.truth.sto"
expect_refusal full_disk_synth 1 "out.avi: write failed: the video reads back with [0-9]+ of 62 frames" \
  "$avi" -- full 64 "$B/kip-synth" data/swing.sto --scene data/scene.ini \
  --duration 1 --truth "$d/full.truth.sto" -o "$avi"
if [ "$(cat "$d/full.truth.sto")" = "previous truth" ] &&
  ! ls -a "$d" | grep -q '^\.full\.truth'; then
  pass full_disk_synth_pair
else
  fail full_disk_synth_pair "the truth file was replaced without its video"
fi
