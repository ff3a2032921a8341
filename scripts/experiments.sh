#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Runs the paper's core experiment on the test media and writes tables and
# plots to out/experiments/ (a few minutes on 2 cores), then the main
# methods and the coarse-to-fine learning rule ("learn") at 16^3 and 64^3
# grids to out/experiments/res16/ and res64/ (1024 rays, ~3 minutes more),
# and residual ratio tracking over the learned control beside ratio tracking
# to out/experiments/residual/ (1024 rays x 256 passes, ~1.5 minutes more).
#   scripts/experiments.sh [pnt-experiments options, e.g. --rays 4096 --passes 128]
#   scripts/experiments.sh --long [options]
#       the two long configurations instead (~4-5 minutes on 2 cores), to
#       show where progressive meets the oracle:
#       out/experiments/long/       512 rays x 4096 passes, the main methods
#                                   (more passes for the same evaluations);
#       out/experiments/long-wide/  4096 rays x 2048 passes, oracle, prog,
#                                   prog-probe, default (the default passes, 8x
#                                   more rays).
# Builds build/experiments (Release) if needed; plots with Debian's
# matplotlib (/usr/bin/python3).
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/experiments
long=0
if [ "${1:-}" = "--long" ]; then
  shift
  long=1
fi
mkdir -p "$build"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPNT_BUILD_TESTS=OFF > "$build.configure.log" 2>&1 ||
    { cat "$build.configure.log"; exit 1; }
fi
cmake --build "$build" -j 2 --target pnt-experiments pnt-experiments-residual

# run OUT [pnt-experiments options]: tables to OUT/tables.txt, then the plots
run() {
  local out=$1
  shift
  mkdir -p "$out"
  "$build/bench/pnt-experiments" --out "$out" "$@" | tee "$out/tables.txt"
  /usr/bin/python3 bench/experiments/plot_experiments.py "$out"
}
if [ "$long" = 1 ]; then
  run out/experiments/long --rays 512 --passes 4096 \
    --methods oracle,conserv,prog,prog-adapt,prog-probe,prog-adapt-probe,default "$@"
  run out/experiments/long-wide --rays 4096 --passes 2048 --methods oracle,prog,prog-probe,default "$@"
else
  run out/experiments "$@"
  # finer grids: the per-cell discovery of "default" grows with the cells,
  # "learn" (discovery per ray, inferred cells) does not
  for res in 16 64; do
    run out/experiments/res$res --res $res --rays 1024 --methods oracle,prog,prog-probe,default,learn "$@"
  done
  # residual ratio tracking over the learned control beside ratio tracking,
  # standard and hard media (~1.5 min; its own options, not "$@")
  mkdir -p out/experiments/residual
  "$build/bench/pnt-experiments-residual" --out out/experiments/residual |
    tee out/experiments/residual/tables.txt
fi
