# kip-synth --visibility's smear_* truth: how far each tape's middle
# travels over the exposure, in the tape's widths (tests/bench_digitize.sh
# splits the digitizer's valid frames by it).  Against what it must be:
# both arm tapes turn about the bar with the arm, so their smears stand
# as their middles' distances from it (0.27 and 0.69 of the arm, the
# default spans) in every frame; the lower arm's is its distance times
# the arm's turn over the exposure (the truth's phi, differenced across
# frames), the same in every frame; a body held still smears nothing.
. tests/cli/lib.sh
d=$KIP_TMP/synth_smear
rm -rf "$d"
mkdir -p "$d"
if "$KIP_BIN/kip-synth" data/kipup.sto --scene data/scene.ini --visibility \
  -o "$d/k.avi" 2>"$d/err"; then
  # per frame: smear lower, upper, phi (rad); the ratio's worst departure,
  # and the spread of smear / turn over the frames that turn 0.02 rad or more
  got=$(sed '1,/^endheader/d' "$d/k.truth.sto" | awk -F'\t' -v sh=0.5 '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { n++; lo[n] = $(c["smear_lower_arm"]); up[n] = $(c["smear_upper_arm"]); ph[n] = $(c["phi"]) }
    END {
      want = (0.12 + 0.42) / (0.52 + 0.86); worst = 0
      for (j = 1; j <= n; j++) if (up[j] > 0.05) {
        e = lo[j] / up[j] / want - 1; if (e < 0) e = -e; if (e > worst) worst = e; m++ }
      for (j = 2; j < n; j++) {
        turn = (ph[j + 1] - ph[j - 1]) / 2 * sh; if (turn < 0) turn = -turn
        if (turn < 0.02) continue
        r = lo[j] / turn; s += r; s2 += r * r; k++ }
      mean = s / k; sd = sqrt(s2 / k - mean * mean)
      printf "%d %.3g %d %.4f\n", m, worst, k, sd / mean }')
  if echo "$got" | awk '{ exit !($1 > 100 && $2 < 1e-6) }'; then
    pass synth_smear_arm_tapes_as_their_radii
  else
    fail synth_smear_arm_tapes_as_their_radii "frames, worst ratio error: $got"
  fi
  if echo "$got" | awk '{ exit !($3 > 50 && $4 < 0.03) }'; then
    pass synth_smear_follows_the_arm_turn
  else
    fail synth_smear_follows_the_arm_turn "frames, relative spread of smear/turn: $got"
  fi
else
  fail synth_smear_arm_tapes_as_their_radii "$(cat "$d/err")"
fi
# a motion that holds the kip-up's first pose for 1 s
sed '1,/^endheader/!d' data/kipup.sto >"$d/still.sto"
sed '1,/^endheader/d' data/kipup.sto | awk -F'\t' -v OFS='\t' '
  NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print; next }
  NR == 2 { for (i = 1; i <= NF; i++) v[i] = $i }
  $1 <= 1 { t = $1; for (i = 1; i <= NF; i++) $i = v[i]; $1 = t
    for (i = 1; i <= NF; i++) if (i == c["phi_dot"] || i == c["theta_dot"] || i == c["psi_dot"] ||
      i == c["phi_ddot"] || i == c["theta_ddot"] || i == c["psi_ddot"]) $i = 0
    print }' >>"$d/still.sto"
rows=$(($(sed '1,/^endheader/d' "$d/still.sto" | wc -l) - 1))
sed -i "s/^nRows=.*/nRows=$rows/" "$d/still.sto"
if "$KIP_BIN/kip-synth" "$d/still.sto" --scene data/scene.ini --visibility \
  -o "$d/s.avi" 2>"$d/err" &&
  most=$(sed '1,/^endheader/d' "$d/s.truth.sto" | awk -F'\t' '
    NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /^smear_/) c[++n] = i; next }
    { for (k = 1; k <= n; k++) if ($(c[k]) > m) m = $(c[k]) }
    END { printf "%d %.3g\n", n, m }') &&
  echo "$most" | awk '{ exit !($1 == 4 && $2 < 1e-9) }'; then
  pass synth_smear_still_body_none
else
  fail synth_smear_still_body_none "columns, most smear: ${most:-} $(cat "$d/err")"
fi
