#!/usr/bin/python3
"""Bit-identity check of two railcosim binaries over every example case (issue 20).

Runs each case under examples/ shortened the same way for both binaries, with --no-report, in the
three --cosim modes (none, in-process, processes), and compares:
  - the exit code and the error message (a mode a case does not allow must fail the same way);
  - every CSV file byte for byte (cmp); where the bytes differ, value for value: the header names and
    every field as text (numbers are written in their shortest round-trip form, so equal text is
    the same double), read with either separator (", " before issue 22, "," after) — such a file
    is reported "identical values, separator differs";
  - summary.json with the wall-clock and CPU-time fields and the build's railcosim_commit removed (wall_s,
    initialisation_s, real_time_factor, cpu_s, cpu_per_simulated_s),
    and without what issue 22 changed by design: keys B has and A lacks (warnings, verdict, ...)
    and the en50367 block (its new criteria and verdict rules);
  - every dataset of results.h5, value for value to the bit (NaN equal to NaN of the same bits);
  - the exit code, and the error message without the "railcosim: warning:" lines (issue 22 prints
    warnings also with -q);
and B's in-process run with B's processes run of each case (the same MB side in both).

Shortening (the same for A and B): the run covers LENGTH metres (default 10 m) and the assessment
window its middle 60 % (a vehicle case: `simulation.length` from its own start). Where the case's window is given by position, the run is centred on the
window (so that an overlap case runs under two contact wires), never starting before the case's
own start (the pantograph offsets stay inside the catenary) nor ending after its end.

Usage:
  tools/check_bit_identity.py A B [--length 10] [--only SUBSTRING,...] [--modes none,in-process,processes]
                                  [--keep DIR] [--cache-a]
A is normally the reference binary (/work/coord/ref/bin/railcosim), B the build under test.
--cache-a keeps A's outputs in DIR/A and reuses them when the shortened case and A's binary are
unchanged (A is a frozen reference build). Exit code 0 when everything is identical, 1 otherwise.
"""
import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Not results: the wall clock, the process's peak memory, and the commit the binary was built from
# (two builds differ in it by design).
WALL_CLOCK = {"wall_s", "initialisation_s", "real_time_factor", "railcosim_commit",
              "cpu_s", "cpu_per_simulated_s",  # the CPU times of a vehicle run's `performance`
              "peak_rss_MB",  # a catenary run's `performance`
              # a modal run's `modal` timings
              "compute_cpu_s", "compute_wall_s", "obtain_cpu_s", "obtain_wall_s", "setup_cpu_s", "setup_wall_s"}


def metres(q):
    """'756 m' / '1.2 km' / 756 -> metres (only the units the examples use for positions)."""
    if isinstance(q, (int, float)):
        return float(q)
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*(m|km)?\s*", str(q))
    if not m:
        raise ValueError(f"cannot read a position from {q!r}")
    return float(m.group(1)) * (1000.0 if m.group(2) == "km" else 1.0)


def shorten(case, length):
    sim = case.setdefault("simulation", {})
    start = metres(sim.get("start_position", 0))
    if "vehicle" in case:
        # A vehicle case runs `simulation.length` from its start (it has no end_position key):
        # the run and its assessment window cover LENGTH metres from the case's own start.
        sim["length"] = f"{length!r} m"
        case.setdefault("analysis", {})["window"] = {"from": f"{start + 0.2 * length!r} m",
                                                     "to": f"{start + 0.8 * length!r} m"}
        return case
    end = metres(sim["end_position"]) if "end_position" in sim else None
    win = case.get("analysis", {}).get("window", {})
    s0 = start
    if isinstance(win, dict) and "from" in win and "to" in win:
        mid = 0.5 * (metres(win["from"]) + metres(win["to"]))
        s0 = max(start, mid - 0.5 * length)
        if end is not None:
            s0 = min(s0, max(start, end - length))
    sim["start_position"] = f"{s0!r} m"
    sim["end_position"] = f"{s0 + length!r} m"
    case.setdefault("analysis", {})["window"] = {"from": f"{s0 + 0.2 * length!r} m", "to": f"{s0 + 0.8 * length!r} m"}
    return case


# Options no example uses, run as variants of one example so that their code is compared too:
# (example, variant name, keys set in its simulation section).
VARIANTS = [("en50318/300kmh.yaml", "hht", {"integrator": "hht", "hht_alpha": -0.05})]


