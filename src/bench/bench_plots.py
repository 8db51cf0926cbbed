#!/usr/bin/env python3
"""The plots of `conifer bench`, drawn with matplotlib from its results.csv.

    python3 src/bench/bench_plots.py OUT/results.csv OUT/plots

writes into the folder:
  time_vs_error.png            the scenario with the most policies (then the most trees)
  time_vs_error_<scenario>.png each scenario with two or more policies measured against its
                               reference: frame time against
                               the error on the tree pixels, one marker per policy: the model
                               error (tree_model_rmse_4x4: the policy supersampled like the
                               reference, both on 4x4 blocks, left, with its Pareto front;
                               the 1-spp tree RMSE
                               where no model error was measured), the 1-spp tree RMSE
                               (middle) and |tree signal error| (right)
  time_vs_trees.png            frame time against trees in the scene (seed 5.2, large forests)
  scale.png                    the scale group: frame time, fragments and CPU submission time
                               against trees (10^3, 10^4, 10^5), a line per policy
  flicker.png                  excess flicker over the reference per policy, per scenario with
                               a camera motion, and the goal (auto <= 25 % of level 0's)
  plots.json                   what each plot shows (file, axes, series and their points), so
                               that tests can check the pictures against results.csv

`conifer bench` runs this after its measurements (`--no-plots` skips it). Exit codes: 0 ok,
2 a bad results.csv (the file, column or line is named), 3 matplotlib missing (Debian package
python3-matplotlib).
"""
import csv
import json
import math
import os
import re
import sys

EXIT_BAD_INPUT = 2
EXIT_NO_MATPLOTLIB = 3

REQUIRED = ["scenario", "group", "policy", "trees", "width", "height", "frame_ms_median",
            "tree_rmse", "tree_signal_error", "flicker_excess"]
# Read as numbers where present (NaN where absent: results.csv of an older bench).
OPTIONAL = ["tree_model_rmse", "tree_model_rmse_4x4", "fragments_median", "submit_ms_median", "reference_spp"]


def fail(code, message):
    print("bench_plots: " + message, file=sys.stderr)
    sys.exit(code)


def number(text):
    """A CSV number; '' (null in results.json: not measurable) is NaN."""
    if text == "":
        return math.nan
    return float(text)


