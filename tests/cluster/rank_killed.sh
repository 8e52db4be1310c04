#!/bin/bash
# A rank of a distributed sweep, or of a tune whose scenarios are shared (the 5th argument: sweep
# or tune), killed in the middle (any rank: the last one the launcher started):
# the launch fails with a non-zero code (mpirun's: here 137, the killed rank's signal 128 + 9) and
# no output folder is written (rank 0 writes only at the end, atomically; the others are stopped
# by mpirun and write nothing).
set -u
bin=$1; mpirun=$2; flags=$3; work=$4; kind=${5:-sweep}
rm -rf "$work"; mkdir -p "$work"
# Runs of several seconds, so that the kill lands while they run.
if [[ $kind == tune ]]; then
  job=(tune examples/tune_robust_cpid.toml --set tune.max_iterations=100)
else
  job=(simulate examples/sweep_prototype_pi.toml --set simulation.duration=3000 --set simulation.log_interval=1.0)
fi
# shellcheck disable=SC2086
"$mpirun" $flags -np 3 "$bin" "${job[@]}" --out "$work/out" --quiet --plots none > "$work/log" 2>&1 &
launcher=$!
victim=""
for _ in $(seq 1 100); do
  # The ranks are the launcher's children; take the last one (a worker, not rank 0 as a rule).
  victim=$(pgrep -P "$launcher" -f "derrick" | tail -1)
  [[ -n "$victim" ]] && break
  sleep 0.1
done
if [[ -z "$victim" ]]; then echo "no rank found to kill"; kill "$launcher"; exit 1; fi
sleep 1
kill -9 "$victim"
wait "$launcher"
code=$?
if [[ $code -eq 0 ]]; then echo "mpirun exited 0 after a rank was killed"; cat "$work/log"; exit 1; fi
if [[ -e "$work/out" ]]; then echo "an output folder was written: $work/out"; exit 1; fi
echo "$kind: killed rank $victim: mpirun exited $code, nothing written"
rm -rf "$work"
