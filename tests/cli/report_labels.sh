# The report says what is real: the sample take is
# synthetic (kip-synth rendered it from a simulated kip-up, and its truth
# file lies beside it), so the title page says "synthetic", no label,
# legend or caption calls its data "measured", the simulation is labelled
# "simulated" and the digitized angles "digitized from the synthetic take";
# Figure 18 draws the deformation recovered from the take beside the
# injected one.  A take without a truth file is film, and its report says
# so.  kip-report --labels lists every text it draws, one per line
# (PAGE ROLE TEXT); the title page is checked in the PDF too (pdftotext).
. tests/cli/lib.sh
d=$KIP_TMP/report_labels
rm -rf "$d"
mkdir -p "$d"
B=$KIP_BIN
out=$d/out
build=$(cd "$KIP_BIN/.." && pwd)

# The demo's inputs to the report, but for the minimum-time runs (minutes):
# the film and the validations by the demo's own rules, stand-ins for the
# optimizer's solutions (any file of their format draws the figures).
if ! report_make "$out" "$d/make.log" \
  "$out/kipup.film.validate.sto" "$out/kipup.film.torques.sto" \
  "$out/kipup.overlay.png" "$out/swing.film.validate.sto" \
  "$out/swing.validate.sto" "$out/kipup.validate.sto" \
  "$out/kipup.restarts.validate.sto" "$out/quasi.example.2.25.sto" \
  "$out/quasi.example.2.05.sto" "$out/quasi.example.2.005.sto" \
  "$out/sd2.example.sto"; then
  fail report_labels_inputs "$(tail -3 "$d/make.log")"
  exit 0
fi
report_standins "$out"

(cd "$KIP_TOP" && "$B/kip-report" --dir "$out" --labels "$d/labels.txt" \
  -o "$d/report.pdf") 2>"$d/err"
rc=$?
if [ $rc -ne 0 ] || [ ! -s "$d/labels.txt" ]; then
  fail report_labels_written "exit $rc: $(cat "$d/err")"
  exit 0
fi
pass report_labels_written

# The layout: no legend over data and no two texts over
# each other on any page (kip-report --check-layout, kip_plot's record).
(cd "$KIP_TOP" && "$B/kip-report" --dir "$out" --check-layout \
  -o "$d/check.pdf") 2>"$d/check.err"
rc=$?
if [ $rc -eq 0 ] && ! grep -q 'layout: ' "$d/check.err"; then
  pass report_layout_check
elif [ $rc -eq 0 ]; then
  pass "report_layout_check (notes: $(grep -c 'layout note' "$d/check.err") panels with data on the frame)"
else
  fail report_layout_check "exit $rc: $(grep -v 'layout note' "$d/check.err" | head -5)"
fi
# (tests/test_plot_layout.c shows the checker finds faults planted in a
# layout.)

# labels FILE PAGE ROLE: the texts of that role on that page.

L=$d/labels.txt
has report_labels_title_synthetic "$L" title text "The data are synthetic"
if pdftotext -f 1 -l 1 "$d/report.pdf" - 2>/dev/null | grep -q synthetic; then
  pass report_labels_title_pdf
else
  fail report_labels_title_pdf "the PDF's title page has no 'synthetic'"
fi
measured=$(grep -i measured "$L" | head -3)
if [ -z "$measured" ]; then
  pass report_labels_no_measured
else
  fail report_labels_no_measured "$measured"
fi
has report_labels_overlay "$L" overlay text "four frames of the synthetic take"
has report_labels_fig05 "$L" fig05 legend "digitized from the synthetic take"
has report_labels_fig06 "$L" fig06 title "computed - simulated swing"
has report_labels_fig07 "$L" fig07 title \
  "computed - simulated kip-up (the synthetic take's source)"
has report_labels_fig17 "$L" fig17 legend \
  "simulated kip-up (the synthetic take's source)"
has report_labels_sticks "$L" sticks text \
  "Sample kip-up: the simulated kip-up (the synthetic take's source)"
