#!/bin/sh
# make bench, the digitizer on film compressed as a phone or camcorder
# compresses it: every bench scene of tests/scenes written by kip-synth
# as H.264 in MP4 (libx264 at the bit rate OpenCV gives it, some 0.1
# Mbit/s at 320x240 and 62.1 frames/s: an inter-frame codec, whose
# artefacts follow the motion, beside MJPG's frame by frame) and scored
# as tests/bench_digitize.sh scores the scenes as they are (one seed each:
# set KIP_BENCH_SEEDS for more).  The same targets hold.
: "${KIP_BIN:?}"
echo "kip-digitize on the bench scenes filmed as H.264 MP4 (tests/bench_h264.sh):"
KIP_BENCH_SEEDS=${KIP_BENCH_SEEDS:-1} KIP_BENCH_VIDEO=mp4 sh tests/bench_digitize.sh