def read_records(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
            header = rows[0].keys() if rows else []
    except OSError as e:
        fail(EXIT_BAD_INPUT, f"{path}: cannot read: {e.strerror}")
    if not rows:
        fail(EXIT_BAD_INPUT, f"{path}: no records")
    for column in REQUIRED:
        if column not in header:
            fail(EXIT_BAD_INPUT, f"{path}: no column '{column}'")
    records = []
    for line, row in enumerate(rows, start=2):
        r = dict(row)
        for key in REQUIRED[3:]:
            try:
                r[key] = number(row[key])
            except ValueError:
                fail(EXIT_BAD_INPUT, f"{path}:{line}: column '{key}': '{row[key]}' is not a number")
        for key in OPTIONAL:
            try:
                r[key] = number(row.get(key) or "")
            except ValueError:
                fail(EXIT_BAD_INPUT, f"{path}:{line}: column '{key}': '{row[key]}' is not a number")
        r.setdefault("reference_level", "0")
        records.append(r)
    return records


def slug(name):
    """'5.2 36 trees' -> '5_2_36_trees' (as the old C++ fileSlug)."""
    s = re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_")
    return s or "scenario"


def pareto_front(points):
    """Indices of the non-dominated (cost, error) points by increasing cost; ties keep the first."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1], i))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def strict_json(v):
    """NaN (not measurable) as null: JSON has no NaN."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: strict_json(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [strict_json(x) for x in v]
    return v


def plain_log_ticks(ax):
    """Tick labels as plain numbers (30, 100, 0.05) rather than powers of ten."""
    from matplotlib.ticker import FuncFormatter, LogLocator
    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(fmt)
        axis.set_minor_formatter(FuncFormatter(lambda v, _: ""))


def finite(v):
    return isinstance(v, float) and math.isfinite(v)


class Plotter:
    def __init__(self, out_dir, plt):
        self.out_dir = out_dir
        self.plt = plt
        self.manifest = []

    def save(self, fig, name, description):
        path = os.path.join(self.out_dir, name)
        fig.savefig(path, dpi=100)
        self.plt.close(fig)
        description["file"] = name
        self.manifest.append(description)

    def time_vs_error(self, records, scenario, name):
        rs = [r for r in records if r["scenario"] == scenario]
        # The model error where it was measured (the common 1-spp aliasing cancels in it), else
        # the 1-spp tree RMSE: the Pareto front is drawn on the first panel's error.
        model = any(finite(r["tree_model_rmse_4x4"]) for r in rs)
        key = "tree_model_rmse_4x4" if model else "tree_rmse"
        ref = rs[0]
        ref_text = f'level {ref.get("reference_level") or "0"}'
        if finite(ref["reference_spp"]):
            ref_text += f' at {int(ref["reference_spp"])} spp'
        fig, (first, middle, right) = self.plt.subplots(1, 3, figsize=(17, 5.2), constrained_layout=True)
        size = f'{int(rs[0]["width"])}x{int(rs[0]["height"])}'
        fig.suptitle(f"frame time against error on the tree pixels: {scenario} ({size}; reference {ref_text})")
        # A policy that is the reference itself (model error ~0: half-float rounding) sits on a
        # floor a third of the smallest other error, labelled so, instead of stretching the axis.
        positive = [r[key] for r in rs if finite(r[key]) and r[key] > 1e-5]
        floor = min(positive) / 3 if positive else 1e-5
        colors = self.plt.rcParams["axes.prop_cycle"].by_key()["color"]
        markers = "osD^v<>ph*X"
        series = []
        labelled = []  # (log10 x, log10 y, text) of the signs written so far
        for i, r in enumerate(rs):
            x, y0, y1, y2 = r["frame_ms_median"], r[key], r["tree_rmse"], abs(100 * r["tree_signal_error"])
            style = dict(color=colors[i % len(colors)], marker=markers[i % len(markers)], markersize=9,
                         linestyle="none", label=r["policy"])
            if finite(x) and finite(y0):
                # A policy that is the reference itself has a model error of 0: drawn at the
                # axis floor, its value written beside it.
                first.plot([x], [max(y0, floor)], **style)
                if y0 < floor:
                    first.annotate(f"{y0:.1g}: the reference itself", (x, floor), fontsize=8, xytext=(-60, 8),
                                   textcoords="offset points")
            if finite(x) and finite(y1):
                middle.plot([x], [y1], **style)
            if finite(x) and finite(y2):
                right.plot([x], [max(y2, 1e-3)], **style)
                # The axis is log of the magnitude: the sign is written beside the marker, once
                # for policies that land on the same spot with the same figure (auto and its
                # variants often do: their labels were printed over each other).
                text = f"{100 * r['tree_signal_error']:+.1f} %"
                lx, ly = math.log10(max(x, 1e-9)), math.log10(max(y2, 1e-3))
                if not any(t == text and abs(lx - ax_) < 0.06 and abs(ly - ay) < 0.06 for ax_, ay, t in labelled):
                    labelled.append((lx, ly, text))
                    right.annotate(text, (x, max(y2, 1e-3)), fontsize=8, xytext=(6, 4), textcoords="offset points")
            series.append({"name": r["policy"], "x": x, "error": y0, "tree_rmse": y1,
                           "tree_model_rmse": r["tree_model_rmse"], "tree_model_rmse_4x4": r["tree_model_rmse_4x4"],
                           "tree_signal_error_percent": y2})
        pts = [(r["frame_ms_median"], r[key]) for r in rs if finite(r["frame_ms_median"]) and finite(r[key])]
        front = [pts[i] for i in pareto_front(pts)]
        if len(front) >= 2:
            first.plot([p[0] for p in front], [max(p[1], floor) for p in front], color="0.6", linewidth=1.5,
                       zorder=0, label="Pareto front")
        for ax in (first, middle, right):
            ax.set_xscale("log")
            ax.set_yscale("log")
            plain_log_ticks(ax)
            ax.margins(0.12)
            ax.set_xlabel("frame time, median (ms, log)")
            ax.grid(True, which="both", alpha=0.3)
        if model:
            y_label = "tree model RMSE, 4x4 blocks (linear, log)"
            first.set_title("model error (supersampled like the reference)\nlower left is better")
        else:
            y_label = "tree RMSE (linear radiance, tree pixels, log)"
            first.set_title("RMSE over the tree pixels (1 spp): lower left is better")
        first.set_ylabel(y_label)
        middle.set_ylabel("tree RMSE at 1 spp (linear radiance, log)")
        middle.set_title("1-spp frame against the reference\n(includes the 1-spp aliasing)")
        right.set_ylabel("|tree signal error| (%, log)")
        right.set_title("summed tree signal (1 spp)\nagainst the reference's")
        first.legend(loc="best", fontsize=9)
        self.save(fig, name, {"kind": "time_vs_error", "scenario": scenario, "error": key,
                              "reference": ref_text, "x_label": "frame time, median (ms, log)",
                              "y_label": y_label, "series": series, "pareto_front": front})

    def scale(self, records):
        rs = [r for r in records if r["group"] == "scale" and finite(r["frame_ms_median"])]
        if not rs:
            return
        fig, axes = self.plt.subplots(1, 3, figsize=(16, 5), constrained_layout=True)
        panels = [("frame_ms_median", "frame time, median (ms, log)"),
                  ("fragments_median", "fragments shaded per frame (log)"),
                  ("submit_ms_median", "CPU submission per frame, median (ms, log)")]
        series = []
        for policy in dict.fromkeys(r["policy"] for r in rs):
            entry = {"name": policy}
            for ax, (key, label) in zip(axes, panels):
                pts = sorted((r["trees"], r[key]) for r in rs if r["policy"] == policy and finite(r[key]))
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=policy)
                entry[key] = pts
            series.append(entry)
        for ax, (key, label) in zip(axes, panels):
            ax.set_xscale("log")
            ax.set_yscale("log")
            plain_log_ticks(ax)
            ax.set_xlabel("trees in the scene (log)")
            ax.set_ylabel(label)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(loc="best", fontsize=9)
        size = f'{int(rs[0]["width"])}x{int(rs[0]["height"])}'
        fig.suptitle(f"scale group ({size}): one view, 10^3 -> 10^5 trees mostly in the far field "
                     "(goal: <= 2x frame time per 10x trees; flat submission)")
        self.save(fig, "scale.png", {"kind": "scale", "x_label": "trees in the scene (log)", "series": series})

    def time_vs_trees(self, records):
        rs = [r for r in records if r["group"] in ("5.2", "large")]
        if not rs:
            return
        fig, ax = self.plt.subplots(figsize=(8, 5), constrained_layout=True)
        series = []
        for policy in dict.fromkeys(r["policy"] for r in rs):
            pts = sorted((r["trees"], r["frame_ms_median"]) for r in rs if r["policy"] == policy)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=policy)
            series.append({"name": policy, "points": pts})
        ax.set_xscale("log")
        ax.set_yscale("log")
        plain_log_ticks(ax)
        ax.set_xlabel("trees in the scene (log)")
        ax.set_ylabel("frame time, median (ms, log)")
        ax.set_title("frame time against trees: seed 5.2 relief (36..204) and the large forests")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best", fontsize=9)
        self.save(fig, "time_vs_trees.png", {"kind": "time_vs_trees", "x_label": "trees in the scene (log)",
                                             "y_label": "frame time, median (ms, log)", "series": series})

    def flicker(self, records):
        scenarios = list(dict.fromkeys(r["scenario"] for r in records if finite(r["flicker_excess"])))
        if not scenarios:
            return
        fig, axes = self.plt.subplots(1, len(scenarios), figsize=(max(9, 6 * len(scenarios)), 5.5), squeeze=False,
                                      constrained_layout=True)
        panels = []
        for ax, scenario in zip(axes[0], scenarios):
            rs = [r for r in records if r["scenario"] == scenario and finite(r["flicker_excess"])]
            names = [r["policy"] for r in rs]
            values = [r["flicker_excess"] for r in rs]
            bars = ax.bar(range(len(rs)), values, color=["C%d" % (i % 10) for i in range(len(rs))])
            for b, v in zip(bars, values):
                ax.annotate(f"{v:.4f}", (b.get_x() + b.get_width() / 2, v), ha="center",
                            va="bottom" if v >= 0 else "top", fontsize=8)
            level0 = [r["flicker_excess"] for r in rs if r["policy"] == "level0"]
            if level0:
                ax.axhline(0.25 * level0[0], color="k", linestyle="--", linewidth=1,
                           label="goal: 25 % of level 0's excess")
                ax.legend(loc="best", fontsize=9)
            ax.axhline(0, color="0.5", linewidth=0.8)
            ax.set_xticks(range(len(rs)))
            ax.set_xticklabels(names, rotation=30, ha="right")
            ax.set_xlabel("policy (1 sample per pixel)")
            ax.set_ylabel("excess flicker (linear luma per frame)")
            ax.set_title(scenario)
            panels.append({"scenario": scenario, "policies": names, "flicker_excess": values})
        fig.suptitle("excess flicker on the tree pixels along the camera motion: mean |frame-to-frame luma "
                     "change|\nof each policy at 1 sample per pixel minus that of the supersampled level-0 reference")
        self.save(fig, "flicker.png", {"kind": "flicker", "y_label": "excess flicker", "panels": panels})


