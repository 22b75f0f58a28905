#!/bin/sh
# sweep_scenes.sh DIR SEED N: N kip-synth scene files drawn at random from
# the seeded generator, DIR/r_SEED_1.ini .. DIR/r_SEED_N.ini -- image size
# 320x240 to 1280x720, 50-200 frames/s, exposure 0.2-0.7, roll +-5 deg,
# noise, vignetting, JPEG 50-95, flicker, body, tape and wall greys (the
# window edge at least 25 grey levels from the wall), textured and graded
# walls, tape widths 0.02-0.06 m, one or two arm tapes, body widths, tape
# ends.  tests/bench_sweep.sh digitizes them; tests/calibrate_sd.sh
# (KIP_CALIB_SWEEP) fits the error model on one seed's and checks it on
# another's.  The same SEED draws the same scenes (awk's srand).
mkdir -p "$1"
awk -v seed="$2" -v N="$3" -v dir="$1" '
  function U(a, b) { return a + (b - a) * rand() }
  function pick(s,   n, a) { n = split(s, a, " "); return a[int(rand() * n) + 1] }
  BEGIN {
    srand(seed)
    for (k = 1; k <= N; k++) {
      f = dir "/r_" seed "_" k ".ini"
      split(pick("320x240 480x360 640x480 800x600 1280x720"), wh, "x")
      W = wh[1]; H = wh[2]
      body = int(U(40, 110)); tape = int(body + U(90, 200)); if (tape > 250) tape = 250
      left = int(U(80, 170))
      do right = int(left + U(-40, 60)); while (right - left < 25 && left - right < 25)
      if (right > 240) right = 240
      printf "# r_%s_%d: drawn by tests/sweep_scenes.sh (seed %s)\n", seed, k, seed > f
      printf "[image]\nwidth = %d\nheight = %d\npixels_per_metre = %d\n", W, H, int(W / 320 * U(62, 82)) > f
      printf "[camera]\nframe_rate = %s\nshutter = %.2f\nsubframes = 12\nroll_deg = %.1f\n", pick("50 60 62.1 75 100 120 200"), U(0.2, 0.7), U(-5, 5) > f
      printf "noise_sigma = %.1f\nvignetting = %.2f\njpeg_quality = %d\nseed = %d\nflicker = %s\n", U(0.5, 6), U(0, 0.3), int(U(50, 95)), seed * 100 + k, pick("0 0 0.02 0.05") > f
      printf "[bar]\nx = %d\ny = %d\n", int(W * U(0.45, 0.58)), int(H * U(0.22, 0.32)) > f
      printf "[background]\nleft = %d\nright = %d\nwindow_x = %d\n", left, right, int(W * U(0.25, 0.4)) > f
      printf "texture = %s\ngradient_x = %d\ngradient_y = %d\n", pick("0 0 10 20"), int(U(-30, 30)), int(U(-30, 30)) > f
      printf "[body]\ngrey = %d\ntape_grey = %d\ntape_width = %.3f\ntorso_tape_offset = %s\n", body, tape, U(0.02, 0.06), pick("0 0.03 0.068") > f
      printf "arm_tapes = %s\nwidth_scale = %.2f\ntape_caps = %s\n", pick("1 2"), U(0.75, 1.25), pick("butt round") > f
      printf "[strobe]\nx = %d\ny = %d\nradius = %d\noff = 70\non = 250\nhz = 13.44\nflash = 0.0005\n", int(W / 20), int(H / 15), int(W / 64) + 2 > f
    }
  }'
