#!/bin/sh
# The error model of kip-digitize's sd columns (digitize/uncert.c),
# calibrated on takes that know the truth: every tuning scene of
# tests/scenes (t_*), KIP_CALIB_SEEDS seeds each (default 2), rendered by
# kip-synth, timed by kip-ingest, digitized with KIP_DIGITIZE_TRACE (every
# link's fit and the model's terms) and --max-sd 90 (nothing left out for
# its sd), the link directions' errors taken from the truth.  The weights
# are fitted by maximum likelihood (Nelder-Mead on their logarithms):
#
#   var = K_NOISE^2 var_noise + K_RESID[k]^2 max(0, var_fit - var_noise)
#         + (FLOOR_PX[k] / nfull)^2 + K_BLUR^2 blur^2 + K_VIS^2 vis^2
#         + K_JOINT^2 (joint / nfull)^2 + K_ACC^2 exposure_bias^2
#         + K_TURN_TORSO^2 blur^4 (the torso's alone)
#
# times 1 + K_LEGS_OUT^2 for the torso in a frame whose legs were not found
#
# and printed as uncert.c spells them; then the z-scores (error / sd) per
# link on these takes, on the held-out scenes (h_*) and on scenes drawn at
# random (tests/sweep_scenes.sh), which take no part in the fit; last the
# fit with some random scenes in it, whose weights are the ones shipped.  Slow (a few minutes): not part of make check or make bench.
# KIP_CALIB_KEEP=DIR keeps the links' lines there (cal: t_*, held: h_*);
# KIP_CALIB_VIDEO the container kip-synth writes (avi, MJPG, default; mp4,
# H.264).
#   KIP_BIN=build/rel/bin sh tests/calibrate_sd.sh
: "${KIP_BIN:?}"
S=$KIP_BIN/kip-synth I=$KIP_BIN/kip-ingest D=$KIP_BIN/kip-digitize
OT=${KIP_TESTBIN:-$(dirname "$KIP_BIN")/tests}/other_take
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
N=${KIP_CALIB_SEEDS:-2}
EXT=${KIP_CALIB_VIDEO:-avi}

# An arm or torso line that misses its joint by more than twice --max-sd's
# worth, where the take's others do not, is left out by kip-digitize at
# its default --max-sd (0.4 degrees; uncert.c, drop_links): it is not
# reported, so it takes no part in the fit or the z-scores here either
# (the digitizing runs with --max-sd 90 to keep every other link, those
# too imprecise to report included).  Radians.  Such a line within the
# gate is refitted through its joint (uncert.c, pivot_links; the trace's
# joint_rad and joint_out are then the miss before the refit, and
# pivoted is 1).  As fitted, its error was most of the angle its miss
# implied (0.6-0.9 of it on the tuning scenes) whatever the line's fit
# said.  It takes no part in the fit (a few dozen links in thousands),
# and the z-scores below count it apart: "refitted through their joint".
JOINT_GATE=0.013962634015954637
# links TRACE ANGLES TRUTH TAKE: one line per fitted link: take k var_fit
# var_noise blur vis joint nfull error(rad) legs_out (the torso's, in a
# frame whose legs were not found; 0 for the other links) joint_out (the
# direction error an arm or torso line's miss of its joint implies, rad,
# where the miss is out of the take's run; 0 otherwise) exposure_bias
# (rad: the trace's, the link's turn changing over the exposure).  The
# error is the fitted line's: the model is of the line as fitted, before
# kip-digitize turned it toward its joint (the trace's turned, an image
# angle, which runs against the angles' sense: uncert.c's
# turn_toward_joints); then the share it was turned by and the error as
# turned (what arm_turned, below, fits the turned arm's variance to).
links() {
  awk -v take="$4" -v joint_gate="$JOINT_GATE" '
    BEGIN { nm[1] = "phi"; nm[2] = "theta"; nm[3] = "psi"; pi = 3.141592653589793 }
    FNR == 1 { file++ }
    file == 1 && FNR > 1 { j = $1; k = $2
      if (k == 2) legs[j] = $3
      if ($3 == 0 && !(k < 2 && $19 > joint_gate && $20)) {
        ok[j, k] = 1; vf[j, k] = $13; vn[j, k] = $14; bl[j, k] = $15
        vi[j, k] = $16; jd[j, k] = $12; nf[j, k] = $4; ac[j, k] = $22
        jo[j, k] = k < 2 && $20 ? $19 : 0; tu[j, k] = $24; sh[j, k] = $23 }
      next }
    file > 1 && /^endheader/ { hdr[file] = FNR + 1; FS = "\t"; next }
    file > 1 && hdr[file] && FNR == hdr[file] { for (i = 1; i <= NF; i++) col[file, $i] = i; next }
    file > 1 && hdr[file] && FNR > hdr[file] {
      r = FNR - hdr[file] - 1
      for (a = 1; a <= 3; a++) v[file, r, a] = $(col[file, nm[a]])
      if (file == 3 && r + 1 > rows) rows = r + 1
    }
    END {
      for (j = 0; j < rows; j++) {
        e = 0
        for (k = 0; k < 3; k++) {
          if (v[2, j, k + 1] == "nan") break
          d = v[2, j, k + 1] - v[3, j, k + 1]
          d -= 2 * pi * int(d / (2 * pi) + (d > 0 ? 0.5 : -0.5))
          e += d # the link direction: the sum of the angles up to it
          if (ok[j, k])
            printf "%s %d %s %s %s %s %s %s %.9g %d %s %s %s %.9g\n", take, k, vf[j, k], vn[j, k],
              bl[j, k], vi[j, k], jd[j, k], nf[j, k], e + tu[j, k], k == 1 && legs[j] != 0,
              jo[j, k], ac[j, k], sh[j, k], e
        }
      }
    }' "$1" "$2" "$3"
}

