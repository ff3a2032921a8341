#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Fixed-seed pnt-render runs whose outputs (EXR with AOVs, .pntgrid, checkpoint, stats
# without timings) must not change under a pure refactor of pnt-render.
#   outputs.sh PNT_RENDER            prints "sha256  run/file" lines
#   outputs.sh PNT_RENDER --check F  compares them with F (exit 1 on a diff)
# outputs-main.sha256: main (e2b2432) before issue 19 item 4 (one bounce
# loop, lane refill); outputs.sha256: after it. They differ only in the
# SIMD img.exr lines (the evaluation AOV, spread evenly over a SIMD block,
# follows the larger refill block; the RGB channels are byte-identical) and
# the SIMD checkpoint (refill changes the order in which the trackers sum
# the indicator's double path lengths: its last bits; grids, images and the
# stats are the same).
set -euo pipefail
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
runs=(
  "scalar-default|--default --tracker scalar --width 64 --height 48 --passes 4"
  "simd-default|--default --tracker simd --width 64 --height 48 --passes 4"
  "scalar-64|--default --tracker scalar --width 64 --height 64 --passes 3 --spp 2 --max-depth 6"
  "simd-64|--default --tracker simd --width 64 --height 64 --passes 3 --spp 2 --max-depth 6"
  "scalar-fixed|--default --tracker scalar --width 32 --height 32 --passes 2 --mode fixed --initial 20"
  "simd-fixed|--default --tracker simd --width 32 --height 32 --passes 2 --mode fixed --initial 20"
  "scalar-ckpt|--default --tracker scalar --width 32 --height 32 --passes 3 --checkpoint-every 2"
  "simd-ckpt|--default --tracker simd --width 32 --height 32 --passes 3 --checkpoint-every 2"
)
for r in "${runs[@]}"; do
  name=${r%%|*}
  args=${r#*|}
  mkdir -p "$tmp/$name"
  # shellcheck disable=SC2086
  "$bin" $args --threads 1 --seed 3 --aov --quiet -o "$tmp/$name/img.exr" \
    --stats "$tmp/$name/stats.full" > /dev/null
  python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); s.pop("seconds",None); print(json.dumps(s,sort_keys=True))' \
    "$tmp/$name/stats.full" > "$tmp/$name/stats.json"
  rm "$tmp/$name/stats.full"
done
(cd "$tmp" && sha256sum */img.exr */img.pntgrid */stats.json */img.ckpt | sort -k2) > "$tmp/sums"
if [ "${2:-}" = "--check" ]; then
  diff "$3" "$tmp/sums" && echo "reference outputs: identical"
else
  cat "$tmp/sums"
fi