has report_labels_fig18_title "$L" fig18 text \
  "Figure 18: the torso deformation recovered beside the one injected"
has report_labels_fig18_recovered "$L" fig18 legend "theta recovered: digitized"
has report_labels_fig18_injected "$L" fig18 legend "injected (the take's truth)"

# The same take without its truth file is film: a copy of the video alone,
# its manifest pointing at it.
mkdir -p "$d/film"
cp "$KIP_TOP/data/kipup.take.avi" "$d/film/kip.avi"
sed "s|\"video\": *\"[^\"]*\"|\"video\": \"$d/film/kip.avi\"|" \
  "$out/kipup.take.json" >"$d/film/take.json"
(cd "$KIP_TOP" && "$B/kip-report" --dir "$out" --take "$d/film/take.json" \
  --labels "$d/film/labels.txt" -o "$d/film/report.pdf") 2>"$d/err"
rc=$?
F=$d/film/labels.txt
if [ $rc -ne 0 ]; then
  fail report_labels_film "exit $rc: $(cat "$d/err")"
else
  has report_labels_film_title "$F" title text "is film: no truth file came"
  has report_labels_film_overlay "$F" overlay text "four frames of the film"
  has report_labels_film_fig05 "$F" fig05 legend "digitized film"
  has report_labels_film_fig07 "$F" fig07 legend "1  phi digitized film"
  has report_labels_film_fig07_sim "$F" fig07 title "computed - simulated kip-up"
  if labels "$F" title text | grep -q "The data are synthetic" ||
    grep -q "synthetic take's source" "$F"; then
    fail report_labels_film_not_synthetic "a film's report calls it synthetic"
  else
    pass report_labels_film_not_synthetic
  fi
fi

# PNGs of the figures, not the pages: each PNG is
# cropped to the boxes its title and figure draw, with an 8 pt margin; the
# PDF is not changed by it (the same bytes with and without --png-dir).
# At 144 dpi a page is 1224 x 1584 px and the margin 16 px: every PNG must
# be smaller than the page both ways, ink must come within 24 px of each of
# its four edges (the crop is tight) and none lie in the outer 10 px (the
# figure is whole).  tests/png_edges prints W H and each edge's distance
# to the nearest non-white pixel.
E=${KIP_TESTBIN:-$build/tests}/png_edges
if [ ! -x "$E" ]; then
  fail report_png_crop "no $E (make $build/tests/png_edges)"
  exit 0
fi
(cd "$KIP_TOP" && SOURCE_DATE_EPOCH=1767225600 "$B/kip-report" --dir "$out" \
  --png-dir "$d/png" -o "$d/png.pdf" &&
  SOURCE_DATE_EPOCH=1767225600 "$B/kip-report" --dir "$out" \
    -o "$d/nopng.pdf") 2>"$d/err"
if [ $? -ne 0 ]; then
  fail report_png_crop "$(cat "$d/err")"
  exit 0
fi
if cmp -s "$d/png.pdf" "$d/nopng.pdf"; then
  pass report_png_pdf_unchanged
else
  fail report_png_pdf_unchanged "the PDF differs with --png-dir"
fi
bad="" n=0
for f in "$d"/png/*.png; do
  n=$((n + 1))
  # shellcheck disable=SC2046
  set -- $("$E" "$f")
  if [ $# -ne 6 ] || [ "$1" -ge 1224 ] || [ "$2" -ge 1584 ]; then
    bad="$bad $(basename "$f"):size=$1x$2"
  else
    for e in "$3" "$4" "$5" "$6"; do
      if [ "$e" -gt 24 ] || [ "$e" -lt 10 ]; then
        bad="$bad $(basename "$f"):edges=$3,$4,$5,$6"
        break
      fi
    done
  fi
done
if [ "$n" -lt 10 ]; then
  fail report_png_crop "only $n PNGs in $d/png"
elif [ -n "$bad" ]; then
  fail report_png_crop "$bad"
else
  pass "report_png_crop: $n PNGs, e.g. fig05 $("$E" "$d/png/fig05.png" | cut -d' ' -f1-2) px"
fi