# render SCENE_FILE SEED VIDEO: kip-synth's take of an INI scene, or
# tests/other_take's of a KEY=VALUE one (*.keys, tests/scenes_other)
render() {
  case $1 in
  *.keys) "$OT" data/kipup.sto -o "$3" $(grep -v '^#' "$1" | grep -v '^seed=') seed="$2" ;;
  *) "$S" data/kipup.sto --scene "$1" --seed "$2" -o "$3" ;;
  esac
}

collect() { # DIR PREFIX OUT [SEEDS] [FILES]: render, digitize and trace
  # every scene PREFIX*.ini (or the scene FILES), SEEDS seeds each (default N)
  : >"$3"
  seeds=${4:-$N}
  for f in ${5:-"$1"/"$2"*.ini}; do
    sc=$(basename "$f" | sed 's/\.[a-z]*$//')
    seed0=$(sed -n 's/^seed *= *\([0-9]*\).*/\1/p' "$f")
    i=0
    while [ $i -lt "$seeds" ]; do
      seed=$((seed0 + 1000 * i))
      i=$((i + 1))
      t=$T/$sc.s$seed
      render "$f" $seed "$t.$EXT" 2>/dev/null &&
        "$I" "$t.$EXT" --strobe-hz 13.44 -o "$t.json" 2>/dev/null &&
        KIP_DIGITIZE_TRACE=$t.trace "$D" "$t.json" --max-sd 90 -o "$t.sto" \
          2>/dev/null &&
        links "$t.trace" "$t.sto" "$t.truth.sto" "$sc" >>"$3" ||
        echo "  $sc seed $seed: not digitized" >&2
      rm -f "$t.$EXT"
    done
  done
}

# Besides: KIP_CALIB_SWEEP (default 12) scenes drawn by
# tests/sweep_scenes.sh with seed 7 and as many with seed 8 (what
# tests/bench_sweep.sh digitizes), one take each, held out too; and the
# fit made again with the seed-7 ones in it, for what that would change
# (see the end).
M=${KIP_CALIB_SWEEP:-12}
echo "calibrating kip-digitize's error model on tests/scenes/t_* ($N seeds each):"
collect tests/scenes t_ "$T/cal"
collect tests/scenes h_ "$T/held"
if [ "$M" -gt 0 ]; then
  sh tests/sweep_scenes.sh "$T/r7" 7 "$M"
  sh tests/sweep_scenes.sh "$T/r8" 8 "$M"
  collect "$T/r7" r_ "$T/r7.links" 1
  collect "$T/r8" r_ "$T/r8.links" 1
