# Benchmark catenary, 23 spans, two pantographs 200 m apart
#
# The benchmark catenary of examples/benchmark/benchmark-300kmh.yaml (data and tags as there,
# ../shared/data/catenaries-and-pantographs.md §1) on a longer straight track, 300 km/h, two pantographs 200 m apart.
# Multiple-pantograph operation: thesis §13.5 (31, 100, 200 and 400 m spacings); TSI: 200 m
# above 250 km/h. Both pantographs are the benchmark pantograph with the static uplift of the
# single-pantograph case (161.31 N, tuned there for Fm = 157.3 N) [A]: the same pantograph
# settings for every spacing, so the differences come from the spacing alone.
schema: railcosim.case/1
name: Benchmark catenary (23 spans), two pantographs 200 m apart, 300 km/h
description: 2015 benchmark catenary, two benchmark pantographs 200 m apart, straight track, 300 km/h
track: { type: straight }
catenary:
  # [A] 23 modelled spans (1265 m) so that a trailing pantograph 400 m behind the leading one
  # crosses the same six-span window (spans 10–15, 495–825 m) after three spans of its own
  # transient, with the leading pantograph still on the modelled catenary (it ends at 1240 m).
  # The same catenary for every spacing and for the single-pantograph reference.
  spans: 23
  span_length: "55 m"                  # [V] Table 14.1, 16.4
  contact_wire_height: "5.3 m"         # [V] Table 16.4 (Table 14.1: 5.08 m; only relative geometry matters)
  encumbrance: "1.2 m"                 # [V] Table 16.4
  stagger: ["0.2 m", "-0.2 m"]         # [V] ±0.2 m, Tables 14.1, 16.4
  contact_wire:
    mass_per_length: "1.35 kg/m"       # [V] Table 14.1
    tension: "22 kN"                   # [V] Tables 14.1, 16.4
    bending_stiffness: "195 N*m^2"     # [V] Table 14.1
    area: "150 mm^2"                   # [V] Table 14.1; gives the wire radius
    youngs_modulus: "100 GPa"          # [V] Table 14.1; EA = 15 MN
    claw_mass: "0.195 kg"              # [V] Table 14.1, at each dropper
  messenger_wire:
    mass_per_length: "1.08 kg/m"       # [V] Table 14.1
    tension: "16 kN"                   # [V] Tables 14.1, 16.4
    bending_stiffness: "131.7 N*m^2"   # [V] Table 14.1
    area: "120 mm^2"                   # [V] Table 14.1
    youngs_modulus: "97 GPa"           # [A] Table 14.1 prints "0.97" in its GPa column, read as
                                       # 0.97e11 Pa (its contact-wire 100 GPa is 1.00e11 Pa); bronze;
                                       # EA = 11.6 MN
    claw_mass: "0.165 kg"              # [V] Table 14.1, at each dropper
  droppers:
    positions: ["4.5 m", "10.25 m", "16.0 m", "21.75 m", "27.5 m", "33.25 m", "39.0 m", "44.75 m", "50.5 m"]  # [V] Table 14.2
    presag: ["0 mm", "24 mm", "41 mm", "52 mm", "55 mm", "52 mm", "41 mm", "24 mm", "0 mm"]  # [V] Table 14.2
    axial_stiffness: "200 kN"          # [V] EA, Table 14.1; k = EA / dropper length
    compression_stiffness_ratio: 0     # [V] slack in compression
    mass_per_length: "0.117 kg/m"      # [V] Table 14.1
  steady_arm:
    length: "1.0 m"                    # [A] not given; typical registration-arm length (1.0–1.2 m)
    mass: "0.73 kg"                    # [A] 0.73 kg/m (Table 14.1 [V]) × the assumed 1.0 m
    registration_mass: "0 kg"          # [A] not given; clamp mass taken as part of the arm
    # axial_stiffness: default 10 MN [A]; Table 14.1 prints "17" in a kN column, not usable
    # as given. EI 1100 N·m² (Table 14.1) is not used: the arm is modelled as a bar.
  messenger_support:
    vertical_stiffness: "500 kN/m"     # [S] secondary reproduction of the benchmark
  damping: { alpha: "0.0125 1/s", beta: "0.0001 s" }   # [V] C = αM + βK, Table 16.4, Eq. 16.6
  ends:
    # [V] thesis §11.5.2: two entry and two exit spans without contact, and energy-absorbing
    # wire ends. Here: absorbing terminations (dashpot sqrt(T·ρ) of a semi-infinite string at
    # each wire end) beyond the 2 + 2 extra spans. Entry spans lie at x < 0.
    termination: absorbing
    entry_spans: 2
    exit_spans: 2
  # 12 elements: the default until 2026-12-14, kept so that the figures documented for this case stay
  # its own. The default is now 24: at 300 km/h 12 elements move the extremes of the contact force by
  # up to 7 % when doubled (docs/convergence.md).
  mesh: { elements_between_droppers: 12 }
