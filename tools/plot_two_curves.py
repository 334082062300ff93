#!/usr/bin/python3
"""Figure and table of the two-curve line (examples/two-curves/line.yaml; docs/two-curves.md).

Reads the output directory of the run and the steady-arm table of `railcosim check --supports`,
writes docs/figures/two-curves-line.png (track curvature, contact force, lateral contact position on
the strip against the staggers, steady-arm angles, along the whole line, for one run or two) and
prints the markdown tables of docs/two-curves.md: the statistics of the run's window and of each stretch of the line
(straights and curves), which the window's whole-line figures would average away.

Usage (from the repository root; the second run, the layout variant, is optional):
    build/bin/railcosim run examples/two-curves/line.yaml -o /tmp/two-curves --no-report -q
    build/bin/railcosim run examples/two-curves/line-b2-200.yaml -o /tmp/two-curves-b2-200 --no-report -q
    /usr/bin/python3 tools/plot_two_curves.py /tmp/two-curves /tmp/two-curves-b2-200

Needs numpy, matplotlib and h5py (Debian's python3-*, i.e. /usr/bin/python3).
"""
import csv
import json
import os
import subprocess
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_curve_insertion import MAX_ANGLE_DEG, mark_supports, parse_supports, save  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TRACK = os.path.join(ROOT, "examples", "two-curves", "track.csv")
# Stretches of the assumed track (header of track.csv): straight 300, clothoid 150, R 6000 left 500,
# clothoid 150, straight 500, clothoid 150, R 2500 right 450, clothoid 150, straight 300.
FORCE_YLIM = (-150.0, 900.0)
STRETCHES = [("straight", 0, 300), ("transition", 300, 450), ("R 6000 m left", 450, 950),
             ("transition", 950, 1100), ("straight (overlap 1096–1276 m)", 1100, 1600), ("transition", 1600, 1750),
             ("R 2500 m right", 1750, 2200), ("transition", 2200, 2350), ("straight", 2350, 2650)]


def stats(force_filtered, force_raw):
    """EN 50367 statistics of one stretch (the same definitions as post/statistics.cpp)."""
    m, s = float(np.mean(force_filtered)), float(np.std(force_filtered))
    loss = 100.0 * float(np.mean(force_raw <= 0.0))
    return m, s, float(np.max(force_filtered)), float(np.min(force_filtered)), loss


def load(run):
    """Summary, steady arms (from `railcosim check --supports` on the run's case) and channels of a run."""
    summary = json.load(open(os.path.join(run, "summary.json")))
    case = summary["case_file"]
    if not os.path.isabs(case):
        case = os.path.join(ROOT, case)
    text = subprocess.run([os.path.join(ROOT, "build", "bin", "railcosim"), "check", "--supports", case], check=True,
                          capture_output=True, text=True, cwd=ROOT).stdout
    arms, arm_summary = parse_supports(text)
    p = summary["pantographs"][0]
    with h5py.File(os.path.join(run, "results.h5"), "r") as f:
        if not f.attrs.get("complete", 1):
            print(f"warning: {run}: run incomplete", file=sys.stderr)
        g = f[f"pantographs/{p['name']}"]
        d = {k: g[k][()] for k in ("position", "force_raw", "force_filtered", "lateral_on_strip")}
    return {"name": os.path.basename(summary["case_file"]), "summary": summary, "p": p, "arms": arms,
            "arm_summary": arm_summary, "d": d}


def print_tables(r):
    p, d, arms = r["p"], r["d"], r["arms"]
    window = tuple(p["window_m"])
    print(f"{r['name']}: window {window[0]:.0f}–{window[1]:.0f} m: Fm {p['mean_N']:.2f} N, σ {p['std_N']:.2f} N, "
          f"Fm+3σ {p['stat_max_N']:.2f} N, Fm−3σ {p['stat_min_N']:.2f} N, max {p['max_N']:.2f} N, "
          f"min {p['min_N']:.2f} N, loss {p['loss_of_contact_percent']:.3f} %, "
          f"uplift {1e3 * p['max_uplift_at_support_m']:.1f} mm, EN 50367 {'pass' if p['en50367']['pass'] else 'FAIL'}")
    print(f"steady arms: {r['arm_summary']}\n")
    print("| stretch | s (m) | Fm (N) | σ (N) | max (N) | min (N) | loss (%) | steepest arm (°) |")
    print("|---|---|---|---|---|---|---|---|")
    for name, a, b in STRETCHES:
        lo, hi = max(a, window[0]), min(b, window[1])
        if hi - lo < 50.0:  # less than a span of the stretch in the window: no statistic to speak of
            continue
        sel = (d["position"] >= lo) & (d["position"] < hi)
        m, s, mx, mn, loss = stats(d["force_filtered"][sel], d["force_raw"][sel])
        steep = max((x["angle_deg"] for x in arms if lo <= x["s"] < hi and not x["end"]), default=float("nan"))
        print(f"| {name} | {lo:.0f}–{hi:.0f} | {m:.2f} | {s:.2f} | {mx:.2f} | {mn:.2f} | {loss:.3f} | {steep:.1f} |")
    print()


