#!/bin/sh
# Install the Debian packages kipup needs.  `--check` only reports whether
# anything is missing (exit 1 if so).  Called by make and .ci/run; as root it
# installs, otherwise it names what to install.
set -eu
# clang and its runtimes (libFuzzer, ASan, UBSan): make fuzz.  Debian 12's
# clang is 14, whose compiler-rt is libclang-rt-14-dev.  inih and jansson
# parse the INI files and take.json (lib/kip_ini.c, lib/kip_json.c).
# help2man makes the man pages from --help (make install); man-db's man
# renders them in the install test.  libpango1.0-dev: the plots set their
# labels (symbols, subscripts, units) with Pango through pangocairo.  xvfb and xdotool: the test of
# kip-digitize review drives its window (OpenCV's highgui, the Qt 5 build
# libopencv-dev brings) on a virtual display with clicks and keys.
PACKAGES="build-essential pkg-config libsundials-dev libgsl-dev libcairo2-dev
libopencv-dev coinor-libipopt-dev poppler-utils valgrind clang-format
clang libclang-rt-14-dev libinih-dev libjansson-dev help2man man-db xvfb
xdotool libpango1.0-dev"

missing=""
for p in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  exit 0
fi
if [ "${1:-}" = "--check" ]; then
  echo "missing Debian packages:$missing" >&2
  exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing Debian packages:$missing" >&2
  echo "install-deps: run as root: sudo scripts/install-deps.sh" >&2
  exit 1
fi
echo "install-deps: installing$missing" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -q >/dev/null
# shellcheck disable=SC2086
apt-get install -y -q --no-install-recommends $missing >/dev/null