def main(argv):
    if len(argv) != 3:
        fail(EXIT_BAD_INPUT, "usage: bench_plots.py RESULTS_CSV OUT_DIR")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        fail(EXIT_NO_MATPLOTLIB, f"matplotlib is missing for {sys.executable} ({e}): install the Debian "
             "package python3-matplotlib (scripts/setup.sh does), or run the bench with --no-plots")
    records = read_records(argv[1])
    out_dir = argv[2]
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        fail(EXIT_BAD_INPUT, f"{out_dir}: cannot create the plot folder: {e.strerror}")
    p = Plotter(out_dir, plt)
    # Policies with a frame time and an error against the reference, per scenario: a scenario
    # without a reference (level 0 skipped, the scale group) has no time-vs-error plot.
    counts, trees, order = {}, {}, []
    for r in records:
        if r["scenario"] not in counts:
            order.append(r["scenario"])
            counts[r["scenario"]] = 0
        if finite(r["frame_ms_median"]) and (finite(r["tree_rmse"]) or finite(r["tree_model_rmse_4x4"])):
            counts[r["scenario"]] += 1
        trees[r["scenario"]] = r["trees"]
    multi = [s for s in order if counts[s] >= 2]
    for s in multi:
        p.time_vs_error(records, s, f"time_vs_error_{slug(s)}.png")
    if multi:
        best = max(multi, key=lambda s: (counts[s], trees[s], -order.index(s)))
        p.time_vs_error(records, best, "time_vs_error.png")
    p.time_vs_trees(records)
    p.scale(records)
    p.flicker(records)
    with open(os.path.join(out_dir, "plots.json"), "w") as f:
        json.dump(strict_json({"source": os.path.abspath(argv[1]), "plots": p.manifest}), f, indent=1)
    for d in p.manifest:
        print(os.path.join(out_dir, d["file"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