fi
# tests/other_take's scenes (another renderer's film): those of OTHER_FIT
# in the last fit, the rest held out of every fit.  That fit is not the
# shipped one: it narrows kip-synth's z-scores to 0.89-0.93 and leaves the
# other renderer's held-out ones at 1.15-1.45 (digitize/uncert.c; measured
# with nine held out, before o_dimbody was added)
OTHER_FIT=${KIP_CALIB_OTHER_FIT-o_base o_sidelit o_vga o_f32 o_tp6 o_soft o_noisy o_sh9 o_arm1}
if [ -x "$OT" ]; then
  ofit= oheld=
  for f in tests/scenes_other/o_*.keys; do
    case " $OTHER_FIT " in
    *" $(basename "$f" .keys) "*) ofit="$ofit $f" ;;
    *) oheld="$oheld $f" ;;
    esac
  done
  [ -n "$ofit" ] && collect tests/scenes_other o_ "$T/o_fit.links" 1 "$ofit"
  [ -n "$oheld" ] && collect tests/scenes_other o_ "$T/o_held.links" 1 "$oheld"
fi
[ -n "${KIP_CALIB_KEEP:-}" ] && mkdir -p "$KIP_CALIB_KEEP" &&
  cp "$T"/cal "$T"/held "$T"/r*.links "$T"/o_*.links "$KIP_CALIB_KEEP/" 2>/dev/null

# fit CAL: Nelder-Mead on the weights' logarithms; prints the weights
fit() {
  awk '
    $11 > 0 { next } # off its joint: see above
    { n++; k[n] = $2; vn[n] = $4; vx[n] = $3 > $4 ? $3 - $4 : 0; bl[n] = $5
      vi[n] = $6; nf[n] = $8 > 1 ? $8 : 1; jn[n] = $7 / nf[n]; e[n] = $9
      lo[n] = $10; ac[n] = $12 }
    function var(p, i) {
      return (exp(2 * p[1]) * vn[i] + exp(2 * p[2 + k[i]]) * vx[i] + \
        exp(2 * p[5 + k[i]]) / nf[i] ^ 2 + exp(2 * p[8]) * bl[i] ^ 2 + \
        exp(2 * p[9]) * vi[i] ^ 2 + exp(2 * p[10]) * jn[i] ^ 2 + \
        exp(2 * p[12]) * ac[i] ^ 2 + exp(2 * p[13]) * (k[i] == 1) * bl[i] ^ 4) * \
        (1 + lo[i] * exp(2 * p[11])) }
    function nll(p,   i, s, v) {
      s = 0
      for (i = 1; i <= n; i++) { v = var(p, i); s += log(v) + e[i] ^ 2 / v }
      return s }
    function setp(j,   i) { for (i = 1; i <= D; i++) q[i] = P[j, i] }
    END {
      D = 13
      split("0 0 0 0 -4 -3.8 -4.4 -6 -6.5 -5 -0.5 -0.3 -2.2", x0, " ")
      for (round = 0; round < 3; round++) {
        for (j = 0; j <= D; j++) {
          for (i = 1; i <= D; i++) P[j, i] = x0[i] + (j == i ? 0.5 : 0)
          setp(j); F[j] = nll(q)
        }
        for (it = 0; it < 600; it++) {
          # order: best first
          for (a = 0; a <= D; a++) for (b = a + 1; b <= D; b++) if (F[b] < F[a]) {
            t = F[a]; F[a] = F[b]; F[b] = t
            for (i = 1; i <= D; i++) { t = P[a, i]; P[a, i] = P[b, i]; P[b, i] = t } }
          for (i = 1; i <= D; i++) { c[i] = 0; for (j = 0; j < D; j++) c[i] += P[j, i] / D }
          for (i = 1; i <= D; i++) q[i] = c[i] + (c[i] - P[D, i]); fr = nll(q)
          for (i = 1; i <= D; i++) r[i] = q[i]
          if (fr < F[0]) {
            for (i = 1; i <= D; i++) q[i] = c[i] + 2 * (c[i] - P[D, i]); fe = nll(q)
            if (fe < fr) { for (i = 1; i <= D; i++) P[D, i] = q[i]; F[D] = fe }
            else { for (i = 1; i <= D; i++) P[D, i] = r[i]; F[D] = fr }
          } else if (fr < F[D - 1]) {
            for (i = 1; i <= D; i++) P[D, i] = r[i]; F[D] = fr
          } else {
            for (i = 1; i <= D; i++) q[i] = c[i] + 0.5 * (P[D, i] - c[i]); fc = nll(q)
            if (fc < F[D]) { for (i = 1; i <= D; i++) P[D, i] = q[i]; F[D] = fc }
            else for (j = 1; j <= D; j++) {
              for (i = 1; i <= D; i++) P[j, i] = P[0, i] + 0.5 * (P[j, i] - P[0, i])
              setp(j); F[j] = nll(q) }
          }
        }
        for (i = 1; i <= D; i++) x0[i] = P[0, i]
      }
      for (i = 1; i <= D; i++) printf "%.4g ", exp(x0[i])
      printf "\n" }' "$1"
}
w=$(fit "$T/cal")
set -- $w
if [ "$EXT" = mp4 ]; then
  cat <<EOF
  (digitize/uncert.c, INTER_FRAME)
  .noise = $1, .resid = {$2, $3, $4}, .floor_px = {$5, $6, $7},
  .blur = $8, .vis = $9, .joint = ${10}, .legs_out = ${11}, .acc = ${12},
  .turn_torso = ${13}
