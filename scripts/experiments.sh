#!/usr/bin/env bash
# Runs the paper's core experiment on the test media and writes tables and
# plots to out/experiments/ (a few minutes on 2 cores).
#   scripts/experiments.sh [pnt-experiments options, e.g. --rays 4096 --passes 128]
# Builds build/experiments (Release) if needed; plots with Debian's
# matplotlib (/usr/bin/python3).
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/experiments
out=out/experiments
mkdir -p "$out"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPNT_BUILD_TESTS=OFF > "$build.configure.log" 2>&1 ||
    { cat "$build.configure.log"; exit 1; }
fi
cmake --build "$build" -j 2 --target pnt-experiments
"$build/bench/pnt-experiments" --out "$out" "$@" | tee "$out/tables.txt"
/usr/bin/python3 bench/experiments/plot_experiments.py "$out"
