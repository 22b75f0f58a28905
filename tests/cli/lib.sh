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
