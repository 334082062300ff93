# Curve insertion (thesis §16.6.2): the 2015 benchmark catenary and benchmark pantograph at
# 300 km/h, 4000 m curve, 160 mm cross level.
# The four cases of the study: straight.yaml, r6000.yaml, r4000.yaml, r4000-stagger-200-0.yaml;
# results and discussion in docs/curve-insertion.md.
#
# Data: ../shared/data/catenaries-and-pantographs.md §1 (thesis Tables 14.1, 14.2, 16.4); the
# catenary and pantograph are those of examples/benchmark/benchmark-300kmh.yaml, whose static
# force was tuned there for Fm = 157.3 N on straight track (the study's definition, §16.6).
# Tags: [V] verified in the thesis, [S] secondary public reproduction, [A] assumption, with reason.
schema: railcosim.case/1
name: Curve insertion (thesis §16.6.2), 4000 m curve, 160 mm cross level
description: "Benchmark catenary and pantograph at 300 km/h, 22 spans, 4000 m curve, 160 mm cross level, static force tuned for Fm 157.3 N on straight track"
track:
  # [V] thesis §16.6.2: 4 straight spans (220 m), 5 spans of transition (275 m), then the curve.
  # [A] the transition is a clothoid with a linear cross-level ramp over the same 275 m (the usual
  # form; the thesis does not give it), the curve turns left, and the track is level.
  type: segments
  gauge: "1.5 m"                       # [A] distance of the rails' contact points (standard gauge + railhead)
  segments:
    - { type: straight, length: "220 m" }
    - { type: clothoid, length: "275 m", radius_end: "4000 m", direction: left, cross_level_end: "160 mm" }   # [V] R, cross level: §16.6.2
    - { type: arc, length: "715 m", radius: "4000 m", direction: left, cross_level: "160 mm" }
catenary:
  spans: 22                            # [V] thesis §16.6.2: 22 spans in all
  span_length: "55 m"                  # [V] Table 14.1, 16.4
  contact_wire_height: "5.3 m"         # [V] Table 16.4 (Table 14.1: 5.08 m; only relative geometry matters)
  encumbrance: "1.2 m"                 # [V] Table 16.4
  # [V] ±200 mm (§16.6.2, Table 16.4), + to the left, from the first entry-span support; the
  # phase puts the support at 715 m, the centre of the window, on the inner (left) side of the
  # curve, as the thesis has it. The same list on straight track.
  stagger: ["-0.2 m", "0.2 m"]
  layout:
    masts: outside                     # [A] masts on the outside of the curve: its steady arms are pull-off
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
  - name: benchmark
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
contact: { model: penalty, stiffness: "200 kN/m" }   # [V] thesis §16.5.1, no contact damping
simulation:
  speed: "300 km/h"                    # [V] thesis §16.6
  # 0.25 ms: the default until 2026-12-14, kept so that the figures documented for this case stay
  # its own. The default is now 0.125 ms: on the undamped EN 50318 case at 300 km/h, 0.25 ms misses
  # the 1 % convergence rule (docs/convergence.md). At 0.125 ms this case changes by under 0.2 %
  # (σ 83.53 → 83.47 N; docs/curve-insertion.md).
  time_step: "0.25 ms"
  # [V] thesis §16.4–16.5: the pantograph is a multibody model whose base follows the track frame at
  # roof height through the path-motion constraint (Eq. 16.11), co-simulated with the FE catenary;
  # here the lumped pantograph on the multibody engine, in this process (docs/cosim.md).
  cosim: in-process
  # [A] the pantograph runs from 440 m (4 spans before the window, for the transient of the first
  # contact) to 880 m (2 spans after it, for the zero-phase filter's run-out); the thesis runs the
  # whole line. A full-line run: railcosim run … with end_position removed and start_position 0.
  start_position: "440 m"
  end_position: "880 m"
analysis:
  # [V] thesis §16.6.2: the region of interest 660–770 m, two spans around the support at 715 m,
  # which has the offset on the inner side of the curve.
  window: { from: "660 m", to: "770 m" }
  filter: { cutoff: "20 Hz", order: 4 }  # [V] EN 50367 0–20 Hz
  supply: AC                           # [V] 25 kV AC: target Fm = 0.00097·v² + 70 = 157.3 N
