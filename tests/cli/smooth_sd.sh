#!/bin/sh
# kip-smooth with a claimed sd per sample: X_sd columns beside X (as
# kip-digitize writes them) weight the fit, are checked and widened, and are
# not smoothed themselves; --calibration floors them; bad sd columns are
# refused with one line naming the file and the column (docs/formats.md
# §4.4).  Prints PASS/FAIL lines.
. tests/cli/lib.sh
d=$KIP_TMP/smooth_sd
rm -rf "$d"
mkdir -p "$d"
K=$KIP_BIN/kip-smooth

meta() { # file key -> value
  awk -F= -v k="$2" '$0 == "endheader" { exit } $1 == k { print substr($0, length(k) + 2) }' "$1"
}
columns() { awk 'f { print; exit } $0 == "endheader" { f = 1 }' "$1"; }
# colmeta file column key: column.key, or key where every column shares it
colmeta() {
  v=$(meta "$1" "$2.$3")
  [ -n "$v" ] || v=$(meta "$1" "$3")
  echo "$v"
}

# angles N OUT [ROW COLUMN VALUE]: a kip-up-like take at 62.1 frames/s,
# phi theta psi with their sd (0.3-0.9 degrees, largest mid-take) and a
# quality column, noise a fixed pseudo-random sequence (no generator, so
# the same bytes everywhere); cell COLUMN of data row ROW replaced by VALUE.
# ANGLES_FPS and ANGLES_SD (a factor on the sd) change the take.
angles() {
  awk -v n="$1" -v row="${3:-0}" -v col="${4:-}" -v val="${5:-}" \
    -v fps="${ANGLES_FPS:-62.1}" -v sdk="${ANGLES_SD:-1}" 'BEGIN {
    pi = 3.14159265358979; s = pi / 180
    print "angles"; print "version=1"; print "nRows=" n; print "nColumns=8"
    print "inDegrees=no"; print "endheader"
    print "time\tphi\ttheta\tpsi\tphi_sd\ttheta_sd\tpsi_sd\tphi_px"
    split("phi theta psi phi_sd theta_sd psi_sd phi_px", name, " ")
    for (i = 0; i < n; i++) {
      t = i / fps
      sd = sdk * s * (0.3 + 0.6 * exp(-((t - 1.1) / 0.4) ^ 2))
      e1 = sd * sin(i * 12.9898 + 1) * 1.4; e2 = sd * sin(i * 78.233 + 2) * 1.4
      e3 = sd * sin(i * 37.719 + 3) * 1.4
      v[1] = -1.5 * (1 - cos(pi * t / 2.2)) + 0.3 * sin(10 * t) + e1
      v[2] = 0.3 + 1.3 * (1 - cos(pi * t / 2.2)) + 0.3 * sin(12 * t) + e2
      v[3] = 0.55 * sin(14.5 * t + 0.3) + e3
      v[4] = v[5] = v[6] = sd; v[7] = 400
      line = sprintf("%.6f", t)
      for (c = 1; c <= 7; c++) {
        x = (i + 1 == row && name[c] == col) ? val : sprintf("%.9g", v[c])
        line = line "\t" x
      }
      print line
    }
  }' >"$2"
}

angles 140 "$d/angles.sto"
out=$d/smoothed.sto
if "$K" "$d/angles.sto" -o "$out" 2>"$d/err"; then
  cols=$(columns "$out")
  bad=""
  echo "$cols" | grep -q 'phi_sd_sd' && bad="$bad phi_sd smoothed"
  # a quality column is no motion: left out by default, and said so
  echo "$cols" | grep -q 'phi_px' && bad="$bad phi_px smoothed by default"
  meta "$out" not_smoothed | grep -q '^phi_px ' || bad="$bad not_smoothed=$(meta "$out" not_smoothed)"
  [ "$(colmeta "$out" phi sd_claim)" = phi_sd ] || bad="$bad phi.sd_claim=$(colmeta "$out" phi sd_claim)"
  [ "$(colmeta "$out" phi chosen_by)" = reml ] || bad="$bad phi.chosen_by=$(colmeta "$out" phi chosen_by)"
  [ "$(colmeta "$out" phi sigma_from)" = claim ] || bad="$bad phi.sigma_from"
  meta "$out" sd_check | grep -q 'never narrowed' || bad="$bad sd_check"
  for k in sigma_hat sd_scale rho rho_from widened; do
    [ -n "$(colmeta "$out" phi "$k")" ] || bad="$bad phi.$k"
  done
  if [ -z "$bad" ]; then pass smooth_sd_columns_used; else fail smooth_sd_columns_used "$bad"; fi
