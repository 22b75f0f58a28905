# Shared by the CLI tests: pass/fail lines for tests/run.sh.
: "${KIP_BIN:=build/rel/bin}" "${KIP_TMP:=/tmp}"
pass() { echo "PASS $1"; }
fail() { echo "FAIL $1: $2"; }

# expect_refusal NAME EXIT_CODE PATTERN OUTPUT -- COMMAND...
# The command must exit with EXIT_CODE, print exactly one line on stderr
# matching PATTERN (grep -E), and leave OUTPUT as it was before (a file
# holding "previous") with no temporary beside it.
expect_refusal() {
  name=$1 code=$2 pattern=$3 output=$4
  shift 5
  printf 'previous\n' >"$output"
  "$@" 2>"$KIP_TMP/stderr" >/dev/null
  rc=$?
  lines=$(wc -l <"$KIP_TMP/stderr")
  dir=$(dirname "$output")
  base=$(basename "$output")
  if [ "$rc" -ne "$code" ]; then
    fail "$name" "exit $rc, expected $code ($(cat "$KIP_TMP/stderr"))"
  elif [ "$lines" -ne 1 ]; then
    fail "$name" "stderr has $lines lines: $(cat "$KIP_TMP/stderr")"
  elif ! grep -Eq -- "$pattern" "$KIP_TMP/stderr"; then
    fail "$name" "message '$(cat "$KIP_TMP/stderr")' does not match '$pattern'"
  elif [ "$(cat "$output")" != "previous" ]; then
    fail "$name" "output $output was overwritten"
  elif ls -a "$dir" | grep -q "^\.$base\."; then
    fail "$name" "temporary file left in $dir"
  else
    pass "$name"
  fi
}

# phi_errors ANGLES TRUTH: per row of kip-digitize's ANGLES, phi's error
# against kip-synth's TRUTH in degrees ("nan" where not measured) and its
# reason code.
phi_errors() {
  awk -F'\t' '/^endheader/ { h[FILENAME] = FNR + 1; next }
    h[FILENAME] && FNR == h[FILENAME] { for (i = 1; i <= NF; i++) c[FILENAME, $i] = i; next }
    h[FILENAME] && FNR > h[FILENAME] { r = FNR - h[FILENAME]; if (r > rows) rows = r
      if (FILENAME == truth) t[r] = $(c[FILENAME, "phi"])
      else { m[r] = $(c[FILENAME, "phi"]); why[r] = $(c[FILENAME, "phi_reason"]) } }
    END { for (r = 1; r <= rows; r++) if (r in m)
      printf "%s %s\n", m[r] == "nan" || !(r in t) ? "nan" : sprintf("%.6f", (m[r] - t[r]) * 57.29578), why[r] }' \
    truth="$2" "$1" "$2"
}

# garbage_bytes N SEED: N bytes that are no file format, the same on every
# run and machine (an LCG exact in awk's doubles), for corrupt-input tests.
garbage_bytes() {
  LC_ALL=C awk -v n="$1" -v x="$2" 'BEGIN {
    for (i = 0; i < n; i++) {
      x = (x * 69069 + 1) % 4294967296
      printf "%c", int(x / 16777216)
    }
  }'
}

# ---- the report's tests: their inputs by the demo's own rules --------------
# report_make OUT LOG TARGET...: make the targets under OUT with the
# programs as built (never rebuilt here), the demo's rules; its output in
# LOG.  Sets build and old for callers that run make themselves.
report_make() {
  out=$1 log=$2
  shift 2
  unset MAKEFLAGS MFLAGS MAKELEVEL MAKEOVERRIDES
  build=$(cd "$KIP_BIN/.." && pwd)
  old=""
  for p in "$build"/bin/kip-*; do old="$old -o $p"; done
  # shellcheck disable=SC2086
  make -s -C "$KIP_TOP" $old BUILD="$build" OUT="$out" "$@" >"$log" 2>&1
}

# report_standins OUT: stand-ins for the optimizer's solutions (minutes to
# compute): quasi's kip-up iterate, any file of their format, with the stop
# penetrations in its header; and a stop study of three bounds.
report_standins() {
  out=$1
  "$KIP_BIN/kip-optimize" --method quasi -o "$out/q.sto" >/dev/null 2>&1
  for m in sd2 sd3 direct stops200; do
    for s in "" .history .initial .feasible; do
      src=$out/q.best.sto
      [ "$s" = .history ] && src=$out/q.history.sto
      cp "$src" "$out/mintime.$m$s.sto"
    done
  done
  {
    printf 'T_ftlb\ttf_s\ttf_sd_s\tconverged\tstop_torque_max_ftlb\t'
    printf 'shoulder_lo_rad\thip_lo_rad\thip_hi_rad\treplay_terminal_error\n'
    printf '196\t2.05\t0.03\tyes\t196\t0.196\t0.196\t0.196\t1e-4\n'
    printf '300\t1.98\t0.03\tyes\t300\t0.3\t0.3\t0.3\t1e-4\n'
    printf 'none\t1.85\t0.03\tyes\t1245\t0.2\t0.6\t1.245\t1e-4\n'
  } >"$out/stop-study.tsv"
}

# labels FILE PAGE ROLE: the texts kip-report --labels listed for a page
# and role; has NAME FILE PAGE ROLE TEXT: pass when one of them holds TEXT.
labels() { awk -F '\t' -v p="$2" -v r="$3" '$1 == p && $2 == r { print $3 }' "$1"; }
has() {
  if labels "$2" "$3" "$4" | grep -qF -- "$5"; then
    pass "$1"
  else
    fail "$1" "no $4 on page $3 says '$5': $(labels "$2" "$3" "$4" | head -5 | tr '\n' '|')"
  fi
}

# film_take SCENE SEED STEM [OPTION...]: the sample kip-up rendered by
# kip-synth (with the OPTIONs) in SCENE with SEED into STEM.avi (its truth
# STEM.truth.sto) and timed by kip-ingest into STEM.json; their messages
# in STEM.err.
film_take() {
  scene=$1 seed=$2 stem=$3
  shift 3
  "$KIP_BIN/kip-synth" data/kipup.sto --scene "$scene" --seed "$seed" "$@" \
    -o "$stem.avi" 2>"$stem.err" &&
    "$KIP_BIN/kip-ingest" "$stem.avi" --strobe-hz 13.44 -o "$stem.json" \
      2>>"$stem.err"
}

# score_take NAME ANGLES TRUTH RMS_PHI RMS_THETA RMS_PSI MIN_PHI MIN_THETA
# MIN_PSI: pass NAME if no valid angle of ANGLES is a degree off kip-synth's
# TRUTH, each angle's RMS error over its valid frames is within its bound
# (degrees) and each is valid in as many frames at least (take_score,
# tests/take_rows.sh).
score_take() {
  name=$1
  shift
  set -- "$@" $(take_score "$1" "$2")
  if awk -v r1="$3" -v r2="$4" -v r3="$5" -v m1="$6" -v m2="$7" -v m3="$8" \
    -v a="$9" -v b="${10}" -v c="${11}" -v n1="${12}" -v n2="${13}" \
    -v n3="${14}" -v bad="${15}" 'BEGIN { exit !(bad == 0 && a <= r1 &&
      b <= r2 && c <= r3 && n1 >= m1 && n2 >= m2 && n3 >= m3) }'; then
    pass "$name"
  else
    fail "$name" "rms $9 ${10} ${11} deg, valid ${12} ${13} ${14}, ${15} valid angles a degree off"
  fi
}
