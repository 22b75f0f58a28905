# The biomechanics pages of kip-report (report/figures_body.c): the joint
# torques, joint power and mechanical energy, the centre of mass's path,
# the chronophotograph, the model diagram and Table 1 beside each method's
# final state.  A 1.2 s synthetic take is reduced by make reduce, then
# reported with --take-only twice: with stand-ins for the optimizer's
# solutions (quasilinearization's kip-up iterate, quick) and without them
# (the take alone).  kip-report --labels lists every text drawn.
. tests/cli/lib.sh
d=$KIP_TMP/report_body
rm -rf "$d"
mkdir -p "$d/film"
B=$KIP_BIN
(cd "$KIP_TOP" && "$B/kip-synth" data/kipup.sto --scene data/scene.ini \
  --duration 1.2 -o "$d/film/kip03.avi") >"$d/synth.log" 2>&1 ||
  { fail report_body_synth "$(tail -2 "$d/synth.log")" && exit 0; }
if ! report_make "$d/out" "$d/make.log" reduce \
  TAKE="$d/film/kip03.avi" STROBE_HZ=13.44; then
  fail report_body_reduce "$(tail -3 "$d/make.log")"
  exit 0
fi
t=$d/out/kip03
report() { # labels pdf
  (cd "$KIP_TOP" && "$B/kip-report" --take-only --dir "$t" \
    --take "$t/take.json" --angles "$t/angles.sto" \
    --overlay-png "$t/overlay.png" --smoothed "$t/smoothed.sto" \
    --film-validate "$t/validate.sto" --torques "$t/torques.sto" \
    --labels "$1" -o "$2") 2>"$d/err"
}

# The take alone: the take's pages, titled so, and Table 1's page left out.
if ! report "$d/alone.txt" "$d/alone.pdf"; then
  fail report_body_alone "exit $?: $(cat "$d/err")"
  exit 0
fi
A=$d/alone.txt
has report_body_alone_torques "$A" torques text "Joint torques of the take, with"
has report_body_alone_legend "$A" torques legend \
  "kip-up digitized from the synthetic take"
has report_body_alone_power "$A" power text "Joint power and mechanical energy of the take"
has report_body_alone_chrono "$A" chrono text "Chronophotograph of the take"
has report_body_alone_model "$A" model text "The three-link model"
has report_body_alone_com "$A" com legend "kip-up digitized from the synthetic take"
if grep -q '^table1	' "$A" || ! labels "$A" notes text | grep -q '(table1)'; then
  fail report_body_alone_table1 "Table 1's page was made, or not named on the notes page"
elif grep -P '^(torques|power|com|chrono)\t' "$A" | grep -q 'minimum-time'; then
  fail report_body_alone_table1 "the take-only pages show an optimum"
else
  pass report_body_alone_table1
fi

# The summary sets the thesis's numbers (data/thesis.numbers.ini) beside
# ours; the take alone has no optimum to give a minimum time.
has report_body_alone_summary "$A" summary text "62.1 frames/s (and 32)"
if labels "$A" summary text | grep -q "^not part of this reduction (no .*mintime.sd2.sto)"; then
  pass report_body_alone_summary_tf
else
  fail report_body_alone_summary_tf "no row says the minimum time is not part of the reduction"
fi

# With stand-ins for the optimum's solutions: the default model's motion
# under the sample kip-up's controls (a motion of the model itself, so the
# work-energy theorem must hold on it) for direct, quasilinearization's
# kip-up iterate (quick) for the others.
"$B/kip-optimize" --method quasi -o "$d/q.sto" >/dev/null 2>&1
q=$d/q.best.sto
[ -f "$d/q.sto" ] && q=$d/q.sto
for m in stops200 sd2 sd3; do cp "$q" "$t/mintime.$m.sto"; done
if ! (cd "$KIP_TOP" && "$B/kip-optimize" simulate --exact-model \
  --program data/kipup.program.ini -o "$t/mintime.direct.sto") 2>"$d/err"; then
  fail report_body_simulate "$(cat "$d/err")"
  exit 0
fi
if ! report "$d/opt.txt" "$d/opt.pdf"; then
  fail report_body_opt "exit $?: $(cat "$d/err")"
  exit 0
fi
L=$d/opt.txt
for p in model torques power com chrono table1 summary; do
  if grep -q "^$p	" "$L"; then pass "report_body_page_$p"; else
    fail "report_body_page_$p" "no page $p"
  fi
done
has report_body_legend_take "$L" torques legend \
  "kip-up digitized from the synthetic take"
has report_body_legend_direct "$L" power legend "minimum-time kip-up (direct)"
has report_body_chrono_take "$L" chrono text "kip-up digitized from the synthetic take"
# The labels say what the data are: nothing measured, no film.
words=$(grep -P '^(model|torques|power|com|chrono|table1)\t' "$L" |
  grep -iwE 'measured|film' | head -2)
