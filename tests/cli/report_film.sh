# The model against the digitized film in the report:
# Figures 6 and 7 plot the phi digitized from the swing's and the kip-up's
# takes (the legend's words are provenance.c's), state kip-validate's
# verdict (the difference panel's title, the caption), label each segment
# by its restart time; Figure 5 has the rate and acceleration panels, and
# the percentages its caption prints (the smoothed rates' and
# accelerations' RMS error over the RMS true ones) equal the same computed
# here, by awk, from the smoothed series, the truth file and the source
# motion.  With --take-only a take without the swing leaves Figure 6 out
# and still draws Figure 7; a take without a truth file (film) has no true
# rates.  The inputs are made by the demo's own rules (seconds); the
# optimizer's figures are left out (--take-only).
. tests/cli/lib.sh
d=$KIP_TMP/report_film
rm -rf "$d"
mkdir -p "$d"
B=$KIP_BIN
out=$d/out
if ! report_make "$out" "$d/make.log" \
  "$out/kipup.film.validate.sto" "$out/kipup.overlay.png" \
  "$out/swing.film.validate.sto" "$out/swing.validate.sto" \
  "$out/kipup.validate.sto" "$out/kipup.restarts.validate.sto" \
 ; then
  fail report_film_inputs "$(tail -3 "$d/make.log")"
  exit 0
fi

report() { # labels-file extra-arguments...
  l=$1
  shift
  (cd "$KIP_TOP" && "$B/kip-report" --take-only --dir "$out" --labels "$l" \
    -o "$d/report.pdf" "$@") 2>"$d/err"
}
if ! report "$d/labels.txt"; then
  fail report_film_runs "$(cat "$d/err")"
  exit 0
fi
pass report_film_runs

# labels FILE PAGE ROLE: the texts of that role on that page.
# meta FILE KEY: a header value of a .sto file.
meta() { sed -n "/^endheader/q; s/^$2=//p" "$1"; }
L=$d/labels.txt

# Figures 6 and 7 plot the digitized takes, not the simulations.
has report_film_fig06_film "$L" fig06 legend \
  "1  phi digitized from the synthetic take"
has report_film_fig07_film "$L" fig07 legend \
  "1  phi digitized from the synthetic take"
has report_film_fig07_sd "$L" fig07 legend "+-1 sd"
has report_film_fig07_diff_sd "$L" fig07 legend "+-2 sd of the difference"
has report_film_fig07_sim "$L" fig07 title \
  "computed - simulated kip-up (the synthetic take's source)"

# The verdict: the title says agrees or not as the file's verdict= does,
# and the caption carries the whole verdict.
for f in fig06:swing.film.validate.sto fig07:kipup.film.validate.sto; do
  page=${f%%:*} file=$out/${f#*:}
  v=$(meta "$file" verdict)
  case "$v" in
  "the model agrees"*) want="Verdict: the model agrees" ;;
  "the model does not agree"*) want="Verdict: the model does not agree" ;;
  *) want="Verdict: not judged" ;;
  esac
  has "report_film_${page}_verdict_title" "$L" "$page" title "$want"
  has "report_film_${page}_verdict_caption" "$L" "$page" text "$v"
done

# Segment k + 1 is labelled by its restart time, the header's segK start
# (%.4g), and the first starts at t = 0 s: no "restart 1" at t = 0.
V=$out/kipup.film.validate.sto
has report_film_fig07_seg1 "$L" fig07 legend "2  computed from t = 0 s"
for k in 2 3 4; do
  t=$(meta "$V" "seg$k" | sed 's/^start=\([^ ]*\).*/\1/' |
    awk '{ printf "%.4g", $1 }')
  has "report_film_fig07_restart$k" "$L" fig07 legend \
    "$((k + 1))  restarted at $t s"
done

# Figure 5: the rate and acceleration panels, the true ones beside them.
has report_film_fig05_rates "$L" fig05 title "Rates"
has report_film_fig05_accel "$L" fig05 title "Accelerations"
has report_film_fig05_accel_units "$L" fig05 ylabel "deg/s^2"
has report_film_fig05_true "$L" fig05 legend "true (the take's source)"

