#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""One learning setting of a progressive scene vs stock: verify.py's converge
check with extra medium parameters appended after '"bool progressive" true'.
usage: setting.py STOCK PATCHED OUT SPP SCENE TAG 'extra params' [SEEDS]
  e.g. setting.py $S $P /tmp/v64 64 nanovdb64 k1p1 \\
       '"integer majorantdiscoverypoints" 1 "float majorantproberate" 1'
Stock renders (seeds 1000..) are cached under OUT like verify.py's; the
generated data are read from OUT/data (scenes/generate.sh TOOL OUT/data).
STOCK, PATCHED: build folders or pbrt executables, as for verify.py."""
import os
import sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import verify as V  # noqa: E402

stock, patched, out, spp, scene, tag, extra = sys.argv[1:8]
class Args:  # what Runner and eval_per_sample read
    pass
a = Args()
a.out, a.seeds, a.threads, a.spp = out, int(sys.argv[8]) if len(sys.argv) > 8 else 8, 2, int(spp)
V.SCENES = V.copy_scenes(out, os.path.join(out, "data"))
lack = V.missing_data(V.SCENES, [scene])
if lack:
    sys.exit("setting.py: %s needs %s: run scenes/generate.sh path/to/pnt_pbrt_volume %s"
             % (scene, " ".join(lack), os.path.join(out, "data")))
V.need_numpy()
r = V.Runner(a)
base = "nanovdb" if scene == "nanovdb64" else scene
st, ts = r.seeds(stock, base + ".pbrt", a.spp, "cv-stock-" + base, 1000)
sc = V.variant(scene + "-progressive.pbrt", tag, extra) if extra else scene + "-progressive.pbrt"
pr, tp = r.seeds(patched, sc, a.spp, "cv-%s-%s" % (tag, scene), 2000, ("--stats",))
V.compare(pr, st, "%s %s %d spp" % (scene, tag, a.spp))
print("  evaluations/sample incl. learning: %s; seconds stock %.2f patched %.2f" % (
    V.eval_per_sample(a, "cv-%s-%s" % (tag, scene), 2000), ts, tp))
