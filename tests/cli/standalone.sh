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
# Every repository path the docs and the sources' comments name is there
# (the optimizer's files moved into sub-folders once, and the docs kept the
# old paths): a reader who follows one finds the file.  Upper-case names
# are placeholders (tests/scenes/NAME.ini).
missing=$(cd "$top" && find README.md docs lib synth ingest digitize smooth \
  validate optimize report tests -type f \( -name '*.md' -o -name '*.[ch]' \
  -o -name '*.cpp' \) 2>/dev/null |
  xargs grep -ohE '\b(optimize|lib|synth|digitize|smooth|validate|report|ingest|tests|data|scripts|docs)/[A-Za-z0-9_./-]+\.(c|h|sh|cpp|ini|sto|md|json|tsv)\b' |
  sort -u | grep -v '/[A-Z]*\.[a-z]*$' | while read -r f; do
    [ -e "$f" ] || printf '%s ' "$f"
  done)
if [ -n "$missing" ]; then
  fail standalone_paths_exist "named but not in the repository: $missing"
else
  pass standalone_paths_exist
fi
