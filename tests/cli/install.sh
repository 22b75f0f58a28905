# make install with the GNU conventions: PREFIX and DESTDIR, the seven
# programs, a man page each (from --help by help2man) that man renders, the
# default inputs in PREFIX/share/kipup that the installed programs find from
# any directory, and make uninstall taking it all away again.
. tests/cli/lib.sh
: "${KIP_BUILD:=build/rel}"
stage=$KIP_TMP/install-root
rm -rf "$stage"
# A make of its own, not a job of the make that runs the suite.
mk() { env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -s --no-print-directory \
  BUILD="$KIP_BUILD" SANITIZE="${KIP_SANITIZE:-}" PREFIX=/opt/kip \
  DESTDIR="$stage" "$@"; }

programs="kip-synth kip-ingest kip-digitize kip-smooth kip-validate
kip-optimize kip-report"

if mk install >"$KIP_TMP/install.log" 2>&1; then
  pass install_runs
else
  fail install_runs "$(tail -3 "$KIP_TMP/install.log")"
fi

missing=""
for p in $programs; do
  [ -x "$stage/opt/kip/bin/$p" ] || missing="$missing bin/$p"
  [ -f "$stage/opt/kip/share/man/man1/$p.1" ] || missing="$missing $p.1"
done
for f in subject.ini limits.ini table1.ini kipup.program.ini kipup.sto; do
  [ -f "$stage/opt/kip/share/kipup/$f" ] || missing="$missing share/kipup/$f"
done
for f in model.md formats.md; do
  [ -f "$stage/opt/kip/share/doc/kipup/$f" ] || missing="$missing doc/$f"
done
if [ -z "$missing" ]; then
  pass install_files
else
  fail install_files "missing:$missing"
fi
# Nothing is written outside DESTDIR/PREFIX.
stray=$(cd "$stage" && find . -type f | grep -v '^\./opt/kip/' | head -3)
if [ -z "$stray" ]; then
  pass install_within_prefix
else
  fail install_within_prefix "$stray"
fi

# Each page renders (man -l) without a groff warning, with its sections and
# the program's own options.
for p in $programs; do
  page=$stage/opt/kip/share/man/man1/$p.1
  MANWIDTH=80 man -l "$page" >"$KIP_TMP/man.txt" 2>"$KIP_TMP/man.err"
  if [ -s "$KIP_TMP/man.err" ]; then
    fail "man_$p" "man -l warns: $(head -1 "$KIP_TMP/man.err")"
  elif ! grep -q "^NAME" "$KIP_TMP/man.txt" ||
    ! grep -q "^SYNOPSIS" "$KIP_TMP/man.txt" ||
    ! grep -q "^SEE ALSO" "$KIP_TMP/man.txt"; then
    fail "man_$p" "no NAME, SYNOPSIS or SEE ALSO section"
  elif ! grep -q "^ *$p - " "$KIP_TMP/man.txt"; then
    fail "man_$p" "NAME does not say what $p does"
  elif ! grep -q -- "--verbose" "$KIP_TMP/man.txt"; then
    fail "man_$p" "the options of --help are not in the page"
  else
    pass "man_$p"
  fi
done
if MANWIDTH=80 man -l "$stage/opt/kip/share/man/man1/kip-optimize.1" |
  grep -q "^COMMAND SIMULATE"; then
  pass man_optimize_subcommands
else
  fail man_optimize_subcommands "no COMMAND SIMULATE section"
fi

# The installed programs, run from a directory with no data/, find their
# default inputs in share/kipup.
empty=$KIP_TMP/install-empty
rm -rf "$empty" && mkdir -p "$empty"
if (cd "$empty" && "$stage/opt/kip/bin/kip-optimize" simulate \
  --program "$stage/opt/kip/share/kipup/swing.program.ini" -o swing.sto \
  2>"$KIP_TMP/sim.err") &&
  grep -q "share/kipup/subject.ini" "$empty/swing.sto"; then
  pass installed_defaults
else
  fail installed_defaults "$(head -1 "$KIP_TMP/sim.err")"
fi

mk uninstall >"$KIP_TMP/uninstall.log" 2>&1
left=$(cd "$stage" && find . -type f | head -3)
if [ -z "$left" ]; then
  pass uninstall
else
  fail uninstall "left: $left"
fi
rm -rf "$stage" "$empty"