else
  fail smooth_sd_columns_used "$(cat "$d/err")"
fi

# The rate sd's floor (smooth.h): every rate sd at least (f_c / f_N) h^2/6
# |x'''| from the output's own acceleration column, the samples it raised
# counted per column, on a take where it binds (32 frames/s, a tenth of
# the sd: the spline all but interpolates); not with the operator sd,
# which leaves bias out.
ANGLES_FPS=32 ANGLES_SD=0.1 angles 72 "$d/fast.sto"
fout=$d/fast.out
if "$K" "$d/fast.sto" -o "$fout" 2>"$d/err"; then
  fc=$(colmeta "$fout" theta cutoff_hz)
  low=$(awk -F'\t' -v fc="$fc" '
    $0 ~ /^time/ { for (i = 1; i <= NF; i++) c[$i] = i; f = 1; next }
    f { n++; t[n] = $1; sd[n] = $c["theta_dot_sd"]; a[n] = $c["theta_ddot"] }
    END { for (i = 2; i < n; i++) {
            h = t[i + 1] - t[i]; r = 2 * h * fc; if (r > 1) r = 1
            fl = r * h * h / 6 * (a[i + 1] - a[i - 1]) / (t[i + 1] - t[i - 1])
            if (fl < 0) fl = -fl
            if (sd[i] < fl * (1 - 1e-3)) bad++
            if (sd[i] <= fl * (1 + 1e-3)) at++ }
          printf "%d %d", bad, at }' "$fout")
  nfl=$(colmeta "$fout" theta rate_sd_floored)
  if [ "${low% *}" = 0 ] && [ "${low#* }" -gt 0 ] && [ "${nfl:-0}" -ge "${low#* }" ] &&
    meta "$fout" rate_sd_floor | grep -q 'central difference'; then
    pass smooth_sd_rate_floor
  else
    fail smooth_sd_rate_floor "below the floor, at it: $low; theta.rate_sd_floored=$nfl"
  fi
else
  fail smooth_sd_rate_floor "$(cat "$d/err")"
fi
if "$K" "$d/fast.sto" --columns phi --sd operator -o "$d/op.sto" 2>"$d/err" &&
  [ -z "$(meta "$d/op.sto" rate_sd_floor)" ] && [ -z "$(colmeta "$d/op.sto" phi rate_sd_floored)" ]; then
  pass smooth_sd_rate_floor_bayes_only
else
  fail smooth_sd_rate_floor_bayes_only "$(cat "$d/err")"
fi

# Asked for by name, the quality column is smoothed like any column
# without a claim: GCV, no sd_claim; the angles keep theirs.
if "$K" "$d/angles.sto" --columns phi,phi_px -o "$d/px.sto" 2>"$d/err"; then
  bad=""
  columns "$d/px.sto" | grep -q 'phi_px_dot' || bad="$bad phi_px not smoothed"
  [ "$(meta "$d/px.sto" phi_px.sd_claim)" = none ] || bad="$bad phi_px.sd_claim"
  [ "$(meta "$d/px.sto" phi_px.chosen_by)" = gcv ] || bad="$bad phi_px.chosen_by"
  [ "$(meta "$d/px.sto" phi.sd_claim)" = phi_sd ] || bad="$bad phi.sd_claim"
  [ -z "$(meta "$d/px.sto" not_smoothed)" ] || bad="$bad not_smoothed with --columns"
  if [ -z "$bad" ]; then pass smooth_quality_column_by_name; else fail smooth_quality_column_by_name "$bad"; fi
else
  fail smooth_quality_column_by_name "$(cat "$d/err")"
fi

# The claim sets the error bars: doubling every claimed sd about doubles
# the smoothed value's sd where the residuals cannot show more.
awk -F'\t' 'BEGIN { OFS = "\t" } f && NR > h + 1 { $5 *= 2; $6 *= 2; $7 *= 2 } { print } $0 == "endheader" { f = 1; h = NR }' \
  "$d/angles.sto" >"$d/wide.sto"
if "$K" "$d/wide.sto" --columns phi,theta,psi --rho 0 -o "$d/wide.out" 2>"$d/err" &&
  "$K" "$d/angles.sto" --columns phi,theta,psi --rho 0 -o "$d/narrow.out" 2>>"$d/err"; then
  r=$(paste "$d/wide.out" "$d/narrow.out" | awk -F'\t' 'f && $1 > 0.3 && $1 < 2 { s += $3 / $(3 + 19); n++ } $0 ~ /^time/ { f = 1 } END { printf "%.3f", s / n }')
  if awk -v r="$r" 'BEGIN { exit !(r > 1.6 && r < 2.2) }'; then
    pass smooth_sd_claim_scales_bars
  else
    fail smooth_sd_claim_scales_bars "phi_sd ratio $r for claims twice as large"
  fi
else
  fail smooth_sd_claim_scales_bars "$(cat "$d/err")"
fi

# --rho given; --sd-columns ignore smooths as without them.
if "$K" "$d/angles.sto" --columns phi --rho 0.3 -o "$d/rho.sto" 2>"$d/err" &&
  [ "$(meta "$d/rho.sto" rho)" = 0.300 ] && [ "$(meta "$d/rho.sto" rho_from)" = given ]; then
  pass smooth_sd_rho_given
else
  fail smooth_sd_rho_given "rho=$(meta "$d/rho.sto" rho) rho_from=$(meta "$d/rho.sto" rho_from) $(cat "$d/err")"
fi
if "$K" "$d/angles.sto" --sd-columns ignore --columns phi,theta,psi \
  -o "$d/ign.sto" 2>"$d/err" && [ "$(meta "$d/ign.sto" chosen_by)" = gcv ] &&
  [ "$(meta "$d/ign.sto" sigma_from)" = residual ] && [ -z "$(meta "$d/ign.sto" sd_claim)" ]; then
  pass smooth_sd_columns_ignore
else
  fail smooth_sd_columns_ignore "$(cat "$d/err")"
fi

# A calibration above some claims floors them (and says how many).
printf '[digitize]\nangle_sd = 0.012\n' >"$d/calib.ini"
if "$K" "$d/angles.sto" --columns phi --calibration "$d/calib.ini" -o "$d/floor.sto" 2>"$d/err"; then
  n=$(meta "$d/floor.sto" sd_floored)
  if [ "${n:-0}" -gt 0 ] && [ "$(meta "$d/floor.sto" sd_claim)" = "phi_sd,calibration floor" ]; then
    pass smooth_sd_calibration_floor
  else
    fail smooth_sd_calibration_floor "sd_floored=$n sd_claim=$(meta "$d/floor.sto" sd_claim)"
  fi
else
  fail smooth_sd_calibration_floor "$(cat "$d/err")"
fi

# Each column's result is its own: smoothed together (on threads, the
# knots' tables computed once and shared, taken in any order) or each alone,
# the same bytes.  theta and phi have a gap each, at different rows: as
# many knots, not the same ones, so neither may take the other's tables.
angles 140 "$d/gapped1.sto" 50 theta nan
awk -F'\t' 'BEGIN { OFS = "\t" } f && NR == h + 81 { $2 = "nan" } { print } $0 == "endheader" { f = 1; h = NR }' \
  "$d/gapped1.sto" >"$d/gapped.sto"
pick() { # file column -> that column's values, its sd and rates, in order
  awk -F'\t' -v c="$2" 'f == 1 { for (j = 1; j <= NF; j++) if ($j == c || index($j, c "_") == 1) keep[j] = 1; f = 2; next }
    f == 2 { line = ""; for (j = 1; j <= NF; j++) if (j in keep) line = line $j "\t"; print line }
    $0 == "endheader" { f = 1 }' "$1"
}
if "$K" "$d/gapped.sto" --columns phi,theta,psi -o "$d/together.sto" 2>"$d/err"; then
  bad=""
  for c in phi theta psi; do
    if "$K" "$d/gapped.sto" --columns "$c" -o "$d/alone_$c.sto" 2>>"$d/err"; then
      pick "$d/together.sto" "$c" >"$d/t_$c"
      pick "$d/alone_$c.sto" "$c" >"$d/a_$c"
      [ -s "$d/t_$c" ] && cmp -s "$d/t_$c" "$d/a_$c" || bad="$bad $c"
    else
      bad="$bad $c(failed)"
    fi
  done
  if [ -z "$bad" ]; then
    pass smooth_sd_columns_independent
  else
    fail smooth_sd_columns_independent "together and alone differ:$bad"
  fi
else
  fail smooth_sd_columns_independent "$(cat "$d/err")"
fi

# A NaN sd where the angle itself is NaN is no claim, and accepted.
angles 140 "$d/gap.sto" 30 phi nan
awk -F'\t' 'BEGIN { OFS = "\t" } f && NR == h + 31 { $5 = "nan" } { print } $0 == "endheader" { f = 1; h = NR }' \
  "$d/gap.sto" >"$d/gap2.sto"
if "$K" "$d/gap2.sto" --columns phi -o "$d/gap.out" 2>"$d/err"; then
  pass smooth_sd_nan_where_value_nan
else
  fail smooth_sd_nan_where_value_nan "$(cat "$d/err")"
fi

# Refusals: one line naming the file and the column, exit 1, nothing written.
angles 140 "$d/neg.sto" 17 theta_sd -0.001
expect_refusal smooth_sd_negative 1 \
  "neg.sto: row 17 \(t = 0.2576 s\): column 'theta_sd' is -0.001 where 'theta' is measured: an sd must be positive" \
  "$out" -- "$K" "$d/neg.sto" -o "$out"
angles 140 "$d/nan.sto" 40 psi_sd nan
expect_refusal smooth_sd_nan 1 \
  "nan.sto: row 40 .*column 'psi_sd' is nan where 'psi' is measured" \
  "$out" -- "$K" "$d/nan.sto" -o "$out"
angles 140 "$d/zero.sto" 3 phi_sd 0
expect_refusal smooth_sd_zero 1 "zero.sto: row 3 .*column 'phi_sd' is 0 where 'phi' is measured" \
  "$out" -- "$K" "$d/zero.sto" -o "$out"
sed 's/^time\tphi\ttheta\tpsi\tphi_sd/time\tphi\ttheta\tpsi\tgamma_sd/' "$d/angles.sto" >"$d/orphan.sto"
expect_refusal smooth_sd_without_value 1 \
  "orphan.sto: column 'gamma_sd' has no column 'gamma' beside it" \
  "$out" -- "$K" "$d/orphan.sto" -o "$out"
printf '[digitize]\nangle_sd = 1.5\n' >"$d/big.ini"
expect_refusal smooth_sd_calibration_above_spread 1 \
  "big.ini: angle_sd = 1.5 rad is larger than the spread of column 'psi' of .*angles.sto" \
  "$out" -- "$K" "$d/angles.sto" --columns psi --calibration "$d/big.ini" -o "$out"
expect_refusal smooth_sd_and_sigma 2 \
  "column 'phi' has a claimed sd \(its phi_sd column\): --sigma would override it" \
  "$out" -- "$K" "$d/angles.sto" --columns phi --sigma-deg 1 -o "$out"
expect_refusal smooth_sd_rho_range 2 "--rho '0.99': auto, or a number 0..0.95" \
  "$out" -- "$K" "$d/angles.sto" --rho 0.99 -o "$out"
