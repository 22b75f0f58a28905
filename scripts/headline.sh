#!/bin/sh
# The headline figures of the demo, read from the outputs' headers.
# Usage: headline.sh SWING.validate.sto KIPUP.validate.sto KIPUP.restarts.sto
# (the film's files, the rods' calibration and the minimum-time solutions
# are read from the same directory when they are there).
meta() { sed -n "s/^$2=//p" "$1" | head -1; }
deg() { awk -v r="$1" 'BEGIN { printf "%.2f deg", r * 180 / 3.14159265358979 }'; }
echo
echo "Headline figures"
d=$(dirname "$1")
# The sample take is synthetic: kip-synth rendered it (its truth file lies
# beside the video), so its figures are not called film.
take="the film's"
if [ -f data/kipup.take.truth.sto ] && [ -f "$d/kipup.take.json" ] &&
  grep -q '"video": *"data/kipup.take.avi"' "$d/kipup.take.json"; then
  take="the synthetic take's"
  echo "  (the sample takes are synthetic: rendered by kip-synth from the simulated data/kipup.sto and data/swing.sto)"
fi
if [ -f "$d/kipup.take.json" ]; then
  awk -F'[:,]' '/"frame_rate"/ {r=$2} /"frame_rate_sd"/ {s=$2}
    END { printf "  frame rate (strobe clip): %.4f +- %.4f frames/s\n", r, s }' "$d/kipup.take.json"
fi
if [ -f "$d/rods.calib.ini" ]; then
  echo "  digitizing sigma (static rods): $(sed -n 's/^angle_sd_deg *= *\([^ ]*\).*/\1/p' "$d/rods.calib.ini") deg (kip-smooth's floor for the claimed sd, widened where the residuals show more)"
fi
if [ -f "$d/kipup.film.validate.sto" ]; then
  segs=$(sed -n 's/^seg[0-9]*=.* rms=\([^ ]*\) .*/\1/p' "$d/kipup.film.validate.sto" |
    awk '{ printf "%s%.2f", (NR > 1 ? ", " : ""), $1 * 57.2958 }')
  echo "  validation RMS, $take kip-up (smoothed): $(deg "$(meta "$d/kipup.film.validate.sto" rms_all)"); per segment $segs deg"
  echo "    (the last segment runs past the frames where the torso tape is hidden)"
  echo "    verdict: $(meta "$d/kipup.film.validate.sto" verdict)"
fi
if [ -f "$d/swing.film.validate.sto" ]; then
  echo "  validation, $take swing (one integration): RMS $(deg "$(meta "$d/swing.film.validate.sto" rms_all)")"
  echo "    verdict: $(meta "$d/swing.film.validate.sto" verdict)"
fi
echo "  validation RMS, simulated swing (one integration):  $(deg "$(meta "$1" rms_all)")"
echo "  validation RMS, simulated kip-up (one integration): $(deg "$(meta "$2" rms_all)")"
echo "  validation RMS, simulated kip-up ($(meta "$3" segments) segments, restarts): $(deg "$(meta "$3" rms_all)")"
# Each solution with its largest joint-stop spring torque, flagged above
# 200 ft-lb (about the strongest voluntary torque: a spring used as a
# catapult, which no joint can be).
for m in sd2 sd3 direct stops200; do
  f=$(dirname "$1")/mintime.$m.sto
  [ -f "$f" ] || continue
  tq=$(meta "$f" stop_torque_max_ftlb | awk '{print $1}')
  flag=$(awk -v t="$tq" 'BEGIN { if (t > 200.05) print ", OVER 200 ft-lb: no body can" }')
  echo "  minimum time, $m: $(meta "$f" tf) s vs 2.16 s (the thesis's film), terminal error $(meta "$f" terminal_error) (replayed: $(meta "$f" replay_terminal_error)); largest stop torque $tq ft-lb$flag"
  [ -n "$(meta "$f" starts_spread)" ] && echo "    starts: $(meta "$f" starts); $(meta "$f" starts_spread)"
done
echo "  simulated sample kip-up duration: $(awk '/^endheader/ {h=1; next} h && NF {t=$1} END {print t}' data/kipup.sto) s (the thesis subject's fastest on film: 2.16 s)"
