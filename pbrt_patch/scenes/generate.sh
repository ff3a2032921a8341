#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Writes the generated scene data beside this script (not committed):
# uniformgrid-medium*.pbrt (32^3 densities) and density.nvdb (64^3 fog volume).
# usage: generate.sh <path to pnt_pbrt_volume>
set -e
tool=${1:?usage: generate.sh path/to/pnt_pbrt_volume}
here=$(dirname "$0")
sigma='"rgb sigma_a" [0.5 0.5 0.5] "rgb sigma_s" [3 3 3] "float scale" 1.5'
"$tool" uniformgrid 32 "$here/uniformgrid-medium.pbrt" "$sigma"
"$tool" uniformgrid 32 "$here/uniformgrid-medium-progressive.pbrt" "$sigma" \
  '"bool progressive" true "float initialmajorant" 0.01 "integer majorantres" 16'
"$tool" nanovdb 64 "$here/density.nvdb"
