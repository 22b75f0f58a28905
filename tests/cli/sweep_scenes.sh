# tests/sweep_scenes.sh, the random scenes of make bench
# (tests/bench_sweep.sh) and of the error model's check
# (tests/calibrate_sd.sh): a seed draws the same files every time, another
# seed other ones, and kip-synth accepts every one (a generator that wrote
# a key it does not know, or a value out of range, would leave the bench
# scoring nothing).
. tests/cli/lib.sh
d=$KIP_TMP/sweep_scenes
rm -rf "$d"
mkdir -p "$d"
sh tests/sweep_scenes.sh "$d/a" 7 12
sh tests/sweep_scenes.sh "$d/b" 7 12
sh tests/sweep_scenes.sh "$d/c" 8 12
n=$(ls "$d/a" | wc -l)
if [ "$n" -eq 12 ] && diff -r "$d/a" "$d/b" >/dev/null; then
  pass sweep_scenes_repeat
else
  fail sweep_scenes_repeat "$n files, or seed 7 drew different ones twice"
fi
same=0
for f in "$d/a"/*.ini; do
  g=$d/c/$(basename "$f" | sed 's/^r_7_/r_8_/')
  sed 1d "$f" | grep -v '^seed' >"$d/x"
  sed 1d "$g" | grep -v '^seed' >"$d/y"
  cmp -s "$d/x" "$d/y" && same=$((same + 1))
done
if [ "$same" -eq 0 ]; then
  pass sweep_scenes_seeds_differ
else
  fail sweep_scenes_seeds_differ "$same scenes the same under seeds 7 and 8"
fi
bad=
for f in "$d/a"/*.ini "$d/c"/*.ini; do
  "$KIP_BIN/kip-synth" data/kipup.sto --scene "$f" --duration 0.05 \
    -o "$d/t.avi" 2>"$d/err" || bad="$bad $(basename "$f"): $(cat "$d/err")"
done
if [ -z "$bad" ]; then
  pass sweep_scenes_render
else
  fail sweep_scenes_render "$bad"
fi
