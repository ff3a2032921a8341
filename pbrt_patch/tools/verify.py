#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""verify.py - the outside-CI checks of pbrt_patch (stock vs patched pbrt-v4).

Renders the scenes of ../scenes with a stock and a patched pbrt-v4 build,
converts EXR to PFM with pbrt's imgtool and compares them with numpy:

  identity   patched with "progressive" off is bit-identical to stock
  abort      stock's code path on cloud-unclamped (majorant too low): the CPU
             volpath aborts, the wavefront integrator biases
  converge   per-tile mean difference, patched-progressive vs stock, in units
             of the combined standard error from independent seeds
  mse        MSE against a long stock reference at equal render time
  evals      density evaluations per sample (pnt's --stats counters)

usage: verify.py --stock PBRT --patched PBRT [--data DIR] [--spp N] [--seeds K]
       [--out DIR] [checks...]
  PBRT: a pbrt-v4 build folder (holding pbrt and imgtool) or the pbrt
        executable itself (imgtool is taken from the same folder)
  DIR:  the folder scenes/generate.sh wrote (default OUT/data)

Needs a Python 3 that can import numpy: Debian's /usr/bin/python3 with
python3-numpy, or build/venv/bin/python made by scripts/setup-python.sh
(another python3 first on PATH, e.g. pyenv's, may lack it: the error names
the interpreter that ran). Writes nothing into the source tree: the scenes
are copied to OUT/scenes, the data generate.sh wrote are copied beside
them, and every variant scene, image and log goes under OUT (default
/tmp/pnt-pbrt-verify).
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

np = None  # numpy, imported by need_numpy() (--help and the checks of
           # the arguments work without it)


def need_numpy():
    """Imports numpy or exits naming the interpreter that lacks it."""
    global np
    try:
        import numpy
    except ImportError:
        sys.exit(numpy_missing_message(sys.executable))
    np = numpy


def numpy_missing_message(exe):
    return ("verify.py needs numpy, and this interpreter cannot import it: %s\n"
            "Run verify.py with one that has it: /usr/bin/python3 (Debian's "
            "python3-numpy is for that one), or build/venv/bin/python "
            "(scripts/setup-python.sh); or install numpy for this one: "
            "%s -m pip install numpy" % (exe, exe))


HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_SCENES = os.path.join(HERE, "..", "scenes")
SCENES = SOURCE_SCENES  # the working copy under --out (set in main)
# What scenes/generate.sh writes, and the scenes that need it.
DATA_FILES = {"uniformgrid": ("uniformgrid-medium.pbrt",
                              "uniformgrid-medium-progressive.pbrt"),
              "nanovdb": ("density.nvdb",), "nanovdb64": ("density.nvdb",)}


def copy_scenes(out, data=None):
    """Copies the source scenes to OUT/scenes (variants are written there,
    never into the source tree), then the generated files found in `data`
    (generate.sh's folder); returns the copy's path."""
    dst = os.path.join(out, "scenes")
    os.makedirs(dst, exist_ok=True)
    for name in os.listdir(SOURCE_SCENES):
        src = os.path.join(SOURCE_SCENES, name)
        if os.path.isfile(src) and not name.startswith(".verify-"):
            shutil.copy2(src, os.path.join(dst, name))
    for name in sorted({f for files in DATA_FILES.values() for f in files}):
        src = os.path.join(data, name) if data else ""
        if data and os.path.isfile(src):
            shutil.copy2(src, os.path.join(dst, name))
    return dst


def missing_data(scenes_dir, scenes):
    """The generated files the named scenes need that scenes_dir lacks."""
    need = {f for sc in scenes for f in DATA_FILES.get(sc, ())}
    return sorted(f for f in need
                  if not os.path.isfile(os.path.join(scenes_dir, f)))


_TOOLS = {}


def pbrt_tools(build):
    """(pbrt, imgtool) for a build folder or the pbrt executable; raises
    ValueError naming what is missing."""
    if build in _TOOLS:
        return _TOOLS[build]
    if os.path.isdir(build):
        pbrt = os.path.join(build, "pbrt")
    else:
        pbrt = build
    imgtool = os.path.join(os.path.dirname(os.path.abspath(pbrt)), "imgtool")
    for name, path in (("pbrt", pbrt), ("imgtool", imgtool)):
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            raise ValueError("%s: no %s executable at %s (give a pbrt-v4 build "
                             "folder or its pbrt executable; imgtool must be "
                             "beside pbrt: ninja pbrt_exe imgtool)" % (
                                 build, name, path))
    _TOOLS[build] = (pbrt, imgtool)
    return _TOOLS[build]
TILE = 8


def load_pfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    channels = 3 if kind == b"PF" else 1
    return data.reshape(h, w, channels)[::-1].astype(np.float64)


class Runner:
    def __init__(self, args):
        self.args = args
        os.makedirs(args.out, exist_ok=True)

    def render(self, build, scene, spp, seed, tag, extra=()):
        """Renders; returns (image or None, seconds, stdout+stderr, rc)."""
        exr = os.path.join(self.args.out, "%s-s%d-n%d.exr" % (tag, seed, spp))
        pbrt, imgtool = pbrt_tools(build)
        cmd = [pbrt, "--nthreads", str(self.args.threads),
               "--spp", str(spp), "--seed", str(seed), "--outfile", exr,
               "--quiet", *extra, os.path.join(SCENES, scene)]
        pfm, meta = exr[:-4] + ".pfm", exr[:-4] + ".log"
        if os.path.exists(pfm) and os.path.exists(meta):  # cached by a prior run
            with open(meta) as f:
                seconds = float(f.readline())
                log = f.read()
            return load_pfm(pfm), seconds, log, 0
        t0 = time.time()
        p = subprocess.run(cmd, capture_output=True, text=True)
        seconds = time.time() - t0
        log = p.stdout + p.stderr
        if p.returncode != 0 or not os.path.exists(exr):
            return None, seconds, log, p.returncode
        subprocess.run([imgtool, "convert", "--outfile",
                        pfm, exr], check=True, capture_output=True)
        with open(meta, "w") as f:
            f.write("%.6f\n%s" % (seconds, log))
        return load_pfm(pfm), seconds, log, 0

    def seeds(self, build, scene, spp, tag, first_seed, extra=()):
        images, seconds = [], 0.0
        for k in range(self.args.seeds):
            img, s, log, rc = self.render(build, scene, spp, first_seed + k, tag,
                                          extra)
            if img is None:
                sys.exit("%s failed (rc %d):\n%s" % (tag, rc, log[-2000:]))
            images.append(img)
            seconds += s
        return np.array(images), seconds / len(images)


def variant(scene, tag, extra):
    """Writes OUT/scenes/.verify-<tag>-<scene> with `extra` appended to the
    parameters after '"bool progressive" true' (in the scene or in a file it
    includes); returns its name."""
    def rewrite(name):
        text = open(os.path.join(SCENES, name)).read()
        key = '"bool progressive" true'
        if key in text:
            return text.replace(key, key + " " + extra, 1)
        for inc in re.findall(r'Include "([^"]+)"', text):
            body = open(os.path.join(SCENES, inc)).read()
            if key in body:
                out = ".verify-%s-%s" % (tag, inc)
                with open(os.path.join(SCENES, out), "w") as f:
                    f.write(body.replace(key, key + " " + extra, 1))
                return text.replace('Include "%s"' % inc, 'Include "%s"' % out)
        raise ValueError("%s is not progressive" % name)
    out = ".verify-%s-%s" % (tag, scene)
    with open(os.path.join(SCENES, out), "w") as f:
        f.write(rewrite(scene))
    return out


def tile_means(images):
    """(K, H, W, 3) -> (K, H/T, W/T): per-tile mean over pixels and channels."""
    k, h, w, _ = images.shape
    t = images.mean(axis=3).reshape(k, h // TILE, TILE, w // TILE, TILE)
    return t.mean(axis=(2, 4))


def compare(a, b, label):
    """Per-tile z-scores of mean(a) - mean(b), SE from the seeds of each."""
    ta, tb = tile_means(a), tile_means(b)
    ka, kb = len(ta), len(tb)
    diff = ta.mean(0) - tb.mean(0)
    se = np.sqrt(ta.var(0, ddof=1) / ka + tb.var(0, ddof=1) / kb)
    noisy = se > 0  # tiles that see the medium (background is exact)
    z = diff[noisy] / se[noisy]
    ga, gb = ta.mean(axis=(1, 2)), tb.mean(axis=(1, 2))  # whole-image means
    gz = (ga.mean() - gb.mean()) / np.sqrt(ga.var(ddof=1) / ka + gb.var(ddof=1) / kb)
    row = {"label": label, "tiles": z.size,
           "within2": float(np.mean(np.abs(z) < 2)),
           "within3": float(np.mean(np.abs(z) < 3)),
           "max_abs_z": float(np.abs(z).max()), "mean_z": float(z.mean()),
           "image_mean_a": float(ga.mean()), "image_mean_b": float(gb.mean()),
           "image_z": float(gz)}
    print("  %-44s tiles %d  |z|<2: %5.1f%%  |z|<3: %5.1f%%  max|z| %5.2f  "
          "mean z %+5.2f  image %.5f vs %.5f (z %+5.2f)" % (
              label, row["tiles"], 100 * row["within2"], 100 * row["within3"],
              row["max_abs_z"], row["mean_z"], row["image_mean_a"],
              row["image_mean_b"], row["image_z"]))
    return row


def pnt_totals(log):
    """Sums the 'total:' lines of pnt's --stats report."""
    ev = cl = passes = 0
    for m in re.finditer(r"total: (\d+) passes, (\d+) evaluations, (\d+) clamps",
                         log):
        passes += int(m.group(1))
        ev += int(m.group(2))
        cl += int(m.group(3))
    return passes, ev, cl


def eval_per_sample(args, tag, first_seed):
    """Mean over the seeds' --stats logs of (estimator + probe) density
    evaluations per image sample (64x64 pixels x --spp), and in parentheses
    the learning waves' share of it (pnt's "learning:" line)."""
    per, learn = [], []
    for k in range(args.seeds):
        log = open(os.path.join(args.out, "%s-s%d-n%d.log" % (
            tag, first_seed + k, args.spp))).read()
        ev = pnt_totals(log)[1]
        ev += sum(int(m) for m in re.findall(r"probes: rate \S+, decay \S+: (\d+) density", log))
        per.append(ev / (64.0 * 64 * args.spp))
        m = re.search(r"learning: \d+ waves .*?, (\d+) density evaluations", log)
        learn.append(int(m.group(1)) / (64.0 * 64 * args.spp) if m else 0.0)
    return "%.3f (learning %.3f)" % (np.mean(per), np.mean(learn)) if per else "-"


def main():
    ap = argparse.ArgumentParser(
        description="pbrt_patch's comparisons of stock and patched pbrt-v4 "
        "(docs/pbrt.md). Needs a Python 3 with numpy (e.g. /usr/bin/python3 "
        "with Debian's python3-numpy).")
    build_help = ("a %s pbrt-v4 build folder (holding pbrt and imgtool) or its "
                  "pbrt executable (imgtool beside it)")
    ap.add_argument("--stock", required=True, metavar="PBRT",
                    help=build_help % "stock")
    ap.add_argument("--patched", required=True, metavar="PBRT",
                    help=build_help % "patched")
    ap.add_argument("--data", metavar="DIR",
                    help="the folder scenes/generate.sh wrote its files into "
                    "(default: OUT/data)")
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--ref-spp", type=int, default=2048)
    ap.add_argument("--abort-spp", type=int, default=128)
    ap.add_argument("--learn-spp", type=int, default=512)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="/tmp/pnt-pbrt-verify",
                    help="every file verify.py writes goes here")
    ap.add_argument("--scenes", default="cloud,uniformgrid,nanovdb")
    ap.add_argument("--probe-rates", default="0,0.25",
                    help="majorantproberate values for the probes check")
    ap.add_argument("--probe-spp", default="128,512,2048")
    ap.add_argument("checks", nargs="*",
                    default=["identity", "abort", "converge", "mse", "evals"],
                    help="any of stock identity abort converge mse warm evals "
                    "probes (default: identity abort converge mse evals)")
    args = ap.parse_args()
    global SCENES
    for flag, build in (("--stock", args.stock), ("--patched", args.patched)):
        try:
            pbrt_tools(build)
        except ValueError as e:
            ap.error("%s %s" % (flag, e))
    data = args.data or os.path.join(args.out, "data")
    SCENES = copy_scenes(args.out, data)
    S, P = args.stock, args.patched
    scenes = args.scenes.split(",")
    lack = missing_data(SCENES, scenes) if set(args.checks) & {
        "stock", "identity", "converge", "mse", "warm", "probes"} else []
    if lack:
        sys.exit("verify.py: the scenes %s need %s, which %s lacks: run "
                 "scenes/generate.sh path/to/pnt_pbrt_volume %s first (see "
                 "pbrt_patch/README.md, Scenes)" % (
                     args.scenes, " ".join(lack), data, data))
    need_numpy()
    r = Runner(args)

    if "stock" in args.checks:  # only the stock renders (cached for later)
        for sc in scenes:
            r.seeds(S, sc + ".pbrt", args.spp, "cv-stock-" + sc, 1000)
            r.render(S, sc + ".pbrt", args.ref_spp, 9999, "ref-" + sc)

    if "identity" in args.checks:
        print("identity: patched pbrt-v4, progressive off, vs stock (same seed)")
        for sc in scenes:
            a, _, _, _ = r.render(S, sc + ".pbrt", 16, 7, "id-stock-" + sc)
            b, _, _, _ = r.render(P, sc + ".pbrt", 16, 7, "id-patched-" + sc)
            print("  %-12s max |stock - patched| = %g" % (sc, np.abs(a - b).max()))

    if "abort" in args.checks:
        print("abort: cloud-unclamped (density up to 2, stock majorant sigma_t*1)")
        img, s, log, rc = r.render(P, "cloud-unclamped.pbrt", 4, 1, "abort-cpu")
        line = next((l for l in log.splitlines() if "Check" in l or "CHECK" in l), "")
        print("  CPU volpath, progressive off: rc %d  %s" % (rc, line.strip()[:160]))
        img, s, log, rc = r.render(P, "cloud-unclamped-progressive.pbrt", 4, 1,
                                   "abort-pnt")
        print("  CPU volpath, progressive from 0.01: rc %d, %s" % (
            rc, "rendered" if img is not None else log[-300:]))
        n = args.abort_spp
        ref, _ = r.seeds(P, "cloud-unclamped-bound.pbrt", n, "ub-bound", 100)
        wav, _ = r.seeds(P, "cloud-unclamped.pbrt", n, "ub-wavefront", 200,
                         ("--wavefront",))
        pro, _ = r.seeds(P, "cloud-unclamped-progressive.pbrt", n, "ub-pnt", 300)
        compare(wav, ref, "wavefront stock path vs bounding majorant")
        compare(pro, ref, "progressive from 0.01 vs bounding majorant")
        grid = os.path.join(os.path.abspath(args.out), "learned-unclamped.pntgrid")
        learn = variant("cloud-unclamped-progressive.pbrt", "learn",
                        '"string majorantfile" "%s"' % grid)
        r.render(P, learn, args.learn_spp, 1, "learn-unclamped", ("--stats",))
        warm = variant("cloud-unclamped-progressive.pbrt", "warm",
                       '"string loadmajorants" "%s"' % grid)
        wi, _ = r.seeds(P, warm, n, "warm-unclamped", 400, ("--stats",))
        compare(wi, ref, "progressive (learned %d spp, warm) vs bounding" %
                args.learn_spp)
        r.render(P, "cloud-unclamped-bound.pbrt", n, 499, "ub-bound-stats",
                 ("--stats",))
        for tag, first in (("ub-bound-stats", 499), ("warm-unclamped", 400)):
            log = open(os.path.join(args.out, "%s-s%d-n%d.log" % (tag, first, n))).read()
            passes, ev, cl = pnt_totals(log)
            print("  %-16s %.2f evaluations/sample, %d clamps" % (
                tag, ev / (64 * 64 * n), cl))

    if "converge" in args.checks or "mse" in args.checks:
        print("converge: patched progressive (from 0.01) vs stock, %d spp x %d seeds"
              % (args.spp, args.seeds))
        for sc in scenes:
            base = "nanovdb" if sc == "nanovdb64" else sc  # 64^3 learned cells
            st, ts = r.seeds(S, base + ".pbrt", args.spp, "cv-stock-" + base, 1000)
            pr, tp = r.seeds(P, sc + "-progressive.pbrt", args.spp, "cv-pnt-" + sc,
                             2000, ("--stats",))
            row = compare(pr, st, "%s: progressive vs stock" % sc)
            # docs/pbrt.md's criterion: no bias visible over the whole image
            # nor in more than the 5% of tiles chance allows, at 3 SE.
            met = abs(row["image_z"]) < 3 and row["within3"] >= 0.95
            print("  %-12s criterion |image z| < 3 and >= 95%% of tiles |z| < 3: %s"
                  % (sc, "met" if met else "NOT met"))
            print("  %-12s evaluations/sample incl. learning waves and probes: %s" % (
                sc, eval_per_sample(args, "cv-pnt-" + sc, 2000)))
            print("  %-12s seconds per render: stock %.2f, progressive %.2f" %
                  (sc, ts, tp))
            if "mse" in args.checks:
                ref_spp = args.ref_spp
                ref, _, _, _ = r.render(S, base + ".pbrt", ref_spp, 9999, "ref-" + base)
                # equal time: scale the patched spp by the measured time ratio
                spp_p = max(1, int(round(args.spp * ts / tp)))
                eq = pr if spp_p == args.spp else r.seeds(
                    P, sc + "-progressive.pbrt", spp_p, "eq-pnt-" + sc, 3000)[0]
                mse_s = np.mean([(im - ref) ** 2 for im in st], axis=(1, 2, 3))
                mse_p = np.mean([(im - ref) ** 2 for im in eq], axis=(1, 2, 3))
                print("  %-12s MSE vs %d-spp stock reference at equal time: stock "
                      "(%d spp) %.4g +- %.2g, progressive (%d spp) %.4g +- %.2g" % (
                          sc, ref_spp, args.spp, mse_s.mean(),
                          mse_s.std(ddof=1) / np.sqrt(len(mse_s)), spp_p,
                          mse_p.mean(), mse_p.std(ddof=1) / np.sqrt(len(mse_p))))

    if "warm" in args.checks:
        # From 0.01, learn for --learn-spp (image bias measured against the
        # stock sets), save the grid; then warm-started progressive renders
        # (the later, unbiased passes of the same method) vs stock.
        print("warm: learn from 0.01 for %d spp, then %d spp x %d seeds warm-started"
              % (args.learn_spp, args.spp, args.seeds))
        for sc in scenes:
            st, ts = r.seeds(S, sc + ".pbrt", args.spp, "cv-stock-" + sc, 1000)
            grid = os.path.join(os.path.abspath(args.out), "learned-%s.pntgrid" % sc)
            learn = variant(sc + "-progressive.pbrt", "learn",
                            '"string majorantfile" "%s"' % grid)
            li, lt, llog, _ = r.render(P, learn, args.learn_spp, 1, "learn-" + sc,
                                       ("--stats",))
            passes, ev, cl = pnt_totals(llog)
            last = [l for l in llog.splitlines() if re.match(r"\s+\d+\s+\d+", l)][-1]
            gs = tile_means(st).mean(axis=(1, 2))
            print("  %-12s from 0.01, %d spp: image mean %.5f vs stock %.5f +- %.5f;"
                  " %d passes, last pass: %s; %.1f s" % (
                      sc, args.learn_spp, tile_means(li[None]).mean(), gs.mean(),
                      gs.std(ddof=1) / np.sqrt(len(gs)), passes,
                      " ".join(last.split()[1:5]), lt))
            warm = variant(sc + "-progressive.pbrt", "warm",
                           '"string loadmajorants" "%s"' % grid)
            wi, wt = r.seeds(P, warm, args.spp, "warm-" + sc, 4000, ("--stats",))
            compare(wi, st, "%s: warm-started progressive vs stock" % sc)
            wlog = open(os.path.join(args.out, "warm-%s-s4000-n%d.log" % (
                sc, args.spp))).read()
            passes, ev, cl = pnt_totals(wlog)
            print("  %-12s seconds per %d-spp render: stock %.2f, warm progressive "
                  "%.2f; warm: %.2f evaluations/sample, %d clamps in %d passes" % (
                      sc, args.spp, ts, wt, ev / (64 * 64 * args.spp), cl, passes))
            ref, _, _, _ = r.render(S, sc + ".pbrt", args.ref_spp, 9999, "ref-" + sc)
            mse_s = np.mean((st - ref) ** 2, axis=(1, 2, 3))
            # equal time: time one stock and one warm render back to back (the
            # cached sets may have been made under another machine load)
            _, t1, _, _ = r.render(S, sc + ".pbrt", args.spp, 7000, "time-stock-" + sc)
            _, t2, _, _ = r.render(P, warm, args.spp, 7000, "time-warm-" + sc)
            print("  %-12s back-to-back seconds for %d spp: stock %.2f, warm %.2f" % (
                sc, args.spp, t1, t2))
            spp_w = max(1, int(round(args.spp * t1 / t2)))
            eq = wi if spp_w == args.spp else r.seeds(P, warm, spp_w, "eqw-" + sc,
                                                       5000)[0]
            mse_w = np.mean((eq - ref) ** 2, axis=(1, 2, 3))
            print("  %-12s MSE vs %d-spp stock reference at equal time: stock (%d spp)"
                  " %.4g +- %.2g, warm progressive (%d spp) %.4g +- %.2g" % (
                      sc, args.ref_spp, args.spp, mse_s.mean(),
                      mse_s.std(ddof=1) / np.sqrt(len(mse_s)), spp_w, mse_w.mean(),
                      mse_w.std(ddof=1) / np.sqrt(len(mse_w))))

    if "evals" in args.checks:
        print("evals: density evaluations per sample (pnt --stats counters)")
        spp = args.spp
        px = 64 * 64
        for scene in ("cloud-homogeneous-counted.pbrt", "cloud-progressive.pbrt"):
            img, s, log, rc = r.render(P, scene, spp, 5, "ev-" + scene[:-5],
                                       ("--stats",))
            passes, ev, cl = pnt_totals(log)
            print("  %-34s %d spp: %.1f evaluations/sample, %d clamps, %d passes,"
                  " %.2f s" % (scene, spp, ev / (px * spp), cl, passes, s))

    if "probes" in args.checks:
        # From 0.01, one render (seed 1) per rate and spp; image-mean bias vs
        # the stock set (128 spp x seeds); density evaluations per sample:
        # the estimator's (pnt's table) plus the probes. "nanovdb64" is the
        # nanovdb scene with the stock 64^3 resolution for the learned grid.
        print("probes: progressive from 0.01, image mean vs stock, by majorantproberate")
        px = 64 * 64
        for sc in scenes:
            base = "nanovdb" if sc == "nanovdb64" else sc
            st, _ = r.seeds(S, base + ".pbrt", args.spp, "cv-stock-" + base, 1000)
            gs = tile_means(st).mean(axis=(1, 2))
            sm, se = gs.mean(), gs.std(ddof=1) / np.sqrt(len(gs))
            print("  %-10s stock %.5f +- %.5f" % (sc, sm, se))
            text = open(os.path.join(SCENES, base + "-progressive.pbrt")).read()
            if sc == "nanovdb64":
                text = text.replace('"integer majorantres" 16', '"integer majorantres" 64')
            for rate in args.probe_rates.split(","):
                key = '"bool progressive" true'
                name = ".verify-probe%s-%s.pbrt" % (rate, sc)
                with open(os.path.join(SCENES, name), "w") as f:
                    f.write(text.replace(key, key + ' "float majorantproberate" ' + rate, 1))
                for spp in map(int, args.probe_spp.split(",")):
                    img, t, log, rc = r.render(P, name, spp, 1, "pr-%s-c%s" % (sc, rate),
                                               ("--stats",))
                    if img is None:
                        sys.exit("%s failed (rc %d):\n%s" % (name, rc, log[-2000:]))
                    passes, ev, cl = pnt_totals(log)
                    m = re.search(r"probes: rate \S+, decay \S+: (\d+) density", log)
                    pr = int(m.group(1)) if m else 0
                    mean = tile_means(img[None]).mean()
                    # z, approximately: the one render's SE taken as the
                    # stock renders' spread scaled to its spp
                    one = se * np.sqrt(len(gs) * args.spp / spp)
                    print("  %-10s rate %-5s %5d spp: mean %.5f, bias %+6.2f%% "
                          "(z ~ %+6.1f), evaluations/sample %.3f + probes %.3f = %.3f,"
                          " %d clamps, %.1f s" % (
                              sc, rate, spp, mean, 100 * (mean - sm) / sm,
                              (mean - sm) / np.hypot(se, one), ev / (px * spp), pr / (px * spp),
                              (ev + pr) / (px * spp), cl, t))


if __name__ == "__main__":
    main()
