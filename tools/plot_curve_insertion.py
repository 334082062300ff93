#!/usr/bin/python3
"""Figures and tables of the curve-insertion study (thesis §16.6.2; docs/curve-insertion.md).

Reads the output directories of the four runs of examples/curve-insertion/ and the steady-arm
tables of `railcosim check --supports`, writes the figures docs/figures/curve-insertion-*.png and
prints the markdown tables of docs/curve-insertion.md (statistics, steady-arm summary) to stdout.

Usage (from the repository root, after the four runs):
    for c in straight r6000 r4000 r4000-stagger-200-0; do
        build/bin/railcosim check --supports examples/curve-insertion/$c.yaml > /tmp/curve/check-$c.txt
        build/bin/railcosim run examples/curve-insertion/$c.yaml -o /tmp/curve/$c --no-report -q
    done
    /usr/bin/python3 tools/plot_curve_insertion.py /tmp/curve/straight /tmp/curve/r6000 \
        /tmp/curve/r4000 /tmp/curve/r4000-stagger-200-0 [--checks /tmp/curve/check-straight.txt ...]

Each run directory must hold summary.json and results.h5. Without --checks, the steady-arm table
of each case is produced by running `railcosim check --supports` on the case file named in the
run's summary.json (case_file, relative to the repository root); --binary selects the railcosim
binary (default build/bin/railcosim). Needs numpy, matplotlib and h5py.
"""
import argparse
import io
import json
import math
import os
import re
import subprocess
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402  (Pillow, a dependency of matplotlib)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DPI = 110
# Requisites of thesis ref. [43] quoted in §16.6.2.
MIN_LATERAL_N = 80.0
MAX_ANGLE_DEG = 20.0
LABELS = {
    "straight": "straight, ±200 mm",
    "r6000": "R 6000 m, ±200 mm",
    "r4000": "R 4000 m, ±200 mm",
    "r4000-stagger-200-0": "R 4000 m, (+200, 0) mm",
}
# The 22 modelled spans of 55 m (the entry and exit spans lie outside).
TRACK_SPAN = (0.0, 1210.0)
FORCE_YLIM = (-150.0, 700.0)
COLOURS = ["tab:blue", "tab:green", "tab:red", "tab:purple"]


def parse_supports(text):
    """Rows of the steady-arm table of `railcosim check --supports`, and its summary line."""
    rows, summary, in_table = [], "", False
    for line in text.splitlines():
        if line.startswith("steady arms"):
            summary = line[len("steady arms"):].strip()
        if line.startswith("s (m)") and "lateral force" in line:
            in_table = True
            continue
        if not in_table or not line.strip():
            continue
        # columns: s, section, radius, stagger, mast, lateral, vertical, angle, arm
        m = re.match(r"\s*(-?[\d.]+)\s+(\d+)\s+(inf|[\d.]+)\s+(-?[\d.]+)\s+(left|right)\s+(-?[\d.]+)\s+(-?[\d.]+)"
                     r"\s+(-?[\d.]+)\s+(pull-off|push-off)(.*)$", line)
        if not m:
            continue
        rows.append({
            "k": len(rows), "section": int(m.group(2)), "s": float(m.group(1)),
            "radius": math.inf if m.group(3) == "inf" else float(m.group(3)),
            "stagger_mm": float(m.group(4)), "mast": m.group(5),
            "lateral_N": float(m.group(6)), "vertical_N": float(m.group(7)), "angle_deg": float(m.group(8)),
            "arm": m.group(9), "end": "wire end" in m.group(10),
            # the printed text, to quote numbers exactly as the tool prints them
            "text": {"lateral": m.group(6), "vertical": m.group(7), "angle": m.group(8), "stagger": m.group(4)},
        })
    if not rows:
        raise SystemExit("no steady-arm table found: is this the output of `railcosim check --supports`?")
    return rows, summary


