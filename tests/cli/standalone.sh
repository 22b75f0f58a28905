# The repository stands on its own: no source, test, doc or build file
# points outside it (to the reference directory beside the working copy
# it was written in, or to that directory's MODEL.md and PIPELINE.md,
# whose content is docs/model.md and docs/formats.md here), and no comment
# cites a tracker's "issue N" that a reader of the code does not have.
# Each check names the first offending line.
. tests/cli/lib.sh
top=${KIP_TOP:-.}
sources() {
  (cd "$top" && find Makefile README.md .ci scripts docs data lib synth ingest \
    digitize smooth validate optimize report tests \
    -type f \( -name '*.[ch]' -o -name '*.cpp' -o -name '*.sh' -o \
    -name '*.md' -o -name '*.ini' -o -name 'Makefile' -o -name run \) \
    ! -path tests/cli/standalone.sh 2>/dev/null)
}
# no_match NAME REGEX WHAT: no source file has a line matching REGEX.
no_match() {
  hit=$(cd "$top" && sources | xargs grep -n -E -- "$2" 2>/dev/null | head -1)
  if [ -n "$hit" ]; then
    fail "$1" "$3: $hit"
  else
    pass "$1"
  fi
}
n=$(sources | wc -l)
if [ "$n" -lt 100 ]; then
  fail standalone_sources "found only $n source files under $top"
else
  pass standalone_sources
fi
no_match standalone_no_outside_path '\.\./shared|/work/' \
  "a path outside the repository"
no_match standalone_no_reference_docs '(MODEL|PIPELINE)\.md' \
  "a reference document not in the repository (docs/model.md, docs/formats.md)"
no_match standalone_no_issue_numbers '[Ii]ssue #?[0-9]+' \
  "a tracker's issue number instead of the fact it stood for"