if [ -z "$words" ]; then pass report_body_honest; else
  fail report_body_honest "$words"
fi
# The appendix names the take's torques and the command that made them.
if labels "$L" appendix text | grep -qF "$t/torques.sto (made by: kip-validate torques"; then
  pass report_body_appendix
else
  fail report_body_appendix "the appendix does not name $t/torques.sto and its command"
fi

# Table 1's page shows data/table1.ini's final state (4 significant
# figures: the file's values are shorter).
miss=""
for v in $(awk -F '=' '/^\[final\]/ { f = 1; next } /^\[/ { f = 0 }
    f && NF == 2 { gsub(/[ \t]/, "", $2); print $2 + 0 }' "$KIP_TOP/data/table1.ini"); do
  labels "$L" table1 text | grep -qx -- "$v" || miss="$miss $v"
done
if [ -z "$miss" ]; then pass report_body_table1_values; else
  fail report_body_table1_values "not on the page:$miss"
fi

# The energy at the start of a solution, Table 1's initial state, by hand
# from docs/model.md's kinetic and potential energy with the constants of
# the stand-in's header (SI), plus the shoulder stop's spring (the state lies past
# theta_lo = 0.5 rad, K = 1000 ft-lb/rad); and the work-energy theorem:
# the change of E equals the joints' work to 0.5 % of it (the trapezoid
# rule over 2 ms rows across the controls' jumps; the stop spring's 26 J
# at the start alone is 2 % of it).
cap=$(labels "$L" power text | grep 'work-energy theorem' | head -1)
e0=$(awk -F '=' '/^endheader/ { exit } NF == 2 { c[$1] = $2 }
  END {
    ph = 0.34; pd = -2.3; th = 0.305; td = -0.66; ps = -0.087; sd = -1.2
    BC = c["B"] + c["C"]; ct = cos(th); cp = cos(ps); ctp = cos(th + ps)
    m11 = 2 * c["A"] + 2 * BC * ct + 2 * c["D"] * ctp + 2 * c["E"] * cp
    m12 = 2 * c["F"] + BC * ct + c["D"] * ctp + 2 * c["E"] * cp
    m13 = c["J"] + c["D"] * ctp + c["E"] * cp
    m22 = 2 * c["F"] + 2 * c["E"] * cp; m23 = c["J"] + c["E"] * cp; m33 = c["J"]
    T = 0.5 * (m11 * pd * pd + m22 * td * td + m33 * sd * sd) + \
        m12 * pd * td + m13 * pd * sd + m23 * td * sd
    V = -(c["M"] + c["N"]) * cos(ph) - (c["V"] + c["W"]) * cos(ph + th) - \
        c["R"] * cos(ph + th + ps)
    S = 0.5 * 1000 * 1.3558179483 * (0.5 - th) ^ 2
    printf "%.4g", T + V + S
  }' "$q")
got=$(echo "$cap" | sed -n 's/.*direct: E goes from \([-0-9.e+]*\) J.*/\1/p')
if [ -n "$got" ] && [ "$got" = "$e0" ]; then
  pass "report_body_energy_start: $got J"
else
  fail report_body_energy_start "the page says '$got' J, by hand $e0 J"
fi
bal=$(echo "$cap" | sed -n 's/.*direct: E goes from [^,]*, a change of \([-0-9.e+]*\) J, and the joints. work is \([-0-9.e+]*\) J.*/\1 \2/p')
if [ -n "$bal" ] && echo "$bal" | awk '{ d = $1 - $2; if (d < 0) d = -d
    a = $1 < 0 ? -$1 : $1; exit !(a > 10 && d <= 5e-3 * a) }'; then
  pass "report_body_work_energy: $bal J"
else
  fail report_body_work_energy "change and work '$bal' J"
fi

# The take starts past the shoulder's stop (theta below theta_lo): its
# first figure at least is drawn with a red shoulder.
lo=$(awk -F '[= \t#]+' '/^theta_lo/ { print $2 }' "$KIP_TOP/data/limits.ini")
th0=$(awk -F '\t' 'f == 1 { for (i = 1; i <= NF; i++) if (h[i] == "theta") { print $i; exit } }
  f == 0 && $1 == "time" { for (i = 1; i <= NF; i++) h[i] = $i; f = 1 }' "$t/angles.sto")
n=$(labels "$L" chrono text | sed -n 's/.*the take: \([0-9]*\) of [0-9]* figures.*/\1/p')
if awk -v a="$th0" -v b="$lo" 'BEGIN { exit !(a < b) }' && [ "${n:-0}" -ge 1 ]; then
  pass "report_body_chrono_stops: $n figures past a stop (theta0 $th0 < $lo)"
else
  fail report_body_chrono_stops "theta0 $th0, theta_lo $lo, figures past a stop '$n'"
fi