EOF
else
  cat <<EOF
  (digitize/uncert.c)
  static const double K_NOISE = $1;
  static const double K_RESID[DIG_NLINKS] = {$2, $3, $4};
  static const double FLOOR_PX[DIG_NLINKS] = {$5, $6, $7};
  static const double K_BLUR = $8;
  static const double K_VIS = $9;
  static const double K_JOINT = ${10};
  static const double K_LEGS_OUT = ${11};
  static const double K_ACC = ${12};
  static const double K_TURN_TORSO = ${13};
EOF
fi

# zsd FILE LABEL [legs]: the z-scores' sd per link with the weights $w
# (and of the torso links whose legs were not found, and of the arm and
# torso lines refitted through their joint, see uncert.c's joint_angle);
# with legs, the K_LEGS_OUT that maximizes the
# likelihood with the other weights held (the mean squared z-score,
# without it, of the torso links whose legs were not found is its
# 1 + K_LEGS_OUT^2).
zsd() {
  awk -v w="$w" -v label="$2" -v alone="${3:-}" '
    BEGIN { split(w, p, " "); split("arm torso legs", nm, " ") }
    { kk = $2; nf = $8 > 1 ? $8 : 1
      v = p[1] ^ 2 * $4 + p[2 + kk] ^ 2 * ($3 > $4 ? $3 - $4 : 0) + (p[5 + kk] / nf) ^ 2 + \
        p[8] ^ 2 * $5 ^ 2 + p[9] ^ 2 * $6 ^ 2 + p[10] ^ 2 * ($7 / nf) ^ 2 + \
        p[12] ^ 2 * $12 ^ 2 + (kk == 1) * p[13] ^ 2 * $5 ^ 4
      if (alone != "legs") v *= 1 + $10 * p[11] ^ 2
      z = $9 / sqrt(v); s[kk] += z * z; c[kk]++
      if ($10 && !($11 > 0)) { so += z * z; co++ } # as fit() counts them
      if ($11 > 0) { zo += z * z; no++ } }
    END { printf "  %s:", label
      for (kk = 0; kk < 3; kk++) printf "  %s %.2f (%d)", nm[kk + 1], sqrt(s[kk] / c[kk]), c[kk]
      if (co && alone != "legs") printf "  torso, legs not found %.2f (%d)", sqrt(so / co), co
      if (no) printf "  refitted through their joint %.2f (%d)", sqrt(zo / no), no
      printf "\n"
      if (co && alone == "legs")
        printf "  K_LEGS_OUT alone, the others as shipped: %.3g (%d torso links)\n",
          sqrt(so / co > 1 ? so / co - 1 : 0), co
    }' "$1"
}
echo "z-scores' sd per link (link directions; n in brackets):"
zsd "$T/cal" "calibration takes (t_*)"
zsd "$T/held" "held-out takes (h_*) "
if [ "$M" -gt 0 ]; then
  zsd "$T/r7.links" "random scenes (r_7_*)"
  zsd "$T/r8.links" "random scenes (r_8_*)"
