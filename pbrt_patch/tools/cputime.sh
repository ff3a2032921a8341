#!/bin/bash
# SPDX-License-Identifier: Apache-2.0
# CPU time per sample, stock vs patched with a warm learned grid (learning
# off), on nanovdb.pbrt: learns each grid over 2048 spp once, then RUNS x
# alternating 1-thread renders at 32 and 288 spp; per sample = difference of
# the medians / (256 x 64 x 64) (start-up cancels). Reads the data of
# scenes/generate.sh from DATA (default OUT/data).
# usage: cputime.sh STOCK PATCHED OUT [RUNS] [DATA]   (STOCK, PATCHED: build
#        folders or pbrt executables)
set -euo pipefail
pb() { if [ -d "$1" ]; then echo "$1/pbrt"; else echo "$1"; fi; }
S=$(pb "$1"); P=$(pb "$2"); D=$3; RUNS=${4:-5}; DATA=${5:-$D/data}
here=$(cd "$(dirname "$0")/.." && pwd); SC=$D/scenes
[ -f "$DATA/density.nvdb" ] || { echo "cputime.sh: no $DATA/density.nvdb: run scenes/generate.sh path/to/pnt_pbrt_volume $DATA" >&2; exit 1; }
mkdir -p "$SC"; cp "$here"/scenes/*.pbrt "$SC"/; cp "$DATA/density.nvdb" "$SC"/; : > "$D/times.txt"
for sc in nanovdb nanovdb64; do
  g=$D/learned-$sc.pntgrid; key='"bool progressive" true'
  sed "s|$key|$key \"string majorantfile\" \"$g\"|" "$SC/$sc-progressive.pbrt" > "$SC/learn-$sc.pbrt"
  sed "s|$key|$key \"string loadmajorants\" \"$g\" \"bool majorantlearning\" false|" \
    "$SC/$sc-progressive.pbrt" > "$SC/warm-$sc.pbrt"
  [ -f "$g" ] || "$P" --nthreads 2 --spp 2048 --seed 1 --quiet --outfile "$D/learn-$sc.exr" "$SC/learn-$sc.pbrt"
done
for run in $(seq 1 "$RUNS"); do for spp in 32 288; do
  for v in stock:nanovdb warm:nanovdb warm:nanovdb64; do
    k=${v%%:*}; sc=${v#*:}
    if [ "$k" = stock ]; then b=$S; f=$SC/nanovdb.pbrt; else b=$P; f=$SC/warm-$sc.pbrt; fi
    /usr/bin/time -f "$k $sc $spp %U %S" -a -o "$D/times.txt" "$b" --nthreads 1 \
      --spp $spp --seed $((7100 + run)) --quiet --outfile "$D/t.exr" "$f"
  done
done; done
python3 - "$D/times.txt" <<'PY'
import statistics as st, collections, sys
d = collections.defaultdict(list)
for l in open(sys.argv[1]):
    k, sc, spp, u, s = l.split(); d[(k, sc, int(spp))].append(float(u) + float(s))
per = {}
for k, sc in (("stock", "nanovdb"), ("warm", "nanovdb"), ("warm", "nanovdb64")):
    per[(k, sc)] = (st.median(d[(k, sc, 288)]) - st.median(d[(k, sc, 32)])) / (256 * 4096) * 1e6
for (k, sc), v in per.items():
    print("%-6s %-10s %.3f us/sample  (%.2fx stock)" % (k, sc, v, v / per[("stock", "nanovdb")]))
PY
