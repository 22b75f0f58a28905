# kip-digitize review, for real: its window on a virtual display (Xvfb),
# driven by xdotool as a person would drive it.  A take whose torso tape is
# covered in frames 20-29 is digitized; review shows those frames; the
# torso tape's two ends are clicked in frames 20 and 21 where the truth puts
# them (from the truth's angles and the scene's geometry, independently of
# the digitizer), the torso is rejected in frame 22, and the window is
# quit.  The corrections file must hold exactly those three corrections,
# and --corrections must turn them into angles that agree with the truth
# (reason 6), the rest of the take as it was.
. tests/cli/lib.sh
d=$KIP_TMP/film_review
rm -rf "$d"
mkdir -p "$d"
S=$KIP_BIN/kip-synth I=$KIP_BIN/kip-ingest D=$KIP_BIN/kip-digitize
HZ=13.44 ZOOM=3

if ! command -v Xvfb >/dev/null || ! command -v xdotool >/dev/null; then
  fail review_window "Xvfb and xdotool are needed (scripts/install-deps.sh)"
  exit 0
fi

# The take, timed by the calibration clip, and its angles.
"$S" data/kipup.sto --scene data/scene.ini --duration 1.2 --hide torso,20,10 \
  -o "$d/hide.avi" 2>"$d/err" &&
  "$I" "$d/hide.avi" --strobe-hz $HZ --calibration data/strobe.calib.avi \
    -o "$d/hide.json" 2>>"$d/err" &&
  "$D" "$d/hide.json" -o "$d/hide.sto" 2>>"$d/err" &&
  "$I" subject data/subject.ini -o "$d/model.ini" >/dev/null 2>>"$d/err"
if [ $? -ne 0 ]; then
  fail review_window "$(cat "$d/err")"
  exit 0
fi

# cell FILE ROW COLUMN: a cell of a .sto file (ROW from 0)
cell() {
  awk -F'\t' -v r="$2" -v c="$3" '/^endheader/ { h = NR + 1; next }
    h && NR == h { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
    h && NR == h + 1 + r { print $k }' "$1"
}

# ends FRAME: the torso tape's two ends in the image (px), from the truth's
# phi and theta and the scene: bar (168, 68), 74 px/m, the camera rolled
# 2.5 degrees, the tape 0.068 m toward the back of the shoulder-hip line,
# from 0.10 to 0.90 of the torso (docs/formats.md §6.7; synth/body.c).
l1=$(sed -n 's/^l1 *= *\([0-9.e-]*\).*/\1/p' "$d/model.ini")
l2=$(sed -n 's/^l2 *= *\([0-9.e-]*\).*/\1/p' "$d/model.ini")
ends() {
  awk -v phi="$(cell "$d/hide.truth.sto" "$1" phi)" \
    -v th="$(cell "$d/hide.truth.sto" "$1" theta)" -v l1="$l1" -v l2="$l2" \
    -v z=$ZOOM 'function img(X, Y) {
        xr = cos(roll) * X - sin(roll) * Y; yr = sin(roll) * X + cos(roll) * Y
        px = 168 + 74 * xr; py = 68 - 74 * yr }
      BEGIN {
        roll = 2.5 * atan2(1, 1) / 45
        sx = l1 * sin(phi); sy = -l1 * cos(phi)
        ux = sin(phi + th); uy = -cos(phi + th); bx = uy; by = -ux
        ox = sx + 0.068 * bx; oy = sy + 0.068 * by
        img(ox + 0.10 * l2 * ux, oy + 0.10 * l2 * uy); x1 = px; y1 = py
        img(ox + 0.90 * l2 * ux, oy + 0.90 * l2 * uy); x2 = px; y2 = py
        # the window shows the frame at the zoom from its top-left corner
        printf "%.3f %.3f %.3f %.3f %d %d %d %d\n", x1, y1, x2, y2,
          int(z * x1), int(z * y1), int(z * x2), int(z * y2) }'
}

first=$(awk -F'\t' '/^endheader/ { h = NR + 1; next } h && NR > h {
  j = NR - h - 1; for (i = 14; i <= 16; i++) if ($i >= 1 && $i <= 4) { print j; exit } }' "$d/hide.sto")
if [ "$first" != 20 ]; then
  fail review_window "the first flagged frame is '$first', not 20"
  exit 0
fi

# The virtual display and the window.
disp=:$((70 + $$ % 20))
Xvfb "$disp" -screen 0 1600x1200x24 -nolisten tcp >"$d/xvfb.log" 2>&1 &
xpid=$!
trap 'kill $xpid 2>/dev/null' EXIT
i=0
while ! DISPLAY=$disp xdotool getdisplaygeometry >/dev/null 2>&1; do
  i=$((i + 1))
  [ $i -gt 100 ] && break
  sleep 0.1
done
DISPLAY=$disp "$D" review "$d/hide.json" "$d/hide.sto" --zoom $ZOOM \
  -v >"$d/review.out" 2>"$d/review.err" &
