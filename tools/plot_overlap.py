#!/usr/bin/python3
"""Tables and figures of the LN2 overlap study (thesis §13.5; docs/overlaps.md).

Reads the output directories of the runs of examples/ln2-overlap/ (one per case, named after the
case file without .yaml), prints the markdown statistics table of docs/overlaps.md, and draws
docs/figures/ln2-overlap-wires.png: the contact force of each contact wire and their sum along
the track through the overlap, for the single pantograph.

Usage (from the repository root):
    for c in examples/ln2-overlap/*-{overlap,normal}.yaml; do
        n=$(basename $c .yaml); build/bin/railcosim run $c -o /tmp/ln2runs/$n --no-report -q
    done
    /usr/bin/python3 tools/plot_overlap.py /tmp/ln2runs

Needs numpy, matplotlib and h5py (Debian's python3-*, i.e. /usr/bin/python3).
"""
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = ["single", "double-31m", "double-100m", "double-200m", "double-400m"]
OVERLAP = (918.0, 1080.0)  # supports 19-22 of the grid: the overlap of sections 1 and 2


def table(runs):
    print("| window | case | pantograph | Fm (N) | σ (N) | Fm+3σ (N) | Fm−3σ (N) | max (N) | min (N) | loss (%) | "
          "uplift (mm) | section1 / section2 in contact (% of window) | EN 50367 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for window in ["normal", "overlap"]:
        for case in CASES:
            path = os.path.join(runs, f"{case}-{window}", "summary.json")
            if not os.path.exists(path):
                print(f"| {window} | {case} | (not run) |||||||||||")
                continue
            s = json.load(open(path))
            for p in s["pantographs"]:
                wires = p.get("wires", [])
                share = " / ".join(f"{w['contact_time_percent']:.1f}" for w in wires)
                ok = "pass" if p["en50367"]["pass"] else "FAIL: " + ", ".join(
                    c["quantity"] for c in p["en50367"]["criteria"] if not c["pass"])
                partial = " (part)" if p.get("window_partial") else ""
                print(f"| {window} | {case} | {p['name']}{partial} | {p['mean_N']:.2f} | {p['std_N']:.2f} | "
                      f"{p['stat_max_N']:.2f} | {p['stat_min_N']:.2f} | {p['max_N']:.2f} | {p['min_N']:.2f} | "
                      f"{p['loss_of_contact_percent']:.3f} | {1e3 * p['max_uplift_at_support_m']:.1f} | {share} | {ok} |")


def figure(runs):
    path = os.path.join(runs, "single-overlap", "results.h5")
    if not os.path.exists(path):
        return
    with h5py.File(path, "r") as h:
        g = h["pantographs/cx"]
        pos = g["position"][()]
        total = g["force_raw"][()]
        wires = {name: g["wires"][name]["force_raw"][()] for name in g["wires"]}
    wires = {k: v for k, v in wires.items() if np.any(v > 0)}  # sections the run never touched: left out
    both = np.ones_like(pos, dtype=bool)
    for f in wires.values():
        both &= f > 0
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.4))
    spans = [(OVERLAP[0] - 60, OVERLAP[1] + 60, "through the overlap")]
    if both.any():  # zoom on the transfer, where both wires touch the strip
        mid = 0.5 * (pos[both].min() + pos[both].max())
        spans.append((mid - 12, mid + 12, "the transfer: both wires on the strip"))
    for ax, (a, b, what) in zip(axes, spans):
        sel = (pos > a) & (pos < b)
        ax.axvspan(*OVERLAP, color="0.93", label="overlap spans")
        ax.plot(pos[sel], total[sel], color="0.55", lw=2.2, label="sum on the strip (raw)")
        for name, f in sorted(wires.items()):
            ax.plot(pos[sel], f[sel], lw=0.8, label=f"{name} (raw)")
        for k in range(int(a // 54), int(b // 54) + 2):
            if a <= 54.0 * k <= b:
                ax.axvline(54.0 * k, color="0.5", lw=0.6, ls=":")
        ax.set_xlim(a, b)
        ax.set_xlabel("track position (m)")
        ax.set_ylabel("contact force (N)")
        ax.set_title(f"LN2 overlap, CX pantograph at 300 km/h, {what} (supports dotted)", fontsize=10)
        ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    out = os.path.join(ROOT, "docs", "figures", "ln2-overlap-wires.png")
    fig.savefig(out, dpi=100)
    print(f"\nwrote {os.path.relpath(out, ROOT)}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    table(sys.argv[1])
    figure(sys.argv[1])
