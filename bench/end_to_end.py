#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""pnt end-to-end benchmark, one run, one table per part:

1. traversal: pnt-bench-traversal (the segment iterator vs a plain float
   3D-DDA, ns per segment, 16^3 / 64^3 / 128^3);
2. pnt-render throughput per tracker backend at equal image (the same
   scene, passes, spp and seed; the SIMD image agrees with the scalar one to
   float rounding): density evaluations per second and seconds per pass on
   the default scene (procedural cloud) and the NanoVDB fog sphere, median
   of --repeats runs, one thread each (2 shared cores here).

The scenes: the built-in scene at its own size (320x240) and at 64x64, and
the NanoVDB fog sphere at --size (--no-vdb leaves it out).

Usage: bench/end_to_end.py BUILD_DIR [--repeats 3] [--size 96] [--passes 6]
                           [--no-traversal] [--no-vdb]
The OpenCL tracker is not wired to pnt-render's path tracer (it has no
free-flight kernel), so its row says so instead of a number.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def render(binary, scene_args, tracker, size, passes, out_dir):
    stats = os.path.join(out_dir, "stats.json")
    dims = ["--width", str(size), "--height", str(size)] if size else []
    cmd = [binary] + scene_args + dims + [
        "--tracker", tracker,
        "--passes", str(passes), "--spp", "1", "--threads", "1", "--seed", "7",
        "--no-save-grid", "-o", os.path.join(out_dir, "img.exr"), "--stats", stats]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    summary = run(cmd)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(stats) as f:
        s = json.load(f)
    backend = "?"
    for word in summary.split(","):
        if "tracker" in word:
            backend = word.split("tracker")[-1].strip()
    return s["seconds"], s["evaluations"], backend, cpu


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--size", type=int, default=96)
    ap.add_argument("--passes", type=int, default=6)
    ap.add_argument("--no-traversal", action="store_true")
    ap.add_argument("--no-vdb", action="store_true")
    a = ap.parse_args()
    traversal = os.path.join(a.build, "bench", "pnt-bench-traversal")
    binary = os.path.join(a.build, "adapters", "render", "pnt-render")
    if not a.no_traversal:
        print("## traversal (pnt-bench-traversal)\n")
        print(run([traversal]))
    scenes = [("built-in (cloud) 320x240", ["--default"], None),
              ("built-in (cloud) 64x64", ["--default"], 64)]
    if not a.no_vdb:
        volumes = os.path.join(ROOT, "build", "volumes")
        if not os.path.exists(os.path.join(volumes, "fog_sphere.nvdb")):
            run([os.path.join(a.build, "adapters", "vdb", "pnt-make-volumes"), volumes])
        scenes.append((f"NanoVDB fog sphere {a.size}x{a.size}",
                       [os.path.join(ROOT, "scenes", "fog_sphere.pbrt")], a.size))
    print(f"## pnt-render, {a.passes} passes x 1 spp, 1 thread, median of {a.repeats}\n")
    print("| scene | tracker | s/pass (wall) | Mevals/s | evaluations | x scalar (wall) |"
          " process CPU s (incl. start-up) | x scalar (CPU) |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, args, size in scenes:
            base = base_cpu = None
            for tracker in ["scalar", "simd"]:
                times, cpus, evals, backend = [], [], 0, ""
                for _ in range(a.repeats):
                    t, evals, backend, cpu = render(binary, args, tracker, size, a.passes, tmp)
                    times.append(t)
                    cpus.append(cpu)
                t, c = statistics.median(times), statistics.median(cpus)
                base = base or t
                base_cpu = base_cpu or c
                print(f"| {name} | {backend} | {t / a.passes:.4f} | {evals / t / 1e6:.2f} | "
                      f"{evals} | {base / t:.2f} | {c:.3f} | {base_cpu / c:.2f} |")
            print(f"| {name} | opencl | n/a | n/a | n/a | not wired to the path tracer | | |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
