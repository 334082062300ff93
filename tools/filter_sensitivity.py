#!/usr/bin/python3
"""Sensitivity of the EN 50318 contact-force statistics to the design of the 20 Hz low-pass filter
(docs/validation.md). The standard asks for the force "filtered 0–20 Hz" without a filter design;
railcosim's default is a 4th-order Butterworth applied forwards and backwards (zero-phase, −6 dB at
20 Hz). This re-filters the raw force of two runs (250 and 300 km/h) with other zero-phase designs
and prints the filtered-force statistics of the window, '*' marking those outside the EN 50318 range.
The mean, the uplift and the loss of contact (raw force) do not depend on the filter.

Usage (from the repository root):
    build/bin/railcosim run examples/en50318/250kmh.yaml -o /tmp/en250 --no-report -q
    build/bin/railcosim run examples/en50318/300kmh.yaml -o /tmp/en300 --no-report -q
    /usr/bin/python3 tools/filter_sensitivity.py /tmp/en250 /tmp/en300

Needs numpy, scipy and h5py (Debian's python3-*, i.e. /usr/bin/python3).
"""
import json
import os
import sys

import h5py
import numpy as np
from scipy import signal

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sensitivity_study import RANGES  # noqa: E402

CUTOFF = 20.0  # Hz


def brick_wall(raw, fs):
    """Ideal 0–20 Hz band: the FFT of the whole record with every bin above 20 Hz set to zero."""
    spectrum = np.fft.rfft(raw)
    spectrum[np.fft.rfftfreq(len(raw), 1.0 / fs) > CUTOFF] = 0.0
    return np.fft.irfft(spectrum, len(raw))


def butterworth(order, minus_3db_at_cutoff=False):
    """Zero-phase Butterworth of `order` per pass. Forward-backward squares the response, so the
    cut-off is −6 dB; with minus_3db_at_cutoff the design frequency is raised so that the squared
    response is −3 dB at 20 Hz."""
    def apply(raw, fs):
        fc = CUTOFF / (np.sqrt(2.0) - 1.0) ** (1.0 / (2 * order)) if minus_3db_at_cutoff else CUTOFF
        return signal.sosfiltfilt(signal.butter(order, fc, fs=fs, output="sos"), raw)
    return apply


FILTERS = [
    ("Butterworth 4, forward-backward, −6 dB at 20 Hz (railcosim default)", butterworth(4)),
    ("Butterworth 2, forward-backward, −6 dB at 20 Hz", butterworth(2)),
    ("Butterworth 8, forward-backward, −6 dB at 20 Hz", butterworth(8)),
    ("Butterworth 4, forward-backward, −3 dB at 20 Hz", butterworth(4, True)),
    ("ideal 0–20 Hz (FFT brick wall)", brick_wall),
]


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    for run in sys.argv[1:]:
        summary = json.load(open(os.path.join(run, "summary.json")))
        speed = int(round(summary["speed_kmh"]))
        p = summary["pantographs"][0]
        with h5py.File(os.path.join(run, "results.h5"), "r") as f:
            g = f[f"pantographs/{p['name']}"]
            x, t, raw, ours = g["position"][()], g["time"][()], g["force_raw"][()], g["force_filtered"][()]
        fs = 1.0 / float(np.median(np.diff(t)))
        w = (x >= p["window_m"][0]) & (x <= p["window_m"][1])
        ranges = dict(zip(["Fm", "σ", "Fm+3σ", "Fm−3σ", "max", "min"], RANGES[speed][:6]))
        print(f"\n### {speed} km/h (* = outside the EN 50318 range)\n")
        print("| filter | Fm | σ | Fm+3σ | Fm−3σ | max | min |")
        print("|---|---|---|---|---|---|---|")
        for name, fil in FILTERS:
            y = fil(raw, fs)[w]
            m, s = float(np.mean(y)), float(np.std(y))
            vals = {"Fm": m, "σ": s, "Fm+3σ": m + 3 * s, "Fm−3σ": m - 3 * s, "max": float(y.max()),
                    "min": float(y.min())}
            cells = [f"{v:.2f}" + ("" if ranges[k][0] <= v <= ranges[k][1] else "*") for k, v in vals.items()]
            print(f"| {name} | " + " | ".join(cells) + " |")
        # The default re-computed here must match railcosim's own filtered force.
        check = float(np.max(np.abs(butterworth(4)(raw, fs) - ours)))
        print(f"\n(railcosim's filtered force against the default re-computed here: max |Δ| = {check:.2e} N)")


if __name__ == "__main__":
    main()
