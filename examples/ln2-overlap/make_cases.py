#!/usr/bin/python3
"""Writes the cases of the LN2 overlap study (thesis §13.5) from template.yaml.in: a single
pantograph and pairs 31, 100, 200 and 400 m apart, each with a ten-span analysis window in the
overlap (756-1296 m, the overlap of sections 1-2 at 918-1080 m with 3 spans before and 4 after)
and in a normal part of section 2 (spans 24-33, 1242-1782 m).

Positions [A]: the leading pantograph starts 6 spans (324 m) before its window, for the transient
of the first contact; the run ends when the trailing pantograph is one span past the window's end.
Run from this directory:  /usr/bin/python3 make_cases.py
"""
import re

WINDOWS = {"overlap": (756, 1296), "normal": (1242, 1782)}
SPACINGS = [0, 31, 100, 200, 400]

template = open("template.yaml.in").read()
for window, (w0, w1) in WINDOWS.items():
    for d in SPACINGS:
        name = "single" if d == 0 else f"double-{d}m"
        start, end = w0 - 324, w1 + d + 54
        text = template
        text = text.replace("name: LN2 overlap, CX pantograph, 300 km/h, single pantograph, overlap window",
                            f"name: LN2 overlap study, CX pantograph, 300 km/h, {name}, {window} window")
        text = text.replace("# This file: a single pantograph, analysis window of ten spans around the overlap.",
                            f"# This file ({name}-{window}.yaml, written by make_cases.py): "
                            + ("a single pantograph" if d == 0 else f"two pantographs {d} m apart")
                            + f", ten-span window {w0}-{w1} m ({window}).")
        text = text.replace('start_position: "432 m"              # [A] 6 spans of transient before the window',
                            f'start_position: "{start} m"              # [A] 6 spans of transient before the window (make_cases.py)')
        text = text.replace('end_position: "1400 m"', f'end_position: "{end} m"')
        text = text.replace('window: { from: "756 m", to: "1296 m" }', f'window: {{ from: "{w0} m", to: "{w1} m" }}')
        if window == "normal":
            text = text.replace("# [V] §13.5.1: ten-span windows; this one holds the overlap (918–1080 m) with 3 spans before and 4 after.",
                                "# [V] §13.5.1: ten-span windows; this one lies in regular spans of section 2 (spans 24–33).")
        if d:
            pant = re.search(r"pantographs:\n(  - name: cx\n(?:    .*\n|      .*\n)+)", text).group(1)
            lead = pant.replace("  - name: cx\n", "  - name: leading\n")
            trail = pant.replace("  - name: cx\n", "  - name: trailing\n").rstrip("\n") + \
                f'\n    offset: "{d} m"                    # [V] §13.5.1: {d} m behind the leading pantograph\n'
            text = text.replace("pantographs:\n" + pant, "pantographs:\n" + lead + trail)
        open(f"{name}-{window}.yaml", "w").write(text)
        print(f"{name}-{window}.yaml: start {start} m, end {end} m, window {w0}-{w1} m")
