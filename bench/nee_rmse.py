#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""pnt-render's image RMSE at equal time for its shadow-ray estimators.

On the built-in scene (--default, the procedural cloud) with progressive
majorants: one long reference render (--nee ratio, many passes, its own
seed), then every estimator of --nee gets the same wall-clock budget
(--time) and its RMSE against the reference (--reference) is read from
--stats; median over --repeats seeds, runs of the estimators interleaved
so that machine load hits them alike. residual-ratio tracks the residual
over the grid's learned control (pnt_grid_enable_control).

Usage: bench/nee_rmse.py BUILD_DIR [--size 96] [--ref-passes 4096]
         [--seconds 2] [--repeats 5] [--threads 1] [--tracker simd]
         [--nee ratio,residual-ratio] [--out DIR]
Prints a Markdown table with the exact commands.
"""
import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def stats_of(path):
    with open(path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--size", type=int, default=96)
    ap.add_argument("--ref-passes", type=int, default=4096)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--tracker", default="simd")
    ap.add_argument("--nee", default="ratio,residual-ratio")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    binary = os.path.join(a.build, "adapters", "render", "pnt-render")
    out = a.out or tempfile.mkdtemp(prefix="pnt-nee-rmse-")
    os.makedirs(out, exist_ok=True)
    common = ["--default", "--width", str(a.size), "--height", str(a.size), "--threads",
              str(a.threads), "--tracker", a.tracker, "--quiet", "--no-save-grid"]
    ref = os.path.join(out, "reference.exr")
    ref_cmd = [binary] + common + ["--nee", "ratio", "--seed", "1000", "--passes",
                                   str(a.ref_passes), "-o", ref, "--stats",
                                   os.path.join(out, "reference.json")]
    if not os.path.exists(ref):
        print("reference: %s" % " ".join(map(shlex.quote, ref_cmd)), file=sys.stderr)
        run(ref_cmd)
    ref_stats = stats_of(os.path.join(out, "reference.json"))
    estimators = a.nee.split(",")
    results = {e: [] for e in estimators}
    for seed in range(1, a.repeats + 1):
        for e in estimators:
            st = os.path.join(out, "%s_%d.json" % (e, seed))
            run([binary] + common + ["--nee", e, "--seed", str(seed), "--time", str(a.seconds),
                                     "--passes", "1000000", "--reference", ref,
                                     "-o", os.path.join(out, "%s_%d.exr" % (e, seed)),
                                     "--stats", st])
            results[e].append(stats_of(st))
    print("Built-in scene (--default), %dx%d, %d thread(s), tracker %s, progressive; reference: "
          "--nee ratio, %d passes (%.0f s). Equal time: --time %g, median of %d seeds.\n"
          % (a.size, a.size, a.threads, a.tracker, a.ref_passes, ref_stats["seconds"],
             a.seconds, a.repeats))
    print("| --nee | RMSE (median) | RMSE min..max | passes (median) | density evaluations "
          "(median) | x ratio RMSE |")
    print("|---|---|---|---|---|---|")
    base = None
    for e in estimators:
        rm = [s["rmse"] for s in results[e]]
        med = statistics.median(rm)
        base = base or med
        print("| %s | %.5f | %.5f..%.5f | %d | %d | %.3f |" % (
            e, med, min(rm), max(rm), statistics.median(s["passes"] for s in results[e]),
            statistics.median(s["evaluations"] for s in results[e]), med / base))
    print("\nCommand per run: %s --nee E --seed S --time %g --passes 1000000 --reference "
          "reference.exr -o E_S.exr --stats E_S.json" % (" ".join([binary] + common),
                                                         a.seconds))
    print("Reference: %s" % " ".join(map(shlex.quote, ref_cmd)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