pantographs:
  - name: leading
    model: lumped
    stages:                                          # [V] Table 16.4; stage 1 lowest, on the base
      - { mass: "6 kg", stiffness: "160 N/m", damping: "100 N*s/m" }
      - { mass: "9 kg", stiffness: "15500 N/m", damping: "0.1 N*s/m" }
      - { mass: "7.5 kg", stiffness: "7000 N/m", damping: "45 N*s/m" }  # head, carries the strip
    # [A] tuned (the case's definition): the static uplift for which the mean contact force in
    # the window is 157.3 N ± 0.5 N. Secant iteration on summary.json "mean_N":
    #   run 1: 157.30 N -> Fm 153.29 N
    #   run 2: 161.31 N -> Fm 157.07 N  (|Fm - 157.3| = 0.23 N < 0.5 N: stop)
    # (a third secant step, 161.56 N -> 157.30 N, lands on the target itself, where the
    # upper-bound reading of the EN 50367 mean criterion flips on round-off; 161.31 N is kept.)
    static_force: "161.31 N"
    roof_height: "4.05 m"              # [V] Table 16.4
    strip_length: "1.2 m"              # [A] usual usable length, covers the ±0.2 m stagger
  - name: trailing
    model: lumped
    stages:                                          # [V] Table 16.4; stage 1 lowest, on the base
      - { mass: "6 kg", stiffness: "160 N/m", damping: "100 N*s/m" }
      - { mass: "9 kg", stiffness: "15500 N/m", damping: "0.1 N*s/m" }
      - { mass: "7.5 kg", stiffness: "7000 N/m", damping: "45 N*s/m" }  # head, carries the strip
    # [A] tuned (the case's definition): the static uplift for which the mean contact force in
    # the window is 157.3 N ± 0.5 N. Secant iteration on summary.json "mean_N":
    #   run 1: 157.30 N -> Fm 153.29 N
    #   run 2: 161.31 N -> Fm 157.07 N  (|Fm - 157.3| = 0.23 N < 0.5 N: stop)
    # (a third secant step, 161.56 N -> 157.30 N, lands on the target itself, where the
    # upper-bound reading of the EN 50367 mean criterion flips on round-off; 161.31 N is kept.)
    static_force: "161.31 N"
    roof_height: "4.05 m"              # [V] Table 16.4
    strip_length: "1.2 m"              # [A] usual usable length, covers the ±0.2 m stagger
    offset: "200 m"                    # spacing behind the leading pantograph
contact: { model: penalty, stiffness: "200 kN/m" }   # [V] thesis §16.5.1, no contact damping
simulation:
  speed: "300 km/h"                    # [V] thesis §16.6
  # 0.25 ms: the default until 2026-12-14, kept so that the figures documented for this case stay
  # its own. The default is now 0.125 ms: on the undamped EN 50318 case at 300 km/h, 0.25 ms misses
  # the 1 % convergence rule (docs/convergence.md). This case was not rerun at 0.125 ms.
  time_step: "0.25 ms"
  # [A] the leading pantograph starts at 300 m (three spans of transient before the window at
  # 495 m) and runs to 1240 m: the trailing one, up to 400 m behind, then leaves the window at
  # 825 m with 15 m of run-out. For 400 m the trailing pantograph starts at −100 m, in the second
  # entry span.
  start_position: "300 m"
  end_position: "1240 m"
analysis:
  # [V] thesis §11.2.5: the first 2–3 spans after contact starts are transient and discarded.
  # [A] spans 10–15 (495–825 m) for every pantograph: whole spans after at least three spans of
  # transient for both, the same catenary stretch for leading, trailing and single pantograph.
  window: { spans: [10, 15] }
  filter: { cutoff: "20 Hz", order: 4 }  # [V] EN 50367 0–20 Hz
  supply: AC                           # [V] 25 kV AC: target Fm = 0.00097·v² + 70 = 157.3 N
