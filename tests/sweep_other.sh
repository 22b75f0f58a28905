#!/bin/sh
# sweep_other.sh DIR SEED [N]: N (default 12) scenes for tests/other_take
# drawn at random (awk's generator seeded with SEED) into DIR/o_r_SEED_I.keys:
# image size and scale, frame rate and shutter, the lens's blur, the
# light's slant (on the tapes too, or on the body alone), noise, JPEG
# quality, tape width, one or two arm tapes, greys, roll, flicker and the
# torso tape's offset, over what real film of the study might hold.
# tests/bench_other.sh digitizes them.
dir=$1 seed=$2 n=${3:-12}
[ -n "$dir" ] && [ -n "$seed" ] || { echo "usage: sweep_other.sh DIR SEED [N]" >&2; exit 2; }
mkdir -p "$dir"
awk -v dir="$dir" -v seed="$seed" -v n="$n" 'function u(a, b) { return a + (b - a) * rand() }
  function pick(s,   p, m) { m = split(s, p, " "); return p[1 + int(m * rand())] }
  BEGIN { srand(seed)
    for (i = 1; i <= n; i++) {
      f = sprintf("%s/o_r_%d_%d.keys", dir, seed, i)
      printf "# drawn by tests/sweep_other.sh, seed %d, scene %d\n", seed, i >f
      printf "seed=%d\n", 100 * seed + i >>f
      sz = pick("0 1 2 3")
      split("320x240 480x360 640x480 1280x720", S, " "); split("74 111 148 220", P, " ")
      split("160,70 240,105 320,140 640,230", B, " ")
      printf "size=%s\nppm=%s\nbar=%s\n", S[sz + 1], P[sz + 1], B[sz + 1] >>f
      printf "fps=%s\nshutter=%.2f\n", pick("32 50 62.1 75 100 200"), u(0.2, 0.9) >>f
      light = u(0, 0.5)
      tl = rand() < 0.5 ? light : 0
      printf "psf=%.2f\nlight=%.2f\ntape_light=%.2f\n", u(0, 1), light, tl >>f
      printf "noise=%.1f\ngain=%.3f\njpeg=%d\n", u(1, 6), u(0, 0.05), int(u(50, 96)) >>f
      if (rand() < 0.5) printf "tape_px=%.1f\n", u(2, 7) >>f
      at = rand() < 0.7 ? 2 : 1
      printf "arm_tapes=%d\n", at >>f
      body = u(40, 90); wall = u(90, 180); win = wall + u(20, 60)
      if (win > 250) win = 250
      tmin = body + 90; if (tmin < 170) tmin = 170
      printf "body=%.0f\narm=%.0f\nwall=%.0f\nwindow=%.0f\ntape=%.0f\n", body, body + u(-5, 15), wall,
        win, u(tmin, 245) >>f
      printf "roll=%.1f\nflicker=%.3f\ntorso_offset=%.3f\n", u(-5, 5), u(0, 0.06), u(0.02, 0.07) >>f
      close(f)
    } }'
