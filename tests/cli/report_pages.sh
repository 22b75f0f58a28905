# The optimizer's pages of the report, as a reader
# at 70-300 dpi would check them, from kip-report --labels (every text
# drawn, one per line: PAGE ROLE TEXT): Figures 15 and 16 are separate
# pages naming their formulation; Figure 17 draws the joint stops of the
# limits file (read, not hard-coded: another limits file moves them);
# captions carry numbers of at most 4 significant figures and say what to
# see, the files and commands going to the appendix; the stick figures
# have a key for their segment colours and stop marks; every method is
# named on the convergence page; Figure 10 has its states, adjoint and
# iterations.  Inputs as in report_labels.sh, not the demo's out/.
. tests/cli/lib.sh
d=$KIP_TMP/report_pages
rm -rf "$d"
mkdir -p "$d"
B=$KIP_BIN
out=$d/out

if ! report_make "$out" "$d/make.log" \
  "$out/kipup.film.validate.sto" "$out/kipup.film.torques.sto" \
  "$out/kipup.overlay.png" "$out/swing.film.validate.sto" \
  "$out/swing.validate.sto" "$out/kipup.validate.sto" \
  "$out/kipup.restarts.validate.sto" "$out/quasi.example.2.25.sto" \
  "$out/quasi.example.2.05.sto" "$out/quasi.example.2.005.sto" \
  "$out/sd2.example.sto"; then
  fail report_pages_inputs "$(tail -3 "$d/make.log")"
  exit 0
fi
# Stand-ins for the minimum-time solutions: quasi's kip-up iterate (any
# file of their format, with the stop penetrations in its header).
report_standins "$out"

L=$d/labels.txt
(cd "$KIP_TOP" && "$B/kip-report" --dir "$out" --labels "$L" \
  -o "$d/report.pdf") 2>"$d/err"
rc=$?
if [ $rc -ne 0 ] || [ ! -s "$L" ]; then
  fail report_pages_written "exit $rc: $(cat "$d/err")"
  exit 0
fi
pass report_pages_written

hasnt() { # name file page role text
  if labels "$2" "$3" "$4" | grep -qF -- "$5"; then
    fail "$1" "a $4 on page $3 says '$5'"
  else
    pass "$1"
  fi
}

# Figures 15 and 16: two pages, each its own formulation; 15 has sd2 only.
has report_pages_fig15_title "$L" fig15 text "Figure 15: minimum time by Formulation 2"
has report_pages_fig16_title "$L" fig16 text "Figure 16: minimum time by Formulation 3"
has report_pages_fig15_sd2 "$L" fig15 legend "sd2, Formulation 2"
hasnt report_pages_fig15_no_sd3 "$L" fig15 legend "sd3"
has report_pages_fig16_sd3 "$L" fig16 legend "sd3, Formulation 3"
has report_pages_fig16_sd2_beneath "$L" fig16 legend "beneath: sd2"
has report_pages_beyond "$L" beyond legend "stops200, t_f = "

# Figure 17: the stop lines, in degrees, from the limits file itself.
deg() { awk -v k="$1" -F '=' '$1 ~ "^"k" *$" { printf "%.3g", $2 * 45 / atan2(1, 1) }' "$2"; }
lim=$KIP_TOP/data/limits.ini
th=$(deg theta_lo "$lim") plo=$(deg psi_lo "$lim") phi_=$(deg psi_hi "$lim")
has report_pages_fig17_theta_stop "$L" fig17 legend "stop: theta >= $th deg"
has report_pages_fig17_psi_lo_stop "$L" fig17 legend "stop: psi >= $plo deg"
has report_pages_fig17_psi_hi_stop "$L" fig17 legend "stop: psi <= $phi_ deg"
# each solution's deepest penetration, from its header
pen=$(sed -n 's/^stop_penetration_rad=shoulder_lo \([0-9.]*\).*/\1/p' \
  "$out/mintime.sd2.sto" | awk '{ printf "%.3g", $1 * 45 / atan2(1, 1) }')
has report_pages_fig17_penetration "$L" fig17 text "sd2 (t_f"
has report_pages_fig17_penetration_value "$L" fig17 text "shoulder $pen deg"
# another limits file moves the stop: it is read, not hard-coded
sed 's/^theta_lo *=.*/theta_lo = 0.7/' "$lim" >"$d/limits.ini"
(cd "$KIP_TOP" && "$B/kip-report" --dir "$out" --limits "$d/limits.ini" \
  --labels "$d/labels2.txt" -o "$d/report2.pdf") 2>"$d/err"
th2=$(deg theta_lo "$d/limits.ini")
if [ "$th2" = "$th" ]; then
  fail report_pages_fig17_reads_limits "the test's limits did not change"
else
  has report_pages_fig17_reads_limits "$d/labels2.txt" fig17 legend \
    "stop: theta >= $th2 deg"
fi

# Stick figures: a key for the segments and the stop marks.
for t in arms "torso, head" legs "joint past its stop"; do
  has "report_pages_sticks_key_$(echo "$t" | tr -c 'a-z\n' '_')" "$L" sticks text "$t"
