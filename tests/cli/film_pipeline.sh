# The film pipeline end to end: kip-synth -> kip-ingest -> kip-digitize on
# the shipped sample takes and on small fresh ones, against the truth files
# (frame rate, angles, robustness).
. tests/cli/lib.sh
. tests/take_rows.sh

# Numbers out of take.json and angle errors against the truth files.

# json_num FILE KEY: a top-level number of a take manifest
json_num() {
  sed -n "s/^  \"$2\": \([-0-9.eE+]*\),*$/\1/p" "$1"
}

# angle_stats ANGLES TRUTH: prints "rms_phi rms_theta rms_psi valid rows"
# (degrees, over the frames where each angle was measured; valid = frames
# with all three angles).
angle_stats() {
  awk -F'\t' '
    FNR == 1 { file++ }
    /^endheader/ { hdr[file] = FNR + 1; next }
    hdr[file] && FNR == hdr[file] {
      for (i = 1; i <= NF; i++) col[file, $i] = i
      next
    }
    hdr[file] && FNR > hdr[file] {
      r = FNR - hdr[file] - 1
      for (k = 1; k <= 3; k++) {
        nm = k == 1 ? "phi" : k == 2 ? "theta" : "psi"
        v[file, r, k] = $(col[file, nm])
      }
      if (file == 1) rows = r + 1
    }
    END {
      for (r = 0; r < rows; r++) {
        ok = 1
        for (k = 1; k <= 3; k++) {
          if (v[1, r, k] == "nan") { ok = 0; continue }
          e = (v[1, r, k] - v[2, r, k]) * 57.29577951308232
          s[k] += e * e; n[k]++
        }
        valid += ok
      }
      for (k = 1; k <= 3; k++) printf "%.4f ", n[k] ? sqrt(s[k] / n[k]) : 99
      printf "%d %d\n", valid, rows
    }' "$1" "$2"
}

# visible_valid ANGLES TRUTH: "valid_phi valid_theta valid_psi wrong": %
# valid among the frames whose tapes (those the angle is measured from)
# are at least 70 % visible (the truth of kip-synth --visibility), and the
# frames with a valid angle more than 1 degree off.
visible_valid() {
  take_rows "$1" "$2" | awk '
    {
      bad = 0
      for (k = 1; k <= 3; k++) {
        ok = $k != "nan"
        if ($(12 + k) >= 0.7) { nv[k]++; vv[k] += ok }
        e = ($k - $(9 + k)) * 57.29577951308232
        if (ok && (e > 1 || e < -1)) bad = 1
      }
      wrong += bad
    }
    END {
      for (k = 1; k <= 3; k++) printf "%.1f ", nv[k] ? 100 * vv[k] / nv[k] : 0
      printf "%d\n", wrong
    }'
}

# within A B TOL: |A - B| <= TOL
within() {
  awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'
}
d=$KIP_TMP/film_pipeline
rm -rf "$d"
mkdir -p "$d"
S=$KIP_BIN/kip-synth I=$KIP_BIN/kip-ingest D=$KIP_BIN/kip-digitize
HZ=13.44

# Sample kip-up (62.1 frames/s), timed by the 10 s calibration clip.
if "$I" data/kipup.take.avi --strobe-hz $HZ --calibration data/strobe.calib.avi \
  -o "$d/kipup.json" 2>"$d/err"; then
  r=$(json_num "$d/kipup.json" frame_rate) sd=$(json_num "$d/kipup.json" frame_rate_sd)
  if within "$r" 62.1 0.031 && within "$r" 62.1 "$(awk -v s="$sd" 'BEGIN{print 2*s}')"; then
    pass kipup_rate_from_calibration_clip
  else
    fail kipup_rate_from_calibration_clip "rate $r sd $sd, truth 62.1"
  fi
else
  fail kipup_rate_from_calibration_clip "$(cat "$d/err")"
