#!/usr/bin/env bash
# Runs the paper's core experiment on the test media and writes tables and
# plots to out/experiments/ (a few minutes on 2 cores).
#   scripts/experiments.sh [pnt-experiments options, e.g. --rays 4096 --passes 128]
#   scripts/experiments.sh --long [options]
#       the long configuration instead (512 rays x 4096 passes, the main
#       methods; ~5 minutes on 2 cores) into out/experiments/long/: more
#       passes for the same evaluations, to show where progressive meets
#       the oracle.
# Builds build/experiments (Release) if needed; plots with Debian's
# matplotlib (/usr/bin/python3).
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/experiments
out=out/experiments
args=()
if [ "${1:-}" = "--long" ]; then
  shift
  out=out/experiments/long
  args=(--rays 512 --passes 4096
        --methods oracle,conserv,prog,prog-adapt,prog-probe,prog-adapt-probe)
fi
mkdir -p "$out"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPNT_BUILD_TESTS=OFF > "$build.configure.log" 2>&1 ||
    { cat "$build.configure.log"; exit 1; }
fi
cmake --build "$build" -j 2 --target pnt-experiments
"$build/bench/pnt-experiments" --out "$out" "${args[@]}" "$@" | tee "$out/tables.txt"
/usr/bin/python3 bench/experiments/plot_experiments.py "$out"