fi

# The weights digitize/uncert.c ships (in fit()'s order), and what they
# give: the full fit above moves every weight with each change of the
# digitizer, and a weight added later (K_LEGS_OUT) is fitted alone, the
# others held at the shipped ones.
w=$(sed -n 's/^static const double \(K_[A-Z_]*\|FLOOR_PX\)[^=]*= *{\{0,1\}\([^};]*\)}\{0,1\};.*/\2/p' \
  digitize/uncert.c | tr ',\n' '  ')
# H.264: the INTER_FRAME weights, the arm's turn's three last
if [ "$EXT" = mp4 ]; then
  w=$(sed -n '/^static const sd_weights INTER_FRAME/,/};/p' digitize/uncert.c |
    sed 's/\.[a-z_]* *=//g' | grep -oE '[0-9][0-9.e+-]*' | tr '\n' ' ')
fi
echo "the shipped weights (digitize/uncert.c): $w"
zsd "$T/cal" "calibration takes (t_*)"
zsd "$T/held" "held-out takes (h_*) "
if [ "$M" -gt 0 ]; then
  zsd "$T/r7.links" "random scenes (r_7_*)"
  zsd "$T/r8.links" "random scenes (r_8_*)"
fi
zsd "$T/cal" "calibration takes (t_*), without K_LEGS_OUT" legs