def main():
    if len(sys.argv) not in (2, 3):
        raise SystemExit(__doc__)
    runs = [load(r) for r in sys.argv[1:]]
    for r in runs:
        print_tables(r)
    with open(TRACK) as t:
        rows = [r for r in csv.reader(line for line in t if not line.startswith("#"))]
    track = np.array([[float(x) for x in r] for r in rows[1:]])

    first = runs[0]
    window = tuple(first["p"]["window_m"])
    lo, hi = first["d"]["position"][0], first["d"]["position"][-1]
    n = len(runs)
    fig, axes = plt.subplots(2 + 2 * n, 1, figsize=(10, 4.2 + 3.3 * n), sharex=True,
                             gridspec_kw={"height_ratios": [0.9] + [1.7] * n + [1.5] * n + [1.2]})
    a0, force_axes, lateral_axes, a3 = axes[0], axes[1:1 + n], axes[1 + n:1 + 2 * n], axes[-1]
    a0.plot(track[:, 0], 1e3 * track[:, 1], color="k", lw=1.0)
    a0.set_ylabel("curvature\n(1/km, + left)")
    a0.set_title(f"{first['summary']['case']}: {first['summary']['speed_kmh']:.0f} km/h", fontsize=8.5, loc="left")
    colours = ["tab:blue", "tab:purple"]
    for r, ax, col in zip(runs, force_axes, colours):
        d, p = r["d"], r["p"]
        ax.plot(d["position"], d["force_raw"], color=col, lw=0.3, alpha=0.35, label="raw")
        ax.plot(d["position"], d["force_filtered"], color=col, lw=0.8, label="filtered 0–20 Hz")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.axhline(350.0, color="k", lw=0.6, ls="--")
        ax.set_ylim(*FORCE_YLIM)
        # Raw peaks above the axis (the stiff spots): marked with their value at each support.
        for s0 in [x["s"] for x in r["arms"] if lo <= x["s"] <= hi]:
            m = np.abs(d["position"] - s0) <= 10.0
            if not m.any():
                continue
            i = np.flatnonzero(m)[np.argmax(d["force_raw"][m])]
            if d["force_raw"][i] > FORCE_YLIM[1]:
                ax.annotate(f"{d['force_raw'][i]:.0f}", (d["position"][i], FORCE_YLIM[1]), xytext=(2, -9),
                            textcoords="offset points", fontsize=7, color=col, ha="left")
        ax.set_title(f"{r['name']}: window {window[0]:.0f}–{window[1]:.0f} m: Fm {p['mean_N']:.1f} N, "
                     f"σ {p['std_N']:.1f} N, max {p['max_N']:.1f} N, loss {p['loss_of_contact_percent']:.2f} %; "
                     f"raw peaks above the axis marked (N)", fontsize=8, loc="left")
        ax.set_ylabel("contact force (N)")
        ax.legend(loc="upper right", fontsize=7.5, ncol=2)
    for r, ax, col in zip(runs, lateral_axes, ["tab:green", "tab:olive"]):
        ax.plot(r["d"]["position"], 1e3 * r["d"]["lateral_on_strip"], color=col, lw=0.8,
                label=f"contact point on the strip ({r['name']})")
        ax.plot([x["s"] for x in r["arms"]], [x["stagger_mm"] for x in r["arms"]], ls="none", marker="x", color="k",
                ms=4, label="stagger at the supports (track frame)")
        ax.set_ylabel("lateral position (mm)")
        ax.legend(loc="lower right", fontsize=7.5, ncol=2)
    for r, col, marker in zip(runs, ["tab:red", "tab:purple"], ["o", "s"]):
        arms = r["arms"]
        push = [x for x in arms if x["arm"] == "push-off"]
        a3.plot([x["s"] for x in arms], [x["angle_deg"] for x in arms], ls="none", marker=marker, ms=3.5, color=col,
                label=f"{r['name']}: pull-off")
        a3.plot([x["s"] for x in push], [x["angle_deg"] for x in push], ls="none", marker=marker, ms=7, mfc="none",
                mec=col, label=f"{r['name']}: push-off")
    a3.axhline(MAX_ANGLE_DEG, color="k", lw=0.6, ls="--")
    a3.set_ylabel("steady-arm angle (deg)")
    a3.legend(loc="upper right", fontsize=7, ncol=2)
    for ax in axes:
        ax.axvspan(*window, color="0.94", zorder=0)
        ax.grid(alpha=0.3, lw=0.4)
    for r, ax in zip(runs + runs, list(force_axes) + list(lateral_axes)):
        mark_supports(ax, r["arms"], lo, hi)
    a3.set_xlim(lo, hi)
    a3.set_xlabel("position along the track (m); shaded: analysis window; dotted: supports; dashed: 350 N, 20°")
    fig.tight_layout()
    out = os.path.join(ROOT, "docs", "figures", "two-curves-line.png")
    save(fig, out)
    print(f"wrote {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