fi
if "$D" "$d/kipup.json" -o "$d/kipup.angles.sto" --overlay "$d/kipup.pdf" \
  --every 20 2>"$d/err"; then
  set -- $(angle_stats "$d/kipup.angles.sto" data/kipup.take.truth.sto)
  if awk -v a="$1" -v b="$2" -v c="$3" 'BEGIN { exit !(a <= 0.3 && b <= 0.3 && c <= 0.3) }'; then
    pass kipup_angles_rms_below_0.3_deg
  else
    fail kipup_angles_rms_below_0.3_deg "rms phi $1 theta $2 psi $3 deg"
  fi
  # At the end of the kip the arm folds along the torso.  The torso tape
  # runs beside the shoulder-hip line, toward the back (scene.ini's
  # torso_tape_offset), so the arm hides it only in the few frames where
  # the torso swings past the arm line to the back.  The targets: at least
  # 95 % of every frame the truth has valid, and of the frames whose tapes
  # are at least 70 % visible for each angle (the truth's visibility from
  # the same take rendered again, byte for byte), and no valid angle more
  # than 1 degree off.
  frames=$(awk '/^endheader/ { h = NR } END { print NR - h - 1 }' data/kipup.take.truth.sto)
  "$S" data/kipup.sto --scene data/scene.ini --visibility -o "$d/vis.avi" \
    2>/dev/null
  set -- $4 $5 $(visible_valid "$d/kipup.angles.sto" "$d/vis.truth.sto")
  if cmp -s "$d/vis.avi" data/kipup.take.avi && [ "$2" -eq "$frames" ] &&
    [ "$1" -ge $(( (95 * frames + 99) / 100 )) ] &&
    awk -v p="$3" -v q="$4" -v r="$5" -v w="$6" \
      'BEGIN { exit !(p >= 95 && q >= 95 && r >= 95 && w == 0) }'; then
    pass kipup_valid_frames
  else
    fail kipup_valid_frames "$1 of $2 frames valid; of the visible $3 $4 $5 %; $6 frames > 1 deg"
  fi
  if head -c 4 "$d/kipup.pdf" | grep -q '%PDF' &&
    grep -q '^reason_codes=0 ok; 1 tape hidden' "$d/kipup.angles.sto" &&
    head -30 "$d/kipup.angles.sto" | grep -q "^time	phi	theta	psi	phi_sd	theta_sd	psi_sd	phi_px	phi_resid"; then
    pass kipup_overlay_and_columns
  else
    fail kipup_overlay_and_columns "no PDF overlay or missing columns"
  fi
  # The take's last torso lines miss the shoulder as the others do not
  # (the arm in front covers the tape's shoulder end at a slant, and
  # what is left leans): refitted through the shoulder (the trace's
  # pivoted column), theta is within its sd of the truth.  As fitted,
  # it was 0.22-0.52 degrees off at sds of 0.13-0.22 (z-scores' RMS 2.3).
  KIP_DIGITIZE_TRACE="$d/kipup.trace" "$D" "$d/kipup.json" \
    -o "$d/kipup.pivot.sto" 2>"$d/err"
  set -- $(awk -F'\t' '
    FNR == 1 { file++ }
    file == 1 { # the trace: space-separated, its header names the columns
      nt = split($0, t, " ")
      if (FNR == 1) for (i = 1; i <= nt; i++) tc[t[i]] = i
      else if (t[tc["link"]] == 1 && t[tc["pivoted"]] == 1) piv[t[tc["frame"]]] = 1
      next }
    /^endheader/ { hdr[file] = FNR + 1; next }
    hdr[file] && FNR == hdr[file] { for (i = 1; i <= NF; i++) col[file, $i] = i; next }
    hdr[file] && FNR > hdr[file] {
      r = FNR - hdr[file] - 1
      v[file, r] = $(col[file, "theta"]); sd[file, r] = $(col[file, "theta_sd"])
    }
    END {
      for (r in piv)
        if (v[2, r] != "nan") { z = (v[2, r] - v[3, r]) / sd[2, r]; s += z * z; n++ }
      printf "%d %.3f\n", n, n ? sqrt(s / n) : 99
    }' "$d/kipup.trace" "$d/kipup.pivot.sto" data/kipup.take.truth.sto)
  if [ "$1" -ge 3 ] && awk -v z="$2" 'BEGIN { exit !(z <= 1.5) }'; then
    pass kipup_torso_refitted_through_shoulder
  else
    fail kipup_torso_refitted_through_shoulder "$1 torso lines refitted, theta z-scores' RMS $2"
  fi
else
  fail kipup_angles_rms_below_0.3_deg "$(cat "$d/err")"
fi

# Sample swing (32 frames/s), timed by the flashes inside the take.
if "$I" data/swing.take.avi --strobe-hz $HZ -o "$d/swing.json" 2>"$d/err" &&
  "$D" "$d/swing.json" -o "$d/swing.angles.sto" 2>>"$d/err"; then
  r=$(json_num "$d/swing.json" frame_rate) sd=$(json_num "$d/swing.json" frame_rate_sd)
  if within "$r" 32 0.064 && within "$r" 32 "$(awk -v s="$sd" 'BEGIN{print 2*s}')"; then
    pass swing_rate_from_own_flashes
  else
    fail swing_rate_from_own_flashes "rate $r sd $sd, truth 32"
  fi
  set -- $(angle_stats "$d/swing.angles.sto" data/swing.take.truth.sto)
  if awk -v a="$1" -v b="$2" -v c="$3" -v v="$4" -v n="$5" \
    'BEGIN { exit !(a <= 0.3 && b <= 0.3 && c <= 0.3 && v >= 0.95 * n) }'; then
    pass swing_angles
  else
    fail swing_angles "rms phi $1 theta $2 psi $3 deg, $4 of $5 valid"
  fi
else
  fail swing_rate_from_own_flashes "$(cat "$d/err")"
fi

# Calibration clips at both speeds: within 0.05 % of the truth.
for fr in 32 62.1; do
  if "$S" --lamp-only --duration 10 --scene data/scene.ini --frame-rate $fr \
    --seed 5 -o "$d/c$fr.avi" 2>"$d/err" &&
    "$I" "$d/c$fr.avi" --strobe-hz $HZ -o "$d/c$fr.json" 2>>"$d/err"; then
    r=$(json_num "$d/c$fr.json" frame_rate)
    if within "$r" $fr "$(awk -v f=$fr 'BEGIN{print 5e-4*f}')"; then
      pass "calibration_clip_$fr"
    else
      fail "calibration_clip_$fr" "rate $r"
    fi
  else
    fail "calibration_clip_$fr" "$(cat "$d/err")"
  fi
done

# A tape covered for 10 frames: NaN with the reason there (hidden, or
# merged where the arm's window crosses the stretch the torso tape would
# be in, so that what is left of it cannot be told from the arm's pixels),
# the legs NaN for want of their hip, and values right after.
if "$S" data/kipup.sto --scene data/scene.ini --duration 1.2 \
  --hide torso,20,10 -o "$d/hide.avi" 2>"$d/err" &&
  "$I" "$d/hide.avi" --strobe-hz $HZ --calibration data/strobe.calib.avi \
    -o "$d/hide.json" 2>>"$d/err" &&
  "$D" "$d/hide.json" -o "$d/hide.angles.sto" 2>>"$d/err"; then
  bad=$(awk -F'\t' '/^endheader/ { h = NR + 1; next }
    h && NR > h { j = NR - h - 1
      if (j >= 20 && j < 30 && !($3 == "nan" && ($15 == 1 || $15 == 2) && $16 == 5)) print j
      if ((j < 20 || j >= 30) && $3 == "nan") print j }' "$d/hide.angles.sto")
  set -- $(angle_stats "$d/hide.angles.sto" "$d/hide.truth.sto")
  if [ -z "$bad" ] && awk -v b="$2" -v c="$3" 'BEGIN { exit !(b <= 0.3 && c <= 0.3) }'; then
    pass hidden_tape_nan_with_reason
  else
    fail hidden_tape_nan_with_reason "frames $bad; rms theta $2 psi $3"
  fi
else
  fail hidden_tape_nan_with_reason "$(cat "$d/err")"
fi

# Same seed, same take; another seed, another take.
"$S" data/swing.sto --scene data/scene.ini --duration 0.5 -o "$d/a.avi" --seed 3
"$S" data/swing.sto --scene data/scene.ini --duration 0.5 -o "$d/b.avi" --seed 3
"$S" data/swing.sto --scene data/scene.ini --duration 0.5 -o "$d/c.avi" --seed 4
if cmp -s "$d/a.avi" "$d/b.avi" &&
  [ "$(grep -v -e '^command=' -e '^video=' "$d/a.truth.sto")" = \
    "$(grep -v -e '^command=' -e '^video=' "$d/b.truth.sto")" ] &&
  ! cmp -s "$d/a.avi" "$d/c.avi"; then
  pass synth_deterministic
else
  fail synth_deterministic "takes differ for one seed or agree for two"
fi

# A PNG sequence at 62.1 frames/s: ingested from its directory.
if "$S" data/kipup.sto --scene data/scene.ini --duration 1.6 \
  -o "$d/seq/%04d.png" 2>"$d/err" &&
  "$I" "$d/seq" --strobe-hz $HZ -o "$d/seq.json" 2>>"$d/err" &&
  "$D" "$d/seq.json" -o "$d/seq.angles.sto" 2>>"$d/err"; then
  r=$(json_num "$d/seq.json" frame_rate)
  set -- $(angle_stats "$d/seq.angles.sto" "$d/seq.truth.sto")
  if within "$r" 62.1 0.124 && [ "$4" -ge $(($5 * 95 / 100)) ] &&
    awk -v a="$1" -v b="$2" -v c="$3" 'BEGIN { exit !(a <= 0.3 && b <= 0.3 && c <= 0.3) }'; then
    pass png_sequence_take
  else
    fail png_sequence_take "rate $r; rms $1 $2 $3; $4 of $5 valid"
  fi
else
  fail png_sequence_take "$(cat "$d/err")"
fi

# Static rods at known angles: the calibration mode's angle sd.
if "$S" --rods 10,-35,60,-80 --duration 1 --scene data/scene.ini \
  -o "$d/rods.avi" 2>"$d/err" &&
  "$I" "$d/rods.avi" --strobe-hz $HZ -o "$d/rods.json" 2>>"$d/err" &&
  "$D" calibrate "$d/rods.json" --rods 10,-35,60,-80 -o "$d/rods.ini" \
    >"$d/rods.txt" 2>>"$d/err"; then
  sdd=$(sed -n 's/^angle_sd_deg = \([0-9.e-]*\).*/\1/p' "$d/rods.ini")
  if [ -n "$sdd" ] && awk -v s="$sdd" 'BEGIN { exit !(s < 0.3) }'; then
    pass rods_calibration
  else
    fail rods_calibration "angle_sd_deg '$sdd'"
  fi
else
  fail rods_calibration "$(cat "$d/err")"
fi

# A frame kip-ingest flagged is not measured (reason 4).
if [ -f "$d/swing.json" ] &&
  sed 's/"flagged_frames": \[\]/"flagged_frames": [10]/' "$d/swing.json" >"$d/flag.json" &&
  "$D" "$d/flag.json" -o "$d/flag.angles.sto" 2>"$d/err"; then
  row=$(awk -F'\t' '/^endheader/ { h = NR + 1; next } h && NR == h + 11 { print $2, $14, $15, $16 }' \
    "$d/flag.angles.sto")
  if [ "$row" = "nan 4 4 4" ]; then
    pass flagged_frame_not_measured
  else
    fail flagged_frame_not_measured "frame 10: '$row'"
  fi
else
  fail flagged_frame_not_measured "$(cat "$d/err" 2>/dev/null)"
fi

# The lamp on a noisy take (sensor noise of sd 9 grey levels; the lamp a
# 14 px disk at 255 against 60), and on one whose shutter is open a third
# of the frame period (a third of the flashes fall in an exposure): found
# by itself, and the take timed within 2 sd and 0.3 % of the truth.
sed 's/^noise_sigma = .*/noise_sigma = 9/; s/^radius = 5/radius = 7/; s/^off = 70/off = 60/; s/^on = 250/on = 255/' \
  data/scene.ini >"$d/noisy.ini"
sed 's/^shutter = .*/shutter = 0.33/' data/scene.ini >"$d/third.ini"
# And at 200 frames/s with the shutter open 0.2 (a millisecond, twice the
# flash): most flashes caught in part, at levels spread from the dark
# one to the whole flash's (this seed's take was refused, "no strobe lamp
# found", while the lamp's level was the median of its flashes').
sed 's/^shutter = .*/shutter = 0.2/; s/^frame_rate = .*/frame_rate = 200/' \
  data/scene.ini >"$d/short.ini"
for sc in noisy:7:62.1 third:7:62.1 short:2:200; do
  rate=${sc##*:} seed=${sc#*:} sc=${sc%%:*}
  seed=${seed%%:*}
  if "$S" data/kipup.sto --scene "$d/$sc.ini" --duration 2 --seed "$seed" \
    -o "$d/lamp_$sc.avi" 2>"$d/err" &&
    "$I" "$d/lamp_$sc.avi" --strobe-hz $HZ -o "$d/lamp_$sc.json" 2>>"$d/err"; then
    r=$(json_num "$d/lamp_$sc.json" frame_rate) sd=$(json_num "$d/lamp_$sc.json" frame_rate_sd)
    if within "$r" "$rate" "$(awk -v s="$sd" 'BEGIN{print 2*s}')" &&
      within "$r" "$rate" "$(awk -v r="$rate" 'BEGIN{print 0.003*r}')"; then
      pass "lamp_found_$sc"
    else
      fail "lamp_found_$sc" "rate $r sd $sd, truth $rate"
    fi
  else
    fail "lamp_found_$sc" "$(cat "$d/err")"
  fi
done