def load_case(run_dir, check_file, binary):
    key = os.path.basename(os.path.normpath(run_dir))
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    if check_file:
        text = open(check_file).read()
    else:
        case_file = summary["case_file"]
        if not os.path.isabs(case_file):
            case_file = os.path.join(ROOT, case_file)
        text = subprocess.run([binary, "check", "--supports", case_file], check=True, capture_output=True,
                              text=True, cwd=ROOT).stdout
    arms, arm_summary = parse_supports(text)
    with h5py.File(os.path.join(run_dir, "results.h5"), "r") as f:
        if not f.attrs.get("complete", 1):
            print(f"warning: {run_dir}: run incomplete", file=sys.stderr)
        name = summary["pantographs"][0]["name"]
        g = f[f"pantographs/{name}"]
        data = {k: g[k][()] for k in ("position", "force_raw", "force_filtered", "lateral_on_strip", "head_height")}
        data["support_s"] = f["supports/position"][()]
        data["support_max_uplift"] = f["supports/max_uplift"][()]
    return {"key": key, "label": LABELS.get(key, key), "summary": summary, "p": summary["pantographs"][0],
            "arms": arms, "arm_summary": arm_summary, "data": data}


def save(fig, out):
    """PNG at DPI, reduced to a 256-colour palette (line plots lose nothing visible; files stay small)."""
    buf = io.BytesIO()
    fig.savefig(buf, dpi=DPI, format="png")
    plt.close(fig)
    buf.seek(0)
    Image.open(buf).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(out, optimize=True)


def mark_supports(ax, arms, lo, hi):
    for a in arms:
        if lo <= a["s"] <= hi:
            ax.axvline(a["s"], color="0.6", lw=0.6, ls=":", zorder=0)


def fig_force(cases, out, window, span):
    fig, axes = plt.subplots(len(cases), 1, figsize=(9, 2.1 * len(cases) + 0.6), sharex=True, sharey=True)
    lo, hi = span
    for ax, c, col in zip(axes, cases, COLOURS):
        d = c["data"]
        ax.axvspan(*window, color="0.92", zorder=0)
        mark_supports(ax, c["arms"], lo, hi)
        ax.plot(d["position"], d["force_raw"], color=col, lw=0.4, alpha=0.35, label="raw")
        ax.plot(d["position"], d["force_filtered"], color=col, lw=1.0, label="filtered 0–20 Hz")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.axhline(350.0, color="k", lw=0.6, ls="--")
        # Raw peaks above the axis (the stiff spots of the 4000 m case): marked with their value.
        raw = d["force_raw"]
        for s0 in [a["s"] for a in c["arms"] if lo <= a["s"] <= hi]:
            m = np.abs(d["position"] - s0) <= 27.5
            i = np.flatnonzero(m)[np.argmax(raw[m])]
            if raw[i] > FORCE_YLIM[1]:
                ax.annotate(f"raw {raw[i]:.0f} N", (d["position"][i], FORCE_YLIM[1]), xytext=(3, -9),
                            textcoords="offset points", fontsize=7, color=col, ha="left")
        p = c["p"]
        ax.set_title(f"{c['label']}:  Fm {p['mean_N']:.2f} N, σ {p['std_N']:.2f} N, max {p['max_N']:.2f} N, "
                     f"min {p['min_N']:.2f} N, loss {p['loss_of_contact_percent']:.3f} %", fontsize=8.5, loc="left")
        ax.set_ylabel("contact force (N)")
        ax.grid(alpha=0.3, lw=0.4)
    axes[0].legend(loc="upper right", fontsize=7.5, ncol=2)
    axes[-1].set_xlim(lo, hi)
    axes[-1].set_ylim(*FORCE_YLIM)
    axes[-1].set_xlabel("pantograph position along the track (m); dotted: supports, shaded: window 660–770 m, "
                        "dashed: 350 N")
    fig.tight_layout()
    save(fig, out)