# turn_alone FIT LABEL...: K_TURN_TORSO fitted alone by maximum likelihood
# on FIT's torso links (a grid in its logarithm), the other weights as
# shipped; then, on each file after it, the torso's z-scores' sd where it
# turned 0.06 rad or more over the exposure, without the term and with it.
turn_alone() {
  fitf=$1
  shift
  for f in "$fitf" "$@"; do printf '%s\n' "$f"; done | awk -v w="$w" '
    BEGIN { split(w, p, " ") }
    NR == FNR { file[++nf] = $0; next }
    function base(   nf1) { nf1 = $8 > 1 ? $8 : 1
      return (p[1] ^ 2 * $4 + p[3] ^ 2 * ($3 > $4 ? $3 - $4 : 0) + (p[6] / nf1) ^ 2 + \
        p[8] ^ 2 * $5 ^ 2 + p[9] ^ 2 * $6 ^ 2 + p[10] ^ 2 * ($7 / nf1) ^ 2 + \
        p[12] ^ 2 * $12 ^ 2) * (1 + $10 * p[11] ^ 2) }
    $2 == 1 && !($11 > 0) { i = ++n[FILENAME]; v[FILENAME, i] = base()
      b4[FILENAME, i] = $5 ^ 4; e2[FILENAME, i] = $9 ^ 2; hi[FILENAME, i] = $5 >= 0.06 }
    END { F = file[1]; best = 1e300
      for (g = -80; g <= 0; g++) { c2 = 10 ^ (g / 20); s = 0
        for (i = 1; i <= n[F]; i++) { vv = v[F, i] + c2 * b4[F, i]; s += log(vv) + e2[F, i] / vv }
        if (s < best) { best = s; cbest = c2 } }
      printf "  K_TURN_TORSO alone, the others as shipped: %.3g (%d torso links)\n", sqrt(cbest), n[F]
      for (f = 2; f <= nf; f++) { F = file[f]; s0 = s1 = m = 0
        name = F; sub(/.*\//, "", name)
        for (i = 1; i <= n[F]; i++) if (hi[F, i]) {
          m++; s0 += e2[F, i] / v[F, i]; s1 += e2[F, i] / (v[F, i] + cbest * b4[F, i]) }
        if (m) printf "    %s: the torso turning 0.06 rad or more: z-scores sd %.2f without, %.2f with (%d links)\n",
          name, sqrt(s0 / m), sqrt(s1 / m), m } }' - "$fitf" "$@"
}
if [ "$M" -gt 0 ]; then
  cat "$T/cal" "$T/r7.links" >"$T/cal_r7"
  turn_alone "$T/cal_r7" "$T/cal" "$T/held" "$T/r7.links" "$T/r8.links"
else
  cp "$T/cal" "$T/cal_fit"
  turn_alone "$T/cal_fit" "$T/cal" "$T/held"
fi

# arm_turned FIT FILE...: the arm's variance as turned toward the bar
# (uncert.c, turned_var): (1 - share) (a^2 (v - v_smear) + v_smear) +
# K_JOINT_DISAGREE^2 ((1 - share) D)^2, a = K_ARM_TURNED + (1 -
# K_ARM_TURNED) min(1, blur / ARM_TURNED_BLUR), with v the fitted line's
# (the shipped weights), v_smear its blur's and exposure's terms and D the
# angle its miss of the bar implies (the trace's turned over its share).
# The three fitted by maximum likelihood on FIT's arm links (a grid),
# against the errors as turned (the links' last column); then, for each
# file after it, the arm's z-scores' sd with the variance only its share
# of the fitted line's, with the shipped three and with the fitted three,
# the log-likelihood each gains over the share alone, and the z-scores'
# sd (shipped) where the arm turned 0.06 rad or more over the exposure.
arm_turned() {
  fitf=$1
  shift
  ab=$(sed -n 's/^static const double ARM_TURNED_BLUR = \([0-9.e-]*\);.*/\1/p' digitize/uncert.c)
  [ "$EXT" = mp4 ] && ab=$(echo "$w" | awk '{ print $16 }')
  for f in "$fitf" "$@"; do printf '%s\n' "$f"; done | awk -v w="$w" -v sb="$ab" '
    BEGIN { split(w, p, " ") }
    NR == FNR { file[++nf] = $0; next }
    $2 == 0 && !($11 > 0) { i = ++n[FILENAME]; nf1 = $8 > 1 ? $8 : 1
      sm = p[8] ^ 2 * $5 ^ 2 + p[12] ^ 2 * $12 ^ 2
      v = p[1] ^ 2 * $4 + p[2] ^ 2 * ($3 > $4 ? $3 - $4 : 0) + (p[5] / nf1) ^ 2 + \
        p[9] ^ 2 * $6 ^ 2 + p[10] ^ 2 * ($7 / nf1) ^ 2 + sm
      sh[FILENAME, i] = $13 > 0 ? $13 : 0; vs[FILENAME, i] = sm; vv[FILENAME, i] = v
      bl[FILENAME, i] = $5
      d = $13 > 0 ? (1 - $13) / $13 * ($9 - $14) : 0
      d2[FILENAME, i] = d * d; e2[FILENAME, i] = $14 ^ 2 }
    function var(F, i, a, k, b,   aa) {
      if (!(sh[F, i] > 0)) return vv[F, i]
      aa = a + (1 - a) * (bl[F, i] < b ? bl[F, i] / b : 1)
      return (1 - sh[F, i]) * (aa * aa * (vv[F, i] - vs[F, i]) + vs[F, i]) + k * k * d2[F, i] }
    function nll(F, a, k, b,   i, s, x) { s = 0
      for (i = 1; i <= n[F]; i++) { x = var(F, i, a, k, b); s += log(x) + e2[F, i] / x }
      return s }
    function zsd(F, a, k, b, lo,   i, s, m) { s = m = 0
      for (i = 1; i <= n[F]; i++) if (bl[F, i] >= lo) { s += e2[F, i] / var(F, i, a, k, b); m++ }
      return sqrt(s / m) }
    END { F = file[1]; best = 1e300; split("0.03 0.06 0.1 0.15 0.2 0.3 1e9", bs, " ")
      for (a = 0.40; a <= 1.001; a += 0.04) for (k = 0; k <= 1.001; k += 0.05) for (j = 1; j <= 7; j++) {
        s = nll(F, a, k, bs[j]); if (s < best) { best = s; fa = a; fk = k; fb = bs[j] } }
      printf "  K_ARM_TURNED, K_JOINT_DISAGREE and ARM_TURNED_BLUR fitted, the others as shipped: %.2f %.2f %g (%d arm links; shipped %s %s %s)\n", fa, fk, fb, n[F], p[14], p[15], sb
      for (f = 2; f <= nf; f++) { F = file[f]; name = F; sub(/.*\//, "", name)
        s0 = nll(F, 1, 0, 1e9)
        printf "    %s: the arm as turned, z-scores sd %.2f as its share, %.2f shipped (log-likelihood +%.0f; %.2f turning 0.06 rad or more), %.2f fitted (+%.0f)\n",
          name, zsd(F, 1, 0, 1e9, 0), zsd(F, p[14], p[15], sb, 0), (s0 - nll(F, p[14], p[15], sb)) / 2,
          zsd(F, p[14], p[15], sb, 0.06), zsd(F, fa, fk, fb, 0), (s0 - nll(F, fa, fk, fb)) / 2 } }' - "$fitf" "$@"
}
if [ "$M" -gt 0 ]; then
  arm_turned "$T/cal_r7" "$T/cal" "$T/held" "$T/r7.links" "$T/r8.links"
else
  arm_turned "$T/cal_fit" "$T/cal" "$T/held"
fi

# The fit with the seed-7 random scenes in it: the weights uncert.c
# ships (but K_LEGS_OUT, chosen by hand there).  The hand-made scenes
# alone leave the arm's sd too small on scenes no one chose (z-scores'
# sd 1.34 and 1.40 per arm link on seeds 7 and 8, with the tapes' ends
# out of the line fit; 1.36 and 1.51 before: the wider the tapes, one arm
# tape, round ends; a tape reaching a slim limb's edge has the wall's
# brighter blurred edge on one side, which pulls its cross-sections'
# centres by up to a tenth of a pixel, a bias no term here measures).
# With them in, seed 8's arm comes to 1.20, the held-out hand-made
# scenes' to 0.88, and the bench scenes keep their valid shares at
# --max-sd 0.4; before the trim (digitize/chain.c, END_TRIM) the same fit
# put two bench scenes below 95 % valid, and it was not used.
if [ "$M" -gt 0 ]; then
  cat "$T/cal" "$T/r7.links" >"$T/cal_all"
  w=$(fit "$T/cal_all")
  echo "fitted with the random scenes of seed 7 as well: $w"
  zsd "$T/cal" "calibration takes (t_*)"
  zsd "$T/held" "held-out takes (h_*) "
  zsd "$T/r7.links" "random scenes (r_7_*)"
  zsd "$T/r8.links" "random scenes (r_8_*)"
fi
[ -s "$T/o_held.links" ] && zsd "$T/o_held.links" "another renderer's, held out"
if [ -s "$T/o_fit.links" ]; then
  zsd "$T/o_fit.links" "another renderer's, in no fit yet"
  cat "$T/cal" "$T/o_fit.links" >"$T/cal_o"
  [ "$M" -gt 0 ] && cat "$T/r7.links" >>"$T/cal_o"
  w=$(fit "$T/cal_o")
  echo "fitted with another renderer's scenes ($OTHER_FIT) as well: $w"
  zsd "$T/cal" "calibration takes (t_*)"
  zsd "$T/held" "held-out takes (h_*) "
  if [ "$M" -gt 0 ]; then
    zsd "$T/r7.links" "random scenes (r_7_*)"
    zsd "$T/r8.links" "random scenes (r_8_*)"
  fi
  zsd "$T/o_fit.links" "another renderer's, in this fit"
  [ -s "$T/o_held.links" ] && zsd "$T/o_held.links" "another renderer's, held out"
fi