def cases():
    """(example path, variant name or "", simulation keys to set)."""
    out = []
    for root, _, files in os.walk(os.path.join(REPO, "examples")):
        out += [(os.path.join(root, f), "", {}) for f in files if f.endswith(".yaml")]
    for rel, name, keys in VARIANTS:
        out.append((os.path.join(REPO, "examples", rel), name, keys))
    return sorted(out)


def run(binary, case_file, mode, out_dir):
    shutil.rmtree(out_dir, ignore_errors=True)
    p = subprocess.run([binary, "run", case_file, "-q", "--no-report", "--cosim", mode, "-o", out_dir],
                       capture_output=True, text=True)
    os.makedirs(out_dir, exist_ok=True)
    err = p.stderr.replace(os.path.dirname(case_file), "<case-dir>")
    with open(os.path.join(out_dir, "exit.txt"), "w") as f:
        f.write(f"{p.returncode}\n{err}")


def csv_fields(path):
    """Rows of a CSV file as lists of stripped text fields (either separator)."""
    with open(path) as f:
        return [[x.strip() for x in line.rstrip("\n").split(",")] for line in f]


def same_csv_values(pa, pb):
    return csv_fields(pa) == csv_fields(pb)


def exit_text(path):
    with open(path) as f:
        return [l for l in f.read().splitlines() if not l.startswith("railcosim: warning:")]