def fig_arms(cases, out, window, run_span, track_span):
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(9, 8.4), sharex=True)
    offsets = np.linspace(-4.5, 4.5, len(cases))  # small shifts so that coinciding markers stay visible
    for c, col, dx in zip(cases, COLOURS, offsets):
        arms = [a for a in c["arms"] if track_span[0] <= a["s"] <= track_span[1]]
        s = np.array([a["s"] for a in arms]) + dx
        lat = np.array([a["lateral_N"] for a in arms])
        ang = np.array([a["angle_deg"] for a in arms])
        ver = np.array([a["vertical_N"] for a in arms])
        push = np.array([a["arm"] == "push-off" for a in arms])
        a1.plot(s, lat, color=col, lw=0.8, marker="o", ms=3.5, label=c["label"])
        a1.plot(s[push], lat[push], ls="none", marker="o", ms=6, mfc="none", mec=col)
        a2.plot(s, ang, color=col, lw=0.8, marker="o", ms=3.5)
        a3.plot(s, ver, color=col, lw=0.8, marker="o", ms=3.5)
    for ax in (a1, a2, a3):
        ax.axvspan(*run_span, color="0.96", zorder=0)
        ax.axvspan(*window, color="0.88", zorder=0)
        ax.grid(alpha=0.3, lw=0.4)
    a1.axhline(0.0, color="k", lw=0.6)
    for y in (MIN_LATERAL_N, -MIN_LATERAL_N):
        a1.axhline(y, color="k", lw=0.6, ls="--")
    a2.axhline(MAX_ANGLE_DEG, color="k", lw=0.6, ls="--")
    a1.set_ylabel("lateral force (N)\n+ away from the mast (pull-off)")
    a2.set_ylabel("steady-arm angle\nto the horizontal (deg)")
    a3.set_ylabel("vertical force (N)")
    a1.legend(fontsize=7.5, ncol=2, loc="upper left")
    a1.set_title("Steady arms at initialisation (railcosim check --supports). Open circles: push-off; dashed: "
                 "|F_lat| = 80 N, 20°", fontsize=8.5, loc="left")
    a3.set_xlabel("support position along the track (m); light: run 440–880 m, dark: window 660–770 m")
    a3.set_xlim(track_span[0] - 15, track_span[1] + 15)
    fig.tight_layout()
    save(fig, out)


def fig_lateral(cases, out, window, span):
    fig, axes = plt.subplots(len(cases), 1, figsize=(9, 1.75 * len(cases) + 0.6), sharex=True, sharey=True)
    lo, hi = span
    for ax, c, col in zip(axes, cases, COLOURS):
        d = c["data"]
        ax.axvspan(*window, color="0.92", zorder=0)
        mark_supports(ax, c["arms"], lo, hi)
        ax.plot(d["position"], 1e3 * d["lateral_on_strip"], color=col, lw=1.0, label="contact point on the strip")
        arms = [a for a in c["arms"] if lo <= a["s"] <= hi]
        ax.plot([a["s"] for a in arms], [a["stagger_mm"] for a in arms], ls="none", marker="x", color="k", ms=5,
                label="design stagger at the support")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel("lateral (mm)\n+ left")
        ax.set_title(c["label"], fontsize=8.5, loc="left")
        ax.grid(alpha=0.3, lw=0.4)
    axes[0].legend(loc="upper right", fontsize=7.5, ncol=2)
    axes[-1].set_xlim(lo, hi)
    axes[-1].set_xlabel("pantograph position along the track (m); the curve turns left (+), so − is the outside")
    fig.tight_layout()
    save(fig, out)


def fig_uplift(cases, out, window, span):
    fig, ax = plt.subplots(figsize=(9, 3.2))
    offsets = np.linspace(-4.5, 4.5, len(cases))
    for c, col, dx in zip(cases, COLOURS, offsets):
        d = c["data"]
        m = (d["support_s"] >= span[0]) & (d["support_s"] <= span[1])
        ax.plot(d["support_s"][m] + dx, 1e3 * d["support_max_uplift"][m], color=col, lw=0.8, marker="o", ms=3.5,
                label=c["label"])
    ax.axvspan(*window, color="0.92", zorder=0)
    ax.set_ylabel("max uplift at support (mm)")
    ax.set_xlabel("support position along the track (m); shaded: window 660–770 m")
    ax.set_title("Largest contact-wire uplift at each support over the run (results.h5 /supports/max_uplift)",
                 fontsize=8.5, loc="left")
    ax.grid(alpha=0.3, lw=0.4)
    ax.legend(fontsize=7.5, ncol=2)
    fig.tight_layout()
    save(fig, out)


def criteria(p):
    return {c["quantity"]: c for c in p["en50367"]["criteria"]}