done

# The red joints: Table 1's initial theta (0.305 rad) lies past the
# shoulder's stop at 0.5 rad, so the page has red joints; with every stop
# removed from the limits file only the key's red dot is left.  reds PDF
# PAGE: its red pixels at 72 dpi.
reds() {
  pdftoppm -r 72 -f "$2" -l "$2" "$1" | od -An -v -tu1 | awk '
    { for (i = 1; i <= NF; i++) v[n++] = $i }
    END { nl = 0; for (i = 0; i < n && nl < 3; i++) # "P6", "W H", "255"
            if (v[i] == 10) nl++
          c = 0; for (j = i; j + 2 < n; j += 3)
            c += v[j] > 180 && v[j + 1] < 60 && v[j + 2] < 60; print c }'
}
page=$(labels "$L" sticks text | sed -n 's/^kipup report, page //p')
sed 's/^\(theta_lo\|psi_lo\|psi_hi\) *=.*/\1 = none/' "$lim" >"$d/nostops.ini"
(cd "$KIP_TOP" && "$B/kip-report" --dir "$out" --limits "$d/nostops.ini" \
  -o "$d/nostops.pdf") 2>"$d/err"
r1=$(reds "$d/report.pdf" "$page") r0=$(reds "$d/nostops.pdf" "$page")
if [ -n "$page" ] && [ "${r1:-0}" -gt $((${r0:-0} + 20)) ]; then
  pass "report_pages_sticks_red_joints: $r1 red pixels, $r0 (the key) without stops"
else
  fail report_pages_sticks_red_joints "page '$page': $r1 red pixels with the stops, $r0 without"
fi

# Convergence: every method named; Figure 10's panels.
for m in sd2 sd3 direct stops200; do
  has "report_pages_convergence_$m" "$L" convergence legend "$m"
done
has report_pages_fig10_states "$L" fig10 title "States"
has report_pages_fig10_adjoint "$L" fig10 title "Adjoint lambda2"
has report_pages_fig10_iterations "$L" fig10 title "Iterations"
has report_pages_fig10_guess "$L" fig10 legend "starting guess"
# The guess kip-optimize writes beside the run (FILE.initial.sto) is the
# one its header describes, "x1 linear, x2 = 0", at the 26 nodes of its 25
# intervals (t = 0.09 k; the rows between them are the writer's Hermite
# interpolation): x1 = t / t_f, x2 = 0.
g=$out/quasi.example.2.25.initial.sto
if grep -q '^initial_guess=deliberately poor: x1 linear, x2 = 0' \
  "$out/quasi.example.2.25.sto" &&
  awk -F '\t' 'f && NF > 2 { k = $1 / 0.09; if (k - int(k + 0.5) > 1e-6 ||
      int(k + 0.5) - k > 1e-6) next; n++; e = $2 - $1 / 2.25;
      if (e < 0) e = -e; if (e > 1e-9 || $3 != 0) bad++ }
    /^time\t/ { f = 1 } END { exit !(n == 26 && !bad) }' "$g"; then
  pass report_pages_fig10_guess_file
else
  fail report_pages_fig10_guess_file "$g is not x1 = t / 2.25, x2 = 0"
fi

# Captions: at most 4 significant figures in any number, and no file or
# command: those are on the appendix page.
# toolong: the numbers of stdin with more than 4 significant figures.
toolong() {
  grep -oE '(^|[^A-Za-z0-9_.])[0-9]+(\.[0-9]+)?' |
    sed 's/^[^0-9]*//; s/\.//; s/^0*//' | awk 'length($0) > 4'
}
if [ -n "$(echo 'terminal error 2.08696e-06 rad' | toolong)" ] &&
  [ -z "$(echo 'terminal error 2.09e-06 rad, t_f 2.047 s' | toolong)" ]; then
  pass report_pages_sigfig_checker
else
  fail report_pages_sigfig_checker "the checker misjudges its own examples"
fi
pages="fig08 fig10 fig12 fig13 fig14 fig15 fig16 fig17 fig18 stops beyond"
pages="$pages sticks convergence"
bad="" cmds=""
for p in $pages; do
  long=$(labels "$L" "$p" text | toolong | head -3 | tr '\n' ' ')
  [ -n "$long" ] && bad="$bad $p:$long"
  labels "$L" "$p" text | grep -qE 'made by:|Inputs?: ' && cmds="$cmds $p"
done
long=$(labels "$L" errors text | grep '^Table of errors per stage:' | toolong)
[ -n "$long" ] && bad="$bad errors:$long"
if [ -z "$bad" ]; then pass report_pages_sigfigs; else fail report_pages_sigfigs "$bad"; fi
if [ -z "$cmds" ]; then
  pass report_pages_no_commands_in_captions
else
  fail report_pages_no_commands_in_captions "$cmds"
fi
has report_pages_appendix_sd3 "$L" appendix text "mintime.sd3.sto (made by:"
has report_pages_appendix_limits "$L" appendix text "limits.ini (the joint stops)"
