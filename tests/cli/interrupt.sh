# Interrupted runs: SIGINT or SIGTERM while a stage is writing
# leaves no temporary and no partial output beside the target, the previous
# output untouched, and the stage dies of the signal (exit 128 + signal, as
# a shell reports it).  The stages are started through perl (part of every
# Debian system) only to give them the default SIGINT: a background job of
# a non-interactive shell starts with SIGINT ignored, and kip_outfile keeps
# an ignored signal ignored (nohup).
. tests/cli/lib.sh
d=$KIP_TMP/interrupt
rm -rf "$d"
mkdir -p "$d"

start_default() { # command... (background; pid in $!)
  perl -e '$SIG{INT} = $SIG{TERM} = $SIG{HUP} = "DEFAULT"; exec @ARGV or die "exec: $!\n"' "$@" &
}

# interrupt NAME SIGNAL TARGET TEMP_PREFIX -- COMMAND...
# TARGET holds "previous" before the run; the signal is sent once a
# temporary named TEMP_PREFIX* has appeared beside it (the stage is mid-
# write), up to three tries if the stage finishes first.
interrupt() {
  name=$1 sig=$2 target=$3 prefix=$4
  shift 5
  dir=$(dirname "$target")
  try=0
  while [ $try -lt 3 ]; do
    try=$((try + 1))
    rm -rf "$dir"
    mkdir -p "$dir"
    printf 'previous\n' >"$target"
    start_default "$@" 2>"$dir/.stderr"
    pid=$!
    seen=0 n=0
    while [ $n -lt 3000 ]; do # 30 s at most
      if ls -a "$dir" | grep -q "^$prefix"; then
        seen=1
        break
      fi
      kill -0 $pid 2>/dev/null || break
      sleep 0.01
      n=$((n + 1))
    done
    [ $seen -eq 1 ] && kill -s "$sig" $pid 2>/dev/null
    wait $pid
    rc=$?
    [ $seen -eq 1 ] && break
  done
  code=$(($(kill -l "$sig" 2>/dev/null || echo 0) + 128))
  case $sig in INT) code=130 ;; TERM) code=143 ;; HUP) code=129 ;; esac
  left=$(ls -a "$dir" | grep -v '^\.\.\?$' | grep -v '^\.stderr$' |
    grep -v "^$(basename "$target")\$" | tr '\n' ' ')
  if [ $seen -ne 1 ]; then
    fail "$name" "the stage never showed a temporary $prefix* (exit $rc)"
  elif [ $rc -ne $code ]; then
    fail "$name" "exit $rc, expected $code: $(cat "$dir/.stderr")"
  elif [ -n "$left" ]; then
    fail "$name" "left behind: $left"
  elif [ "$(cat "$target")" != previous ]; then
    fail "$name" "the previous $target was replaced"
  else
    pass "$name"
  fi
}

S=$KIP_BIN/kip-synth
# kip-synth renders for seconds with its AVI (OpenCV's writer) and its
# truth file open; the AVI's temporary is registered with kip_outfile.
interrupt synth_avi_sigint INT "$d/a/k.avi" ".k.avi." -- \
  "$S" data/kipup.sto --scene data/scene.ini -o "$d/a/k.avi"
interrupt synth_avi_sigterm TERM "$d/b/k.avi" ".k.avi." -- \
  "$S" data/kipup.sto --scene data/scene.ini -o "$d/b/k.avi"
interrupt synth_avi_sighup HUP "$d/c/k.avi" ".k.avi." -- \
  "$S" data/kipup.sto --scene data/scene.ini -o "$d/c/k.avi"
# A PNG sequence: a hidden directory of frames, removed with its files.
interrupt synth_png_sequence_sigterm TERM "$d/e/seq" ".seq." -- \
  "$S" data/kipup.sto --scene data/scene.ini -o "$d/e/seq/%04d.png"

# kip_outfile's own temporaries: a simulation written at 40 kHz (240000
# rows, 40 MB) spends about half a second in kip_sto_write.
sed 's/^rate *=.*/rate = 40000/' data/swing.program.ini >"$d/fine.ini"
interrupt simulate_sto_sigint INT "$d/s/motion.sto" ".motion.sto." -- \
  "$KIP_BIN/kip-optimize" simulate --program "$d/fine.ini" -o "$d/s/motion.sto"
interrupt simulate_sto_sigterm TERM "$d/t/motion.sto" ".motion.sto." -- \
  "$KIP_BIN/kip-optimize" simulate --program "$d/fine.ini" -o "$d/t/motion.sto"

# A signal the caller ignores stays ignored (nohup): the stage finishes.
mkdir -p "$d/n"
printf 'previous\n' >"$d/n/k.avi"
(
  trap '' HUP
  "$S" data/swing.sto --scene data/scene.ini --duration 1 -o "$d/n/k.avi" 2>"$d/n/err" &
  p=$!
  sleep 0.3
  kill -HUP $p 2>/dev/null
  wait $p
  echo $? >"$d/n/rc"
)
if [ "$(cat "$d/n/rc")" = 0 ] && [ "$(head -c 8 "$d/n/k.avi")" != previous ]; then
  pass nohup_keeps_sighup_ignored
else
  fail nohup_keeps_sighup_ignored "exit $(cat "$d/n/rc"): $(cat "$d/n/err")"
fi
