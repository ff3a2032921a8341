#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Writes the generated scene data into OUT_DIR (never into this source tree,
# which may be read-only): uniformgrid-medium*.pbrt (32^3 densities) and
# density.nvdb (64^3 fog volume), plus a copy of the scenes, so that OUT_DIR
# renders as it is (pbrt OUT_DIR/nanovdb.pbrt). tools/verify.py reads it
# with --data OUT_DIR (its default: <verify.py --out>/data).
# pnt_pbrt_volume: built in the patched pbrt-v4 build (ninja pnt_pbrt_volume,
# at <build>/pnt/adapters/pbrt/pnt_pbrt_volume) or in pnt's own build.
# usage: generate.sh <path to pnt_pbrt_volume> <OUT_DIR>
set -e
usage="usage: generate.sh path/to/pnt_pbrt_volume OUT_DIR"
tool=${1:?$usage}
out=${2:?$usage}
here=$(dirname "$0")
if [ ! -x "$tool" ] || [ -d "$tool" ]; then
  echo "generate.sh: $tool is not an executable (build it: ninja pnt_pbrt_volume)" >&2
  exit 1
fi
mkdir -p "$out"
cp "$here"/*.pbrt "$out"/
sigma='"rgb sigma_a" [0.5 0.5 0.5] "rgb sigma_s" [3 3 3] "float scale" 1.5'
"$tool" uniformgrid 32 "$out/uniformgrid-medium.pbrt" "$sigma"
"$tool" uniformgrid 32 "$out/uniformgrid-medium-progressive.pbrt" "$sigma" \
  '"bool progressive" true "float initialmajorant" 0.01 "integer majorantres" 16'
"$tool" nanovdb 64 "$out/density.nvdb"
echo "generate.sh: wrote $out (scenes and their data)"