rpid=$!
win=$(DISPLAY=$disp timeout 30 xdotool search --sync --onlyvisible \
  --name "kip-digitize review" 2>/dev/null | head -1)
act() { # xdotool arguments..., then a pause for the window to answer
  DISPLAY=$disp xdotool "$@"
  sleep 0.4
}
if [ -n "$win" ]; then
  sleep 0.5
  set -- $(ends 20)
  e20="$1 $2 $3 $4"
  act mousemove --window "$win" "$5" "$6" click 1
  act mousemove --window "$win" "$7" "$8" click 1
  act key --window "$win" n
  set -- $(ends 21)
  e21="$1 $2 $3 $4"
  act mousemove --window "$win" "$5" "$6" click 1
  act mousemove --window "$win" "$7" "$8" click 1
  act key --window "$win" n
  act key --window "$win" r
  act key --window "$win" q
fi
i=0
while kill -0 $rpid 2>/dev/null && [ $i -lt 100 ]; do
  sleep 0.1
  i=$((i + 1))
done
kill $rpid 2>/dev/null
wait $rpid
rc=$?
kill $xpid 2>/dev/null
wait $xpid 2>/dev/null
trap - EXIT

corr=$d/hide.corrections.tsv
if [ -z "$win" ]; then
  fail review_window "no window appeared: $(head -3 "$d/review.err")"
elif [ $rc -ne 0 ]; then
  fail review_window "review exited $rc: $(tail -1 "$d/review.err")"
elif ! grep -q "corrections in $corr" "$d/review.out"; then
  fail review_window "no summary: $(cat "$d/review.out")"
else
  pass review_window
fi

# The file: three corrections, the clicked ends within a pixel of the
# truth's (the clicks land on whole pixels of a 3x view).
near() { # "x1 y1 x2 y2" FRAME: the file's ends for FRAME near them
  awk -F'\t' -v f="$2" -v e="$1" 'BEGIN { split(e, t, " ") }
    $1 == f && $2 == "torso" { ok = 1
      for (i = 1; i <= 4; i++) { d = $(i + 2) - t[i]; if (d < -1 || d > 1) ok = 0 }
      print ok ? "yes" : "no"; found = 1 }
    END { if (!found) print "missing" }' "$corr"
}
rows=$(grep -vc '^#\|^frame' "$corr" 2>/dev/null)
if [ "$rows" = 3 ] && [ "$(near "$e20" 20)" = yes ] &&
  [ "$(near "$e21" 21)" = yes ] &&
  grep -q "^22	torso	nan	nan	nan	nan$" "$corr"; then
  pass review_corrections_file
else
  fail review_corrections_file "$rows rows; $(tr '\t\n' ' |' <"$corr" 2>/dev/null)"
fi

# Applied: theta in frames 20 and 21 from the clicks (reason 6) within half
# a degree of the truth, with the clicks' sd; frame 22 rejected (theta nan,
# reason 6; psi, measured from the torso, reason 5); psi in 20 and 21
# measured again from the torso given by hand.
if "$D" "$d/hide.json" --corrections "$corr" -o "$d/fixed.sto" \
  --overlay "$d/fixed.pdf" --every 20 2>"$d/err"; then
  bad=""
  for j in 20 21; do
    th=$(cell "$d/fixed.sto" $j theta) tt=$(cell "$d/hide.truth.sto" $j theta)
    [ "$(cell "$d/fixed.sto" $j theta_reason)" = 6 ] || bad="$bad $j:reason"
    awk -v a="$th" -v b="$tt" -v s="$(cell "$d/fixed.sto" $j theta_sd)" \
      'BEGIN { e = (a - b) * 57.29577951308232; if (e < 0) e = -e
               exit !(e <= 0.5 && s > 0 && s < 0.1) }' || bad="$bad $j:theta=$th,$tt"
    ps=$(cell "$d/fixed.sto" $j psi) pt=$(cell "$d/hide.truth.sto" $j psi)
    awk -v a="$ps" -v b="$pt" 'BEGIN { e = (a - b) * 57.29577951308232
      if (e < 0) e = -e; exit !(a != "nan" && e <= 1) }' || bad="$bad $j:psi=$ps,$pt"
  done
  [ "$(cell "$d/fixed.sto" 22 theta)" = nan ] &&
    [ "$(cell "$d/fixed.sto" 22 theta_reason)" = 6 ] &&
    [ "$(cell "$d/fixed.sto" 22 psi_reason)" = 5 ] || bad="$bad 22"
  [ "$(cell "$d/fixed.sto" 5 theta)" = "$(cell "$d/hide.sto" 5 theta)" ] ||
    bad="$bad 5:changed"
  head -c 4 "$d/fixed.pdf" | grep -q '%PDF' || bad="$bad overlay"
  if [ -z "$bad" ]; then
    pass review_corrections_applied
  else
    fail review_corrections_applied "frames$bad"
  fi
else
  fail review_corrections_applied "$(cat "$d/err")"
fi
