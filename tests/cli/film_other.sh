# kip-digitize on film kip-synth did not draw: takes of the sample kip-up
# from tests/other_take, a renderer that shares no code with kip-synth
# (shaded, tapering limbs lit from one side, a lens's blur, shot noise,
# the lamp in another corner).  make bench runs all of tests/scenes_other
# (tests/bench_other.sh); here two of its scenes, and the first again with
# the lens and the light made plain.
. tests/cli/lib.sh
. tests/take_rows.sh
d=$KIP_TMP/film_other
rm -rf "$d"
mkdir -p "$d"
OT=$KIP_TESTBIN/other_take

# take SCENE STEM [KEY=VALUE...]: tests/scenes_other/SCENE.keys (and the
# keys given) drawn into STEM.avi, timed into STEM.json, digitized into
# STEM.sto; messages in STEM.err
take() {
  f=tests/scenes_other/$1.keys stem=$2
  shift 2
  "$OT" data/kipup.sto -o "$stem.avi" $(grep -v '^#' "$f") "$@" 2>"$stem.err" &&
    "$KIP_BIN/kip-ingest" "$stem.avi" --strobe-hz 13.44 -o "$stem.json" 2>>"$stem.err" &&
    "$KIP_BIN/kip-digitize" "$stem.json" -o "$stem.sto" 2>>"$stem.err"
}

# score ANGLES TRUTH: "rms_phi rms_theta rms_psi valid_phi valid_theta
# valid_psi wrong zsd_phi zsd_theta zsd_psi" (degrees; % valid among the
# frames whose tapes are at least 70 % visible; frames with a valid angle
# a degree off; the sd of error / reported sd)
score() {
  take_rows "$1" "$2" | awk '
    BEGIN { pi = 3.141592653589793 }
    { bad = 0
      for (k = 1; k <= 3; k++) {
        if ($(12 + k) >= 0.7) { nv[k]++; vv[k] += $k != "nan" }
        if ($k == "nan") continue
        e = ($k - $(9 + k)) * 180 / pi; s2[k] += e * e; n[k]++
        z = e / ($(3 + k) * 180 / pi); z2[k] += z * z
        if (e > 1 || e < -1) bad = 1 }
      wrong += bad }
    END { for (k = 1; k <= 3; k++) printf "%.3f ", n[k] ? sqrt(s2[k] / n[k]) : 99
      for (k = 1; k <= 3; k++) printf "%.1f ", nv[k] ? 100 * vv[k] / nv[k] : 0
      printf "%d", wrong
      for (k = 1; k <= 3; k++) printf " %.2f", n[k] ? sqrt(z2[k] / n[k]) : 99
      printf "\n" }'
}

# targets NAME SCORE: the issue's targets per take: RMS at most 0.3 degrees
# per angle, at least 95 % of the visible frames valid, none a degree off
targets() {
  name=$1
  shift
  if echo "$*" | awk '{ exit !($1 <= 0.3 && $2 <= 0.3 && $3 <= 0.3 &&
      $4 >= 95 && $5 >= 95 && $6 >= 95 && $7 == 0) }'; then
    pass "$name"
  else
    fail "$name" "rms, valid %, wrong, z-scores' sd: $*"
  fi
}

if take o_base "$d/base"; then
  # the strobe lamp found in the lower right and the frame rate right
  if awk -v f="$(sed -n 's/^  "frame_rate": \([0-9.]*\),*$/\1/p' "$d/base.json")" \
    -v s="$(sed -n 's/^  "frame_rate_sd": \([0-9.eE+-]*\),*$/\1/p' "$d/base.json")" \
    'BEGIN { e = f - 62.1; if (e < 0) e = -e; exit !(s > 0 && e <= 3 * s && e <= 0.1) }'; then
    pass other_renderer_timed
  else
    fail other_renderer_timed "frame rate $(grep frame_rate "$d/base.json" | tr -d '\n ')"
  fi
  # measured: 0.067 / 0.145 / 0.125 degrees, 97.0 / 96.2 / 96.2 % valid
  targets other_renderer_targets $(score "$d/base.sto" "$d/base.truth.sto")
else
  fail other_renderer_timed "$(cat "$d/base.err")"
fi
# one long arm tape (0.114 / 0.168 / 0.139, 97.0 / 96.9 / 96.9)
if take o_arm1 "$d/arm1"; then
  targets other_renderer_one_arm_tape $(score "$d/arm1.sto" "$d/arm1.truth.sto")
else
  fail other_renderer_one_arm_tape "$(cat "$d/arm1.err")"
fi
# The error bars where the lens is sharp, the light frontal and the noise
# even: what the sd counts (the pixels' noise, the fit's scatter, the
# smear, the tape's cover) is what this renderer's film errs by too, the
# z-scores' sd within 0.85-1.2 per angle (0.98 / 1.07 / 1.04).  With its
# lens and side light (above) it is 1.41 / 1.16 / 1.03: a centre moved by
# the body's shading beside a tape is not counted (digitize/uncert.c).
if take o_base "$d/plain" psf=0 light=0 gain=0; then
  sc=$(score "$d/plain.sto" "$d/plain.truth.sto")
  if echo "$sc" | awk '{ for (k = 8; k <= 10; k++) if ($k < 0.85 || $k > 1.2) exit 1 }'; then
    pass other_renderer_plain_sd
  else
    fail other_renderer_plain_sd "rms, valid %, wrong, z-scores' sd: $sc"
  fi
else
  fail other_renderer_plain_sd "$(cat "$d/plain.err")"
fi