# The percentages: RMS(smoothed - true) / RMS(true) over the frames, the
# true value the source motion's at the truth's mid-exposure time of each
# frame, linear between the motion's rows.  Printed to 3 significant
# figures: they must agree within 0.6 %.
T=$KIP_TOP/data/kipup.take.truth.sto
M=$KIP_TOP/$(meta "$T" source)
S=$out/kipup.smoothed.sto
pct() { # column
  awk -F '\t' -v col="$1" '
    FNR == 1 { file++; body = 0 }
    body == 1 { for (j = 1; j <= NF; j++) c[file, $j] = j; body = 2; next }
    body == 2 && file == 1 { n1++; mt[n1] = $1; mv[n1] = $c[1, col] }
    body == 2 && file == 2 { tt[$c[2, "frame"]] = $1 }
    body == 2 && file == 3 { sv[FNR - hdr3 - 2] = $c[3, col] }
    /^endheader/ { body = 1; if (file == 3) hdr3 = FNR }
    END {
      for (f in tt) {
        if (!(f in sv) || sv[f] == "nan") continue
        t = tt[f]; i = 1
        while (i < n1 && mt[i + 1] < t) i++
        if (t < mt[1] || t > mt[n1]) continue
        tv = mv[i] + (t - mt[i]) / (mt[i + 1] - mt[i]) * (mv[i + 1] - mv[i])
        e2 += (sv[f] - tv) ^ 2; t2 += tv ^ 2
      }
      printf "%.6g\n", 100 * sqrt(e2 / t2)
    }' "$M" "$T" "$S"
}
cap=$(labels "$L" fig05 text | grep "Figure 5 analog")
printed=$(printf '%s\n' "$cap" | sed 's/.*Here, over the [0-9]* frames, //' |
  grep -o '[0-9.]* %' | head -4 | tr -d ' %' | tr '\n' ' ')
# shellcheck disable=SC2086
set -- $printed
if [ $# -ne 4 ]; then
  fail report_film_fig05_percentages "no four percentages in: $cap"
else
  bad=""
  for c in theta_dot psi_dot theta_ddot psi_ddot; do
    want=$(pct "$c")
    if ! awk -v a="$1" -v b="$want" 'BEGIN { exit !(b > 0 && (a - b) / b < 0.006 && (b - a) / b < 0.006) }'; then
      bad="$bad $c: printed $1, computed $want;"
    fi
    shift
  done
  if [ -z "$bad" ]; then
    pass "report_film_fig05_percentages: $printed"
  else
    fail report_film_fig05_percentages "$bad"
  fi
fi

# Without the swing's take (a take of one's own), Figure 6 is left out and
# named on the notes page; without the simulations' validations Figure 7
# is still drawn, from the take alone.
mv "$out/swing.film.validate.sto" "$out/swing.film.validate.keep"
mv "$out/kipup.restarts.validate.sto" "$out/kipup.restarts.keep"
if ! report "$d/labels2.txt"; then
  fail report_film_take_only "$(cat "$d/err")"
else
  L2=$d/labels2.txt
  if labels "$L2" fig06 legend | grep -q .; then
    fail report_film_take_only_fig06 "Figure 6 drawn without the swing's take"
  else
    has report_film_take_only_fig06 "$L2" notes text \
      "Figure 6 needs $out/swing.film.validate.sto"
  fi
  has report_film_take_only_fig07 "$L2" fig07 legend \
    "1  phi digitized from the synthetic take"
  if labels "$L2" fig07 title | grep -q "computed - simulated"; then
    fail report_film_take_only_fig07_sim "a simulation panel without its file"
  else
    pass report_film_take_only_fig07_sim
  fi
fi
mv "$out/swing.film.validate.keep" "$out/swing.film.validate.sto"
mv "$out/kipup.restarts.keep" "$out/kipup.restarts.validate.sto"

# The same take without its truth file is film: no true rates.
mkdir -p "$d/film"
cp "$KIP_TOP/data/kipup.take.avi" "$d/film/kip.avi"
sed "s|\"video\": *\"[^\"]*\"|\"video\": \"$d/film/kip.avi\"|" \
  "$out/kipup.take.json" >"$d/film/take.json"
if ! report "$d/labels3.txt" --take "$d/film/take.json"; then
  fail report_film_film "$(cat "$d/err")"
else
  L3=$d/labels3.txt
  has report_film_film_fig07 "$L3" fig07 legend "1  phi digitized film"
  has report_film_film_fig05 "$L3" fig05 text "no true rates to compare"
  if labels "$L3" fig05 legend | grep -q "true"; then
    fail report_film_film_no_truth "true rates drawn for film"
  else
    pass report_film_film_no_truth
  fi
fi
