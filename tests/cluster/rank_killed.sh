#!/bin/bash
# A rank of a distributed sweep, or of a tune whose scenarios are shared (the 5th argument: sweep
# or tune), killed in the middle (the last rank the launcher started, a worker as a rule), in a
# `derrick launch`: the launch exits 1 with a message naming the signal (a plain mpirun would exit
# 137, 128 + 9), and no output folder is written (rank 0 writes only at the end, atomically; mpirun
# stops the others with SIGTERM, on which each removes its staging folders).
set -u
bin=$1; flags=$2; work=$3; kind=${4:-sweep}
rm -rf "$work"; mkdir -p "$work/tmp"
# The ranks' scratch folders (a sweep's cases) go under $work: the killed rank cannot remove its own
# (nothing runs after SIGKILL), and it must not be left in the machine's /tmp.
export TMPDIR="$work/tmp"
# Runs of several seconds, so that the kill lands while they run.
if [[ $kind == tune ]]; then
  job=(tune examples/tune_robust_cpid.toml --set tune.max_iterations=100)
else
  job=(simulate examples/sweep_prototype_pi.toml --set simulation.duration=3000 --set simulation.log_interval=1.0)
fi
options=()
for f in $flags; do options+=("--launcher-option=$f"); done
"$bin" launch --ranks 3 --launcher mpirun "${options[@]}" "${job[@]}" --out "$work/out" --quiet --plots none \
  > "$work/log" 2>&1 &
launch=$!
victim=""
for _ in $(seq 1 100); do
  # derrick launch -> mpirun -> the ranks.
  mpirun_pid=$(pgrep -P "$launch" | head -1)
  [[ -n "$mpirun_pid" ]] && victim=$(pgrep -P "$mpirun_pid" -f "derrick" | tail -1)
  [[ -n "$victim" ]] && break
  sleep 0.1
done
if [[ -z "$victim" ]]; then echo "no rank found to kill"; kill "$launch"; cat "$work/log"; exit 1; fi
sleep 1
kill -9 "$victim"
wait "$launch"
code=$?
if [[ $code -ne 1 ]]; then echo "derrick launch exited $code after a rank was killed, expected 1"; cat "$work/log"; exit 1; fi
if ! grep -q "a rank died of signal 9" "$work/log"; then echo "no message naming the killed rank's signal"; cat "$work/log"; exit 1; fi
if [[ -e "$work/out" ]]; then echo "an output folder was written: $work/out"; exit 1; fi
leftovers=$(find "$work" -mindepth 1 -maxdepth 1 -name 'out.*')
if [[ -n "$leftovers" ]]; then echo "staging folders were left: $leftovers"; exit 1; fi
# The ranks stopped with SIGTERM removed their scratch; only the killed rank's may remain.
scratch=$(find "$work/tmp" -mindepth 1 -maxdepth 1 -name 'derrick-sweep-*' | wc -l)
if (( scratch > 1 )); then echo "$scratch scratch folders were left in TMPDIR (at most the killed rank's)"; ls "$work/tmp"; exit 1; fi
echo "$kind: killed rank $victim: derrick launch exited 1 ($(grep 'a rank died' "$work/log")), nothing written"
rm -rf "$work"
