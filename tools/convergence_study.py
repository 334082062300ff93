#!/usr/bin/python3
"""Convergence study of the EN 50318 statistics in the time step and the mesh (docs/convergence.md).

Runs examples/en50318/{250,300}kmh.yaml with the time step and the elements between droppers
overridden, and prints a markdown table of every EN 50318 statistic with its change relative to
the reference run (half the default step, or twice the default mesh). Usage:
    /usr/bin/python3 tools/convergence_study.py [build/bin/railcosim] > table.md
"""
import json
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "bin", "railcosim")
# (elements between droppers, time step in ms). DEFAULT is railcosim's default; FORMER are the
# defaults before it: (12, 0.25) until the morning of 2026-12-14, then (24, 0.25).
DEFAULT = (24, 0.125)
FORMER = [(24, 0.25), (12, 0.25)]
VARIANTS = [(6, 1.0), (6, 0.25), (12, 0.5), (12, 0.25), (12, 0.125), (24, 0.5), (24, 0.25), (24, 0.125),
            (24, 0.0625), (48, 0.25), (48, 0.125)]
# Further runs at 300 km/h, the speed where the 1 % rule is hard to meet: candidate settings with a
# longer step than the default (cheaper if they met the rule), and the finer runs that test them.
CANDIDATES_300 = [(24, 0.2), (24, 0.1), (32, 0.25), (32, 0.2), (32, 0.125), (32, 0.1), (48, 0.2), (64, 0.25),
                  (64, 0.2)]
JOBS = 2  # runs at a time (one core each)
KEYS = [("mean_N", "Fm"), ("std_N", "σ"), ("stat_max_N", "Fm+3σ"), ("stat_min_N", "Fm−3σ"),
        ("max_N", "max"), ("min_N", "min"), ("max_uplift_at_support_m", "uplift")]


def run(speed, mesh, dt_ms, work):
    text = open(os.path.join(ROOT, "examples", "en50318", f"{speed}kmh.yaml")).read()
    text, count = re.subn(r"mesh: \{ elements_between_droppers: \d+ \}", f"mesh: {{ elements_between_droppers: {mesh} }}", text)
    assert count == 1, "the example's mesh line was not found"
    text = text.replace("simulation:\n", f"simulation:\n  time_step: \"{dt_ms} ms\"\n", 1)
    case = os.path.join(work, f"c_{speed}_{mesh}_{dt_ms}.yaml")
    open(case, "w").write(text)
    out = os.path.join(work, f"o_{speed}_{mesh}_{dt_ms}")
    subprocess.run([BINARY, "run", case, "-o", out, "-q", "--no-report"], check=True, stdout=subprocess.DEVNULL)
    s = json.load(open(os.path.join(out, "summary.json")))
    p = s["pantographs"][0]
    return {k: p[k] * (1e3 if k.endswith("_m") else 1.0) for k, _ in KEYS}, s["performance"]


def change(res, base_v, other_v):
    base, other = res[base_v][0], res[other_v][0]
    pct = [round(100.0 * (other[k] - base[k]) / abs(base[k]), 2) + 0.0 for k, _ in KEYS]  # + 0.0: no "-0.00"
    return ", ".join(f"{n} {p:+.2f} %" for (_, n), p in zip(KEYS, pct))


def main():
    with tempfile.TemporaryDirectory() as work, ThreadPoolExecutor(JOBS) as pool:
        for speed in (250, 300):
            variants = sorted(set(VARIANTS + (CANDIDATES_300 if speed == 300 else [])))
            res = dict(zip(variants, pool.map(lambda v: run(speed, v[0], v[1], work), variants)))
            print(f"\n### {speed} km/h\n")
            print("| mesh | Δt (ms) | " + " | ".join(n for _, n in KEYS) + " | CPU-independent: steps | DOFs |")
            print("|---|---|" + "---|" * len(KEYS) + "---|---|")
            for v in variants:
                stats, perf = res[v]
                cells = [f"{stats[k]:.2f}" for k, _ in KEYS]
                print(f"| {v[0]} | {v[1]} | " + " | ".join(cells) + f" | {perf['steps']} | {perf['dofs']} |")
            for base_v in [DEFAULT] + FORMER:
                name = "the default" if base_v == DEFAULT else "the former default"
                for label, other_v in ((f"halving Δt ({base_v[0]}, {base_v[1] / 2} ms)", (base_v[0], base_v[1] / 2)),
                                       (f"doubling the mesh ({2 * base_v[0]}, {base_v[1]} ms)", (2 * base_v[0], base_v[1]))):
                    print(f"\nChange of {name} {base_v} when {label}: " + change(res, base_v, other_v))
            if speed == 300:
                print("\nEvery other run whose halved-step or doubled-mesh run is in the table:\n")
                for v in variants:
                    if v == DEFAULT or v in FORMER:
                        continue
                    for label, other_v in (("halving Δt", (v[0], v[1] / 2)), ("doubling the mesh", (2 * v[0], v[1]))):
                        if other_v in res:
                            print(f"- {v} when {label}: " + change(res, v, other_v))


if __name__ == "__main__":
    main()