def print_tables(cases, window):
    print("### Statistics (filtered 0–20 Hz, window %g–%g m; loss of contact from the raw force)\n" % window)
    hdr = ["case", "Fm (N)", "σ (N)", "Fm+3σ (N)", "Fm−3σ (N)", "max (N)", "min (N)", "loss (%)",
           "uplift (mm), at", "EN 50367: Fm ≤ 157.3 N", "σ < 0.3 Fm", "Fmax < 350 N", "uplift ≤ 120 mm"]
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for c in cases:
        p = c["p"]
        cr = criteria(p)
        flags = [("pass" if cr[q]["pass"] else "**FAIL**") for q in
                 ("mean contact force Fm", "standard deviation sigma", "maximum contact force Fmax",
                  "contact wire uplift at steady arm")]
        print("| " + " | ".join([
            c["label"], f"{p['mean_N']:.2f}", f"{p['std_N']:.2f}", f"{p['stat_max_N']:.2f}", f"{p['stat_min_N']:.2f}",
            f"{p['max_N']:.2f}", f"{p['min_N']:.2f}", f"{p['loss_of_contact_percent']:.3f}",
            f"{1e3 * p['max_uplift_at_support_m']:.2f}, {p['max_uplift_support_position_m']:.1f} m"] + flags) + " |")
    print("\n### Steady arms (railcosim check --supports)\n")
    hdr = ["case", "tool's summary line", "smallest |F_lat| in the 22 spans (N), at", "steepest arm (deg), at",
           "pull-off / push-off in the 22 spans (0–1210 m)", "at 715 m: F_lat (N), F_z (N), angle (deg), arm"]
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    for c in cases:
        arms = [a for a in c["arms"] if TRACK_SPAN[0] <= a["s"] <= TRACK_SPAN[1]]
        small = min(arms, key=lambda a: abs(a["lateral_N"]))
        steep = max(arms, key=lambda a: a["angle_deg"])
        npull = sum(a["arm"] == "pull-off" for a in arms)
        c715 = next(a for a in arms if abs(a["s"] - 715.0) < 1e-6)
        t = c715["text"]
        print("| " + " | ".join([
            c["label"], c["arm_summary"], f"{small['text']['lateral']} at {small['s']:.0f} m",
            f"{steep['text']['angle']} at {steep['s']:.0f} m", f"{npull} / {len(arms) - npull}",
            f"{t['lateral']}, {t['vertical']}, {t['angle']}, {c715['arm']}"]) + " |")


def print_support_table(cases, lo, hi):
    print(f"\n### Steady arms from {lo:g} m to {hi:g} m: lateral force (N), vertical force (N), angle (deg), "
          "P = pull-off / p = push-off\n")
    hdr = ["s (m)", "R (m), R 4000 track"] + [c["label"] for c in cases]
    print("| " + " | ".join(hdr) + " |")
    print("|" + "---|" * len(hdr))
    ref = [a for a in cases[-1]["arms"] if lo <= a["s"] <= hi]
    for i, a0 in enumerate(ref):
        cells = [f"{a0['s']:.0f}", "∞" if math.isinf(a0["radius"]) else f"{a0['radius']:.0f}"]
        for c in cases:
            a = next(x for x in c["arms"] if abs(x["s"] - a0["s"]) < 1e-6)
            t = a["text"]
            cells.append(f"{t['lateral']}, {t['vertical']}, {t['angle']}° {'P' if a['arm'] == 'pull-off' else 'p'}")
        print("| " + " | ".join(cells) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="run output directories (summary.json, results.h5)")
    ap.add_argument("--checks", nargs="+", help="outputs of `railcosim check --supports`, one per run, same order")
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "bin", "railcosim"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "figures"), help="directory of the PNGs")
    args = ap.parse_args()
    if args.checks and len(args.checks) != len(args.runs):
        ap.error("--checks needs one file per run directory")
    cases = [load_case(r, args.checks[i] if args.checks else None, args.binary) for i, r in enumerate(args.runs)]
    window = tuple(cases[0]["p"]["window_m"])
    pos = cases[0]["data"]["position"]
    span = (float(np.floor(pos.min())), float(np.ceil(pos.max())))
    os.makedirs(args.out, exist_ok=True)
    outs = {
        "force": os.path.join(args.out, "curve-insertion-contact-force.png"),
        "arms": os.path.join(args.out, "curve-insertion-steady-arms.png"),
        "lateral": os.path.join(args.out, "curve-insertion-lateral-on-strip.png"),
        "uplift": os.path.join(args.out, "curve-insertion-uplift.png"),
    }
    fig_force(cases, outs["force"], window, span)
    fig_arms(cases, outs["arms"], window, span, TRACK_SPAN)
    fig_lateral(cases, outs["lateral"], window, span)
    fig_uplift(cases, outs["uplift"], window, span)
    print_tables(cases, window)
    print_support_table(cases, 220.0, span[1])
    for o in outs.values():
        print(f"\nwrote {os.path.relpath(o, ROOT)} ({os.path.getsize(o) / 1024:.0f} kB)", file=sys.stderr)


if __name__ == "__main__":
    main()
