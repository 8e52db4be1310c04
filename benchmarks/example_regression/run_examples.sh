#!/bin/bash
# Runs every job of examples/ with one `derrick` binary into OUT/<example>/ (no plots), and writes
# OUT/exit.txt: example, subcommand, exit code, wall seconds. Together with compare_summaries.py it
# checks that a change moved no result: run it with the binary before and after, then compare.
#   benchmarks/example_regression/run_examples.sh BINARY OUT
# Run from the repository root (the examples name their data relative to it).
set -u
bin=$1; out=$2
mkdir -p "$out"; : > "$out/exit.txt"
for job in examples/*.toml; do
  name=$(basename "$job" .toml)
  case $name in
    identify_*|cascaded_tanks) sub=identify ;;
    forge_rop_fit) sub=fit-rop ;;
    optimize_*) sub=optimize ;;
    tune_*) sub=tune ;;
    observer_orders) sub=observers ;;
    *) sub=simulate ;;
  esac
  rm -rf "${out:?}/$name"
  start=$(date +%s.%N)
  timeout 900 "$bin" "$sub" "$job" --out "$out/$name" --quiet --plots none > "$out/$name.log" 2>&1
  code=$?
  echo "$name $sub $code $(echo "$(date +%s.%N) - $start" | bc)" >> "$out/exit.txt"
done