def common_keys(a, b):
    """b without the dict keys a lacks, and both without the en50367 blocks (changed by design)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return ({k: common_keys(v, b[k])[0] for k, v in a.items() if k != "en50367" and k in b} | {k: a[k] for k in a if k not in b},
                {k: common_keys(a[k], v)[1] for k, v in b.items() if k != "en50367" and k in a})
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        pairs = [common_keys(x, y) for x, y in zip(a, b)]
        return [p[0] for p in pairs], [p[1] for p in pairs]
    return a, b


def strip_clock(x, parent=""):
    """x without the clock fields, and without a vehicle–track run's `track.cosim` (the transport
    used: in-process or processes, which the B-against-B comparison runs both of by design)."""
    if isinstance(x, dict):
        return {k: strip_clock(v, k) for k, v in x.items()
                if k not in WALL_CLOCK and not (parent == "track" and k == "cosim")}
    if isinstance(x, list):
        return [strip_clock(v) for v in x]
    return x


def summary_without_clock(path):
    with open(path) as f:
        return strip_clock(json.load(f))


def h5_datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
                if name.endswith("summary/json"):  # the summary.json text: without its wall-clock fields
                    text = out[name].decode() if isinstance(out[name], bytes) else str(out[name])
                    out[name] = json.dumps(strip_clock(json.loads(text)), sort_keys=True)
        f.visititems(visit)
    return out


def same_array(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return a.tobytes() == b.tobytes()
    return bool(np.all(a == b))


def compare(dir_a, dir_b):
    """List of differences between two output directories (empty: identical)."""
    diffs = []
    notes = compare.notes = []
    files_a = sorted(os.listdir(dir_a))
    files_b = sorted(os.listdir(dir_b))
    if files_a != files_b:
        diffs.append(f"files differ: {files_a} vs {files_b}")
    for name in sorted(set(files_a) & set(files_b)):
        pa, pb = os.path.join(dir_a, name), os.path.join(dir_b, name)
        if name == "exit.txt":
            if exit_text(pa) != exit_text(pb):
                diffs.append(f"{name} differs")
        elif name.endswith(".csv"):
            if subprocess.run(["cmp", "-s", pa, pb]).returncode != 0:
                if same_csv_values(pa, pb):
                    notes.append(f"{name}: identical values, separator differs")
                else:
                    diffs.append(f"{name} differs (values)")
        elif name == "summary.json":
            sa, sb = common_keys(summary_without_clock(pa), summary_without_clock(pb))
            if sa != sb:
                diffs.append("summary.json statistics differ")
        elif name.endswith(".h5"):
            da, db = h5_datasets(pa), h5_datasets(pb)
            if sorted(da) != sorted(db):
                diffs.append(f"{name}: datasets differ")
            for k in sorted(set(da) & set(db)):
                if k.endswith("summary/json"):  # the summary.json text: as summary.json above
                    ja, jb = common_keys(json.loads(da[k]), json.loads(db[k]))
                    if ja != jb:
                        diffs.append(f"{name}:/{k} differs")
                    continue
                if not same_array(da[k], db[k]):
                    diffs.append(f"{name}:/{k} differs")
    return diffs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--length", type=float, default=10.0, help="metres run per case (default 10)")
    ap.add_argument("--only", default="", help="only the cases whose path contains one of these (comma-separated)")
    ap.add_argument("--modes", default="none,in-process,processes")
    ap.add_argument("--keep", default="", help="work directory (default: a temporary one, removed)")
    ap.add_argument("--cache-a", action="store_true", help="reuse A's outputs from --keep when unchanged")
    args = ap.parse_args()
    work = args.keep or tempfile.mkdtemp(prefix="railcosim-bitcheck-")
    a_bin, b_bin = os.path.abspath(args.a), os.path.abspath(args.b)
    with open(a_bin, "rb") as f:
        a_sha = hashlib.sha256(f.read()).hexdigest()
    failures = 0
    compared = 0
    for src, variant, keys in cases():
        rel = os.path.relpath(src, os.path.join(REPO, "examples")) + (f" [{variant}]" if variant else "")
        if args.only and not any(o in rel for o in args.only.split(",")):
            continue
        # The shortened copy sits in a copy of the examples tree: relative paths (track.csv, and a
        # vehicle case's ../wheel-rail/profiles and vehicle file) resolve.
        base = os.path.relpath(src, os.path.join(REPO, "examples"))
        tag = base.replace("/", "__")[:-5] + (f"__{variant}" if variant else "")
        if not os.path.isdir(os.path.join(work, "cases")):
            shutil.copytree(os.path.join(REPO, "examples"), os.path.join(work, "cases"))
        case_dir = os.path.join(work, "cases", os.path.dirname(base))
        with open(src) as f:
            case = shorten(yaml.safe_load(f), args.length)
        case["simulation"].update(keys)
        short = os.path.join(case_dir, os.path.basename(src)[:-5] + (f".{variant}" if variant else "") + ".short.yaml")
        text = yaml.safe_dump(case, sort_keys=False, allow_unicode=True)
        with open(short, "w") as f:
            f.write(text)
        key = hashlib.sha256((a_sha + text).encode()).hexdigest()
        for mode in args.modes.split(","):
            out_a = os.path.join(work, "A", tag, mode)
            out_b = os.path.join(work, "B", tag, mode)
            stamp = os.path.join(out_a, "key.txt")
            cached = args.cache_a and os.path.exists(stamp) and open(stamp).read() == key
            if not cached:
                run(a_bin, short, mode, out_a)
                with open(stamp, "w") as f:
                    f.write(key)
            run(b_bin, short, mode, out_b)
            shutil.copy(stamp, os.path.join(out_b, "key.txt"))
            diffs = compare(out_a, out_b)
            rc = open(os.path.join(out_a, "exit.txt")).readline().strip()
            compared += 1
            status = "identical" if not diffs else "DIFFERENT"
            note = " (CSV: identical values, separator differs)" if not diffs and compare.notes else ""
            print(f"{status:9s}  {rel:45s} {mode:10s} exit {rc}{note}", flush=True)
            for d in diffs[:4]:
                print(f"           {d}")
            if len(diffs) > 4:
                print(f"           ... and {len(diffs) - 4} more")
            failures += bool(diffs)
        # The two co-simulation modes run the same MB side: B's must agree with each other too.
        modes = args.modes.split(",")
        refused = os.path.join(work, "B", tag, "processes", "exit.txt")
        if (os.path.exists(refused) and "a vehicle on rigid track runs in one multibody model"
                in open(refused).read()):
            # A rigid-track vehicle case has nothing to co-simulate: processes is refused by design.
            print(f"{'skipped':9s}  {rel:45s} B in-process = B processes (a rigid-track vehicle case)", flush=True)
        elif "in-process" in modes and "processes" in modes:
            diffs = compare(os.path.join(work, "B", tag, "in-process"), os.path.join(work, "B", tag, "processes"))
            diffs = [d for d in diffs if not d.startswith("key.txt")]
            compared += 1
            print(f"{'identical' if not diffs else 'DIFFERENT':9s}  {rel:45s} B in-process = B processes", flush=True)
            for d in diffs[:4]:
                print(f"           {d}")
            if len(diffs) > 4:
                print(f"           ... and {len(diffs) - 4} more")
            failures += bool(diffs)
    print(f"{compared - failures} of {compared} runs bit-identical ({args.length:g} m each; work dir {work})")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
