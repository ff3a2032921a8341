#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Compares pnt-render's majorant modes on one scene, in one run.

1. Equal passes: render time and density evaluations of each mode.
2. Equal cost: every mode gets the same density-evaluation budget; the RMSE
   against a long oracle reference says what the budget bought. Writes the
   four images side by side (docs/img/render-compare.png) and a Markdown
   table (OUT/compare.md).

Usage: compare_modes.py BUILD_DIR OUT_DIR [--png docs/img/render-compare.png]
Scene: the generated NanoVDB fog sphere (its oracle majorant is exact), or
with SCENE=default the built-in procedural cloud.
Environment: W, H (image size, 128), SCALE (extinction per density, 20),
RES (majorant grid cells per axis, 16), PROBES (comma list of probe rates:
one "progressive+probes:C" row each, e.g. PROBES=1,4; "progressive" itself
runs with --probe-rate 0),
PASSES (equal-pass run, 32), REF (reference passes, 512), BUDGET_PASSES
(the budget is the oracle's cost of this many passes, 32), REUSE=1 (reuse
the renders of an earlier run in OUT_DIR, redraw the figure and table).
"""
import json, os, subprocess, sys

build, out = sys.argv[1], sys.argv[2]
png_out = sys.argv[sys.argv.index("--png") + 1] if "--png" in sys.argv else None
R = os.path.join(build, "adapters/render/pnt-render")
os.makedirs(out, exist_ok=True)
subprocess.run([os.path.join(build, "adapters/vdb/pnt-make-volumes"), os.path.join(out, "volumes")],
               check=True, stdout=subprocess.DEVNULL)
vol = os.path.join(out, "volumes/fog_sphere.nvdb")
W, H = os.environ.get("W", "128"), os.environ.get("H", "128")
RES = os.environ.get("RES", "16")
default_scene = os.environ.get("SCENE", "fog") == "default"
scene_args = ["--default"] if default_scene else \
    ["--volume", vol, "--density-scale", os.environ.get("SCALE", "20")]
common = scene_args + ["--width", W, "--height", H, "--grid-res", RES, "--seed", "1",
                       "--quiet", "--no-save-grid"]
passes = os.environ.get("PASSES", "32")
ref_passes = os.environ.get("REF", "512")
budget_passes = int(os.environ.get("BUDGET_PASSES", "32"))


def render(name, extra):
    stats = os.path.join(out, name + ".json")
    if os.environ.get("REUSE") and os.path.exists(stats):  # redraw the figure only
        with open(stats) as f:
            return json.load(f)
    cmd = [R] + common + extra + ["-o", os.path.join(out, name + ".exr"), "--stats", stats]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(stats) as f:
        return json.load(f)


probe = render("probe", ["--mode", "oracle", "--passes", "1"])
cmax = probe["max_extinction"]
probe_rates = [p for p in os.environ.get("PROBES", "").split(",") if p]
modes = [("progressive", ["--mode", "progressive", "--probe-rate", "0"])] + \
        [("progressive+probes:" + c, ["--mode", "progressive", "--probe-rate", c]) for c in probe_rates] + [
         ("oracle", ["--mode", "oracle"]),
         ("constant", ["--mode", "constant:%g" % cmax]),
         ("fixed", ["--mode", "fixed"])]

print("reference: oracle, %s passes ..." % ref_passes, file=sys.stderr)
ref = render("reference", ["--mode", "oracle", "--passes", ref_passes])
refexr = os.path.join(out, "reference.exr")

rows_equal = []
for name, m in modes:
    s = render("equal_passes_" + name.replace(":", "_"), m + ["--passes", passes, "--reference", refexr])
    rows_equal.append((name, s))

oracle_cost = render("budget_probe", ["--mode", "oracle", "--passes", str(budget_passes)])["evaluations"]
rows_budget = []
cap = 16 * budget_passes
for name, m in modes:
    # the pass cap stops modes that barely evaluate (fixed: 0.01 everywhere)
    s = render("budget_" + name.replace(":", "_"), m + ["--evals", str(oracle_cost), "--passes", str(cap),
                                      "--reference", refexr])
    rows_budget.append((name, s))

lines = []
scene_name = "built-in default scene (procedural cloud)" if default_scene else \
    "generated NanoVDB fog sphere, extinction scale %s" % os.environ.get("SCALE", "20")
lines.append("Scene: %s, %sx%s (max extinction %.4g), "
             "grid %s^3, %s threads. Reference: oracle, %s passes (%.1f s)."
             % (scene_name, W, H, cmax, RES, rows_equal[0][1]["threads"], ref_passes,
                ref["seconds"]))
lines.append("")
lines.append("Equal passes (%s passes x 1 spp):" % passes)
lines.append("")
lines.append("| mode | time (s) | density evaluations | evals/pixel/pass | probes | exceeded | RMSE vs reference |")
lines.append("|---|---:|---:|---:|---:|---:|---:|")
npx = int(W) * int(H)
for name, s in rows_equal:
    label = name if name != "constant" else "constant:%.3g" % cmax
    lines.append("| %s | %.2f | %d | %.2f | %d | %.3f%% | %.5f |" % (
        label, s["seconds"], s["evaluations"], s["evaluations"] / npx / s["passes"], s.get("probes", 0),
        100.0 * s["exceeded"] / max(1, s["evaluations"]), s["rmse"]))
lines.append("")
lines.append("Equal cost (budget: %d density evaluations = the oracle's %d passes; at most %d passes):"
             % (oracle_cost, budget_passes, cap))
lines.append("")
lines.append("| mode | passes reached | density evaluations | time (s) | RMSE vs reference |")
lines.append("|---|---:|---:|---:|---:|")
for name, s in rows_budget:
    label = name if name != "constant" else "constant:%.3g" % cmax
    lines.append("| %s | %d | %d | %.2f | %.5f |" % (label, s["passes"], s["evaluations"], s["seconds"], s["rmse"]))
text = "\n".join(lines) + "\n"
with open(os.path.join(out, "compare.md"), "w") as f:
    f.write(text)
print(text)

if png_out:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 1 + len(rows_budget), figsize=(3 * (1 + len(rows_budget)), 3.4))
    panels = [("reference (oracle, %s passes)" % ref_passes, "reference", None)] + \
             [(n, "budget_" + n, s) for n, s in rows_budget]
    for ax, (title, name, s) in zip(axes, panels):
        ax.imshow(mpimg.imread(os.path.join(out, name.replace(":", "_") + ".png")))
        ax.axis("off")
        if s is not None:
            label = title if title != "constant" else "constant:%.3g" % cmax
            title = "%s\n%d passes, RMSE %.4f" % (label, s["passes"], s["rmse"])
        ax.set_title(title, fontsize=10)
    fig.suptitle("equal cost: %.3g density evaluations each" % oracle_cost, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    fig.savefig(png_out, dpi=72)
