# kip-smooth --calibration: the angle sd kip-digitize calibrate measures on
# a clip of static rods (kip-synth --rods) is the floor of the angle
# columns' claimed sd, and their claim where they have no X_sd column; a
# calibration file without a usable angle_sd is refused with a line naming
# the file.
. tests/cli/lib.sh
d=$KIP_TMP/smooth_calibration
rm -rf "$d"
mkdir -p "$d"
S=$KIP_BIN/kip-synth I=$KIP_BIN/kip-ingest D=$KIP_BIN/kip-digitize
K=$KIP_BIN/kip-smooth
HZ=13.44

meta() { # file key -> value
  awk -F= -v k="$2" '$0 == "endheader" { exit } $1 == k { print substr($0, length(k) + 2) }' "$1"
}
rows() { sed '1,/^endheader$/d' "$1"; }

# A one-second clip of four rods, digitized into calib.ini.
if "$S" --rods 10,-35,60,-80 --duration 1 --scene data/scene.ini \
  -o "$d/rods.avi" 2>"$d/err" &&
  "$I" "$d/rods.avi" --strobe-hz $HZ -o "$d/rods.json" 2>>"$d/err" &&
  "$D" calibrate "$d/rods.json" --rods 10,-35,60,-80 -o "$d/calib.ini" \
    >/dev/null 2>>"$d/err"; then
  sd=$(sed -n 's/^angle_sd = \([0-9.e+-]*\).*/\1/p' "$d/calib.ini")
  if [ -n "$sd" ] && awk -v s="$sd" 'BEGIN { exit !(s > 0 && s < 0.01) }'; then
    pass calib_ini_from_rods
  else
    fail calib_ini_from_rods "angle_sd '$sd'"
  fi
else
  fail calib_ini_from_rods "$(cat "$d/err")"
fi

# The angle columns take it as their claimed sd (checked against the
# residuals and widened where they show more: the same fit as X_sd columns
# holding that number); u1, not an angle, is smoothed as without a sigma.
out=$d/smoothed.sto
if [ -f "$d/calib.ini" ] &&
  "$K" data/kipup.sto --columns phi,theta,psi,u1 --calibration "$d/calib.ini" \
    -o "$out" 2>"$d/err"; then
  bad=""
  for c in phi theta psi; do
    [ "$(meta "$out" "$c.sigma_from")" = claim ] || bad="$bad $c.sigma_from=$(meta "$out" "$c.sigma_from")"
    [ "$(meta "$out" "$c.chosen_by")" = reml ] || bad="$bad $c.chosen_by=$(meta "$out" "$c.chosen_by")"
    [ "$(meta "$out" "$c.sd_claim")" = calibration ] || bad="$bad $c.sd_claim"
  done
  [ "$(meta "$out" u1.sigma_from)" = residual ] || bad="$bad u1.sigma_from"
  [ "$(meta "$out" u1.chosen_by)" = gcv ] || bad="$bad u1.chosen_by"
  [ "$(meta "$out" calibration)" = "$d/calib.ini" ] || bad="$bad calibration"
  meta "$out" calibration_angle_sd | grep -q "^$sd rad" || bad="$bad calibration_angle_sd"
  if [ -z "$bad" ]; then pass smooth_calibration_header; else fail smooth_calibration_header "$bad"; fi
  awk -F'\t' -v sd="$sd" 'BEGIN { OFS = "\t" }
    /^nColumns=/ { print "nColumns=7"; next }
    h && !c { print "time", "phi", "theta", "psi", "phi_sd", "theta_sd", "psi_sd"; c = 1
              for (j = 1; j <= NF; j++) col[$j] = j; next }
    c { print $1, $col["phi"], $col["theta"], $col["psi"], sd, sd, sd; next }
    $0 == "endheader" { h = 1 }
    { print }' data/kipup.sto >"$d/claimed.sto"
  "$K" data/kipup.sto --columns phi,theta,psi --calibration "$d/calib.ini" \
    -o "$d/a.sto" 2>"$d/err" &&
    "$K" "$d/claimed.sto" --columns phi,theta,psi -o "$d/b.sto" 2>>"$d/err"
  if [ -s "$d/a.sto" ] && [ "$(rows "$d/a.sto")" = "$(rows "$d/b.sto")" ]; then
    pass smooth_calibration_is_claim
  else
    fail smooth_calibration_is_claim "rows differ from X_sd columns of $sd $(cat "$d/err")"
  fi
else
  fail smooth_calibration_header "$(cat "$d/err" 2>/dev/null)"
fi

# Refusals: one line naming the file (and line), exit 1, output untouched.
printf '[digitize]\nrepeat_sd_deg = 0.02\n' >"$d/nokey.ini"
expect_refusal smooth_calibration_missing_key 1 \
  "nokey.ini: no angle sd: missing key 'angle_sd' in section \[digitize\]" "$out" -- \
  "$K" data/kipup.sto --columns phi --calibration "$d/nokey.ini" -o "$out"
printf '[digitize]\nangle_sd = 0.0o1\n' >"$d/malformed.ini"
expect_refusal smooth_calibration_malformed 1 \
  "malformed.ini:2: digitize.angle_sd: not a finite number" "$out" -- \
  "$K" data/kipup.sto --columns phi --calibration "$d/malformed.ini" -o "$out"
printf '[digitize]\nangle_sd = 0\n' >"$d/zero.ini"
expect_refusal smooth_calibration_not_positive 1 \
  "zero.ini:2: digitize.angle_sd = 0: want an angle sd in radians" "$out" -- \
  "$K" data/kipup.sto --columns phi --calibration "$d/zero.ini" -o "$out"
printf '[digitize]\nangle_sd = 0.01\nangle_sd_deg = 0.01\n' >"$d/disagree.ini"
expect_refusal smooth_calibration_degrees_disagree 1 \
  "disagree.ini:3: digitize.angle_sd_deg = 0.01 disagrees with angle_sd" "$out" -- \
  "$K" data/kipup.sto --columns phi --calibration "$d/disagree.ini" -o "$out"
printf '[digitize]\nangle_sd = 0.01\nangle_sdd = 0.01\n' >"$d/typo.ini"
expect_refusal smooth_calibration_unknown_key 1 \
  "typo.ini:3: unknown key 'digitize.angle_sdd'" "$out" -- \
  "$K" data/kipup.sto --columns phi --calibration "$d/typo.ini" -o "$out"
expect_refusal smooth_calibration_missing_file 1 "gone.ini: cannot open" "$out" -- \
  "$K" data/kipup.sto --columns phi --calibration "$d/gone.ini" -o "$out"
expect_refusal smooth_calibration_and_sigma 2 \
  "give --sigma, --sigma-deg or --calibration, once" "$out" -- \
  "$K" data/kipup.sto --columns phi --calibration "$d/calib.ini" --sigma-deg 1 -o "$out"
"$K" --help | grep -q -- '--calibration FILE' && pass smooth_calibration_help ||
  fail smooth_calibration_help "--calibration not in --help"
