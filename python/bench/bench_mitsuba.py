#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Equal-RMSE benchmark: pnt_volpath (progressive pnt grid) vs Mitsuba's own
volpath (one global majorant: the medium's maximum), same scene, same image.

  DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \\
      build/venv/bin/python python/bench/bench_mitsuba.py [--res 64] [--quick]

Protocol (one run, one process, kernels compiled before timing; every
time is the median of --repeats identical runs, as the machine may be
shared):
  1. reference: volpath at --ref-spp samples per pixel (calls of 128 spp,
     independent seeds), never reused as a measured render;
  2. target RMSE: volpath's RMSE at --target-spp;
  3. volpath: renders at spp 4, 8, ..., 2*target; wall time and RMSE each;
     time to the target by log-log interpolation between the two bracketing
     renders;
  4. pnt_volpath: render_progressive passes of --pass-spp (discovery and
     warm-up included in the time); after each pass the running average
     (warm-up rule applied to the passes so far) is scored; time to the
     target is the first pass that reaches it;
  5. "global" row: pnt_volpath with its grid fixed at the medium's maximum
     (initial = max majorant = 12): the same delta/ratio tracking with
     volpath's majorant. Mitsuba's volpath does not expose a count of its
     density evaluations, so this row gives the evaluation count a global
     majorant costs (the counting-volume route changes volpath's image in
     Mitsuba 3.9.1, see docs/mitsuba.md).
Evaluations per sample = density evaluations / (pixels x samples per pixel),
discovery probes included for pnt.
"""
import argparse
import time

import drjit as dr
import mitsuba as mi
import numpy as np


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a) - b) ** 2)))


def interp_time(points, target, col=1):
    """points: [(spp, wall, rmse, cpu)], increasing spp. Log-log
    interpolation of the time (column col) at which rmse reaches target
    (None if never)."""
    pts = [(p[0], p[col], p[2]) for p in points]
    for (s0, t0, e0), (s1, t1, e1) in zip(pts, pts[1:]):
        if e1 <= target <= e0 and e1 < e0:
            f = (np.log(e0) - np.log(target)) / (np.log(e0) - np.log(e1))
            return float(np.exp(np.log(t0) + f * (np.log(t1) - np.log(t0))))
    if pts and pts[0][2] <= target:
        return pts[0][1]
    return None


def timed_render(scene, repeats=1, **kw):
    """The image and the median (wall, CPU) seconds of `repeats` identical
    renders. CPU = process time of all threads: on a shared machine it
    shows the work done, wall also the waiting."""
    times = []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        img = np.array(mi.render(scene, **kw))
        dr.sync_thread()
        times.append((time.perf_counter() - t, time.process_time() - c))
    return img, tuple(np.median(np.array(times), axis=0))


def reference(scene, spp, seed=900000):
    acc, calls = 0.0, max(1, spp // 128)
    for k in range(calls):
        acc = acc + np.array(mi.render(scene, spp=spp // calls, seed=seed + k))
    return acc / calls


def bench_volpath(scene, ref, target_spp, repeats):
    timed_render(scene, spp=4, seed=1)                 # compile
    points, spp = [], 4
    while spp <= 2 * target_spp:
        img, (sec, cpu) = timed_render(scene, repeats, spp=spp, seed=100 + spp)
        points.append((spp, sec, rmse(img, ref), cpu))
        spp *= 2
    target = [p[2] for p in points if p[0] == target_spp][0]
    return points, target


def bench_pnt(scene, ref, target, pass_spp, max_passes, repeats, **params):
    """Median over `repeats` identical runs (same seeds, so the same images
    and statistics; only the times differ)."""
    from pnt.mitsuba import progressive
    warm = progressive.make_integrator(**params)       # compile the kernels
    progressive.render_progressive(scene, passes=1, spp=pass_spp,
                                   integrator=warm, seed=7)
    runs = [_pnt_run(scene, ref, target, pass_spp, max_passes, **params)
            for _ in range(repeats)]
    out = runs[0]
    if out["time"] is not None:
        out["time"] = float(np.median([r["time"] for r in runs]))
        out["cpu"] = float(np.median([r["cpu"] for r in runs]))
    return out


def _pnt_run(scene, ref, target, pass_spp, max_passes, **params):
    from pnt.mitsuba import progressive
    integrator = progressive.make_integrator(**params)
    images, stats, times, cpus = [], [], [], []
    t0, c0 = time.perf_counter(), time.process_time()

    def on_pass(i, img, s):
        images.append(img)
        stats.append(s)
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)

    result = progressive.render_progressive(
        scene, passes=max_passes, spp=pass_spp, integrator=integrator,
        seed=3, on_pass=on_pass)
    reached, curve = None, []
    for k in range(len(images)):
        n_warm = progressive.warmup_length(stats[:k + 1])
        err = rmse(np.mean(images[n_warm:k + 1], axis=0), ref)
        curve.append(((k + 1) * pass_spp, times[k], err))
        if reached is None and err <= target:
            reached = k
    upto = len(images) if reached is None else reached + 1
    evals = sum(s.evaluations for s in result.discovery) + \
        sum(s.evaluations for s in stats[:upto])
    pixels = ref.shape[0] * ref.shape[1]
    per_sample = evals / (pixels * pass_spp * upto)
    t = None if reached is None else times[reached]
    cpu = None if reached is None else cpus[reached]
    return dict(curve=curve, time=t, cpu=cpu, passes=upto, per_sample=per_sample,
                stats=stats, discovery=result.discovery, upto=upto)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--res", type=int, default=64)
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--target-spp", type=int, default=32)
    ap.add_argument("--pass-spp", type=int, default=4)
    ap.add_argument("--max-passes", type=int, default=48)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--repeats", type=int, default=3,
                    help="timings are medians of this many identical runs")
    ap.add_argument("--quick", action="store_true",
                    help="32x32, reference 256 spp (a smoke run)")
    args = ap.parse_args()
    if args.quick:
        args.res, args.ref_spp, args.target_spp = 32, 256, 16
    mi.set_variant(args.variant)
    import pnt.mitsuba
    from pnt.mitsuba import scenes
    pnt.mitsuba.register()
    scene = mi.load_dict(scenes.cloud_scene(res=args.res))
    peak = 12.0                                     # scenes.cloud_density()

    t = time.perf_counter()
    ref = reference(scene, args.ref_spp)
    print("reference: volpath %d spp, %dx%d, %.1f s" % (
        args.ref_spp, args.res, args.res, time.perf_counter() - t))
    vp, target = bench_volpath(scene, ref, args.target_spp, args.repeats)
    print("target RMSE %.5f (volpath at %d spp)" % (target, args.target_spp))
    print("\nvolpath renders:  spp  wall s  CPU s  RMSE")
    for s, sec, e, cpu in vp:
        print("                 %4d  %6.3f  %5.3f  %.5f" % (s, sec, cpu, e))
    vp_time = interp_time(vp, target)
    vp_cpu = interp_time(vp, target, col=3)

    rows = []
    glob = bench_pnt(scene, ref, target, args.pass_spp, args.max_passes,
                     args.repeats,
                     initial_majorant=peak, max_majorant=peak)
    rows.append(("pnt_volpath, grid fixed at global max %.0f" % peak, glob))
    prog = bench_pnt(scene, ref, target, args.pass_spp, args.max_passes,
                     args.repeats,
                     delta_relative=0.25)
    rows.append(("pnt_volpath, progressive (16^3, +25 %)", prog))
    prog0 = bench_pnt(scene, ref, target, args.pass_spp, args.max_passes,
                      args.repeats)
    rows.append(("pnt_volpath, progressive (16^3, pnt defaults)", prog0))
    # Fewer, larger passes: less per-call overhead, later learning.
    big = bench_pnt(scene, ref, target, 2 * args.pass_spp,
                    max(2, args.max_passes // 2), args.repeats,
                    delta_relative=0.25)
    rows.append(("pnt_volpath, progressive (+25 %%), %d-spp passes"
                 % (2 * args.pass_spp), big))

    def fmt(v):
        return "%.3f" % v if v else "not reached"
    print("\n%-46s %12s %11s %10s %7s" % (
        "integrator (%s)" % mi.variant(), "evals/sample", "wall s", "CPU s",
        "passes"))
    print("%-46s %12s %11s %10s %7s" % (
        "Mitsuba volpath, global majorant %.0f" % peak, "n/a", fmt(vp_time),
        fmt(vp_cpu), "-"))
    for name, r in rows:
        print("%-46s %12.2f %11s %10s %7d" % (
            name, r["per_sample"], fmt(r["time"]), fmt(r.get("cpu")),
            r["upto"]))
    print("(seconds to the target RMSE, medians of %d runs)" % args.repeats)
    print("\nprogressive (+25 %) per pass: evaluations, clamps, "
          "initial-path fraction, running RMSE")
    for s, (spp, sec, e) in zip(prog["stats"], prog["curve"]):
        print("  pass %2d  %9d %6d  %.4f  %.5f  (%.2f s)" % (
            s.pass_index, s.evaluations, s.clamps, s.initial_path_fraction, e,
            sec))


if __name__ == "__main__":
    main()
