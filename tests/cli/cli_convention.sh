# One command-line convention for every program and subcommand (lib/kip_cli):
# an unknown option, a missing value and a value that is not a number are
# refused with exit 2 and one line on stderr, "PROG: ...", naming the
# program (never the path it was run by); --help and --version answer on
# stdout with exit 0.
. tests/cli/lib.sh

# usage_error NAME PATTERN COMMAND...: exit 2, nothing on stdout, exactly one
# line on stderr matching PATTERN (grep -E, whole line).
usage_error() {
  name=$1 pattern=$2
  shift 2
  "$@" >"$KIP_TMP/stdout" 2>"$KIP_TMP/stderr"
  rc=$?
  if [ $rc -ne 2 ]; then
    fail "$name" "exit $rc, expected 2 ($(cat "$KIP_TMP/stderr"))"
  elif [ -s "$KIP_TMP/stdout" ]; then
    fail "$name" "wrote to stdout: $(head -1 "$KIP_TMP/stdout")"
  elif [ "$(wc -l <"$KIP_TMP/stderr")" -ne 1 ]; then
    fail "$name" "stderr is not one line: $(cat "$KIP_TMP/stderr")"
  elif ! grep -Eqx -- "$pattern" "$KIP_TMP/stderr"; then
    fail "$name" "'$(cat "$KIP_TMP/stderr")' is not '$pattern'"
  else
    pass "$name"
  fi
}

# answers NAME PATTERN COMMAND...: exit 0, nothing on stderr, the first line
# of stdout matching PATTERN.
answers() {
  name=$1 pattern=$2
  shift 2
  "$@" >"$KIP_TMP/stdout" 2>"$KIP_TMP/stderr"
  rc=$?
  if [ $rc -ne 0 ]; then
    fail "$name" "exit $rc ($(cat "$KIP_TMP/stderr"))"
  elif [ -s "$KIP_TMP/stderr" ]; then
    fail "$name" "wrote to stderr: $(head -1 "$KIP_TMP/stderr")"
  elif ! head -1 "$KIP_TMP/stdout" | grep -Eqx -- "$pattern"; then
    fail "$name" "first line '$(head -1 "$KIP_TMP/stdout")' is not '$pattern'"
  else
    pass "$name"
  fi
}

# Regex-quoted program names ("kip-optimize simulate").
q() { printf '%s' "$1" | sed 's/[.[\*^$()+?{|]/\\&/g'; }

# convention PROG SUBCOMMAND VALUE_OPTION NUMBER_OPTION
# SUBCOMMAND may be empty; NUMBER_OPTION empty when the command has none.
convention() {
  prog=$1 sub=$2 valopt=$3 numopt=$4
  cmd=$prog${sub:+ $sub}
  tag=$(printf '%s' "$cmd" | tr ' -' '__')
  run="$KIP_BIN/$prog${sub:+ $sub}"
  # shellcheck disable=SC2086
  usage_error "${tag}_unknown_option" \
    "$(q "$cmd"): unknown option '--bogus' \(try '$(q "$cmd") --help'\)" \
    $run --bogus
  # A short one, after a known option.
  # shellcheck disable=SC2086
  usage_error "${tag}_unknown_short_option" \
    "$(q "$cmd"): unknown option '-Q' \(try '$(q "$cmd") --help'\)" \
    $run -v -Q
  # shellcheck disable=SC2086
  usage_error "${tag}_needs_value" "$(q "$cmd"): $valopt needs a value" \
    $run $valopt
  if [ -n "$numopt" ]; then
    # shellcheck disable=SC2086
    usage_error "${tag}_not_a_number" \
      "$(q "$cmd"): $numopt 'abc': not a number" $run $numopt abc
    # shellcheck disable=SC2086
    usage_error "${tag}_not_a_number_eq" \
      "$(q "$cmd"): $numopt '1x': not a number" $run "$numopt=1x"
  fi
  # shellcheck disable=SC2086
  usage_error "${tag}_flag_with_value" \
    "$(q "$cmd"): --verbose takes no value" $run --verbose=yes
  # shellcheck disable=SC2086
  answers "${tag}_help" "Usage: .*" $run --help
  # shellcheck disable=SC2086
  answers "${tag}_version" "$prog \(kipup\) [0-9.]+" $run --version
}

convention kip-synth "" --scene --frame-rate
convention kip-ingest "" --strobe-roi --strobe-hz
convention kip-ingest subject --out ""
convention kip-digitize "" --overlay --every
convention kip-digitize calibrate --rods --tophat
convention kip-smooth "" --columns --cutoff
convention kip-validate "" --model --rtol
convention kip-optimize "" --method --tf
convention kip-optimize simulate --program ""
convention kip-optimize search --bc --stop-penalty
convention kip-report "" --dir --png-dpi

# A whole number out of range, and a word not among the choices.
usage_error threads_range \
  "kip-optimize: --threads '0': want a whole number 1-64" \
  "$KIP_BIN/kip-optimize" --method direct --threads 0
usage_error method_choice \
  "kip-smooth: --method 'loess': one of spline, butterworth, savgol" \
  "$KIP_BIN/kip-smooth" x.sto --method loess -o y.sto
# "--" ends the options: what follows is an operand, even with a dash.
usage_error double_dash_operand \
  "kip-validate: unexpected argument '--x' \(try 'kip-validate --help'\)" \
  "$KIP_BIN/kip-validate" a.sto -- --x
