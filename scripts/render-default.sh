#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds pnt-render (Release) and renders the built-in default scene (a
# procedural cloud under a sky and a sun; no input file) into out/:
#   out/default.exr      float RGB (OpenEXR)
#   out/default.png      tone-mapped preview
#   out/default.pntgrid  the learned majorant grid (--load-grid warm-starts)
# Usage: scripts/render-default.sh [pnt-render options, e.g. --passes 256]
# Environment: PNT_BUILD_DIR (default build/render-default), PNT_JOBS.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${PNT_BUILD_DIR:-$root/build/render-default}
jobs=${PNT_JOBS:-$(nproc)}
generator=()
command -v ninja > /dev/null && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
        -DPNT_BUILD_TESTS=OFF -DPNT_BUILD_BENCH=OFF
fi
cmake --build "$build" --target pnt-render -j "$jobs"
mkdir -p "$root/out"
"$build/adapters/render/pnt-render" --default -o "$root/out/default.exr" "$@"
