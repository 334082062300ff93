# Benchmark catenary (2015 international pantograph–catenary benchmark) with the FULL MULTIBODY
# pantograph of docs/multibody-pantograph.md at 300 km/h, straight track: the lumped benchmark
# case examples/benchmark/benchmark-300kmh.yaml with the pantograph replaced, for the comparison in
# docs/multibody-pantograph.md. Catenary data and tags as in that file.
schema: railcosim.case/1
name: Benchmark catenary, full multibody pantograph, 300 km/h
description: 2015 benchmark catenary (55 m spans, pre-sag) and the full multibody single-arm pantograph, straight track, 300 km/h, co-simulated
track: { type: straight }
catenary:
  # [A] 10 modelled spans (the thesis uses 20 at contact-wire height, Table 14.1, and 22 spans in
  # §16.6.2). With absorbing ends and 2 entry / 2 exit spans the end conditions do not reach the
  # window, and 10 spans leave 3 spans of transient, 6 evaluated spans and 1 span of run-out at
  # about half the run time of 20 spans.
  spans: 10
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
  - name: multibody
    # The full multibody single-arm pantograph of docs/multibody-pantograph.md (lower and upper
    # arm, coupling and levelling rods, head frame, collector head on its suspension, air-bellows
    # actuator; data there, each value tagged [V]/[A] with its reason), on the multibody engine.
    model: multibody
    # [A] the static uplift of the lumped benchmark case (161.31 N), so the two pantographs are
    # compared at the same setting; the actuator is set for it at the working height 1.25 m.
    static_force: "161.31 N"
    roof_height: "4.05 m"              # [V] Table 16.4
    strip_length: "1.2 m"              # [A] usual usable length, covers the ±0.2 m stagger
contact: { model: penalty, stiffness: "200 kN/m" }   # [V] thesis §16.5.1, no contact damping
simulation:
  speed: "300 km/h"                    # [V] thesis §16.6
  # 0.25 ms: the default until 2026-12-14, kept so that the figures documented for this case stay
  # its own. The default is now 0.125 ms, for the undamped EN 50318 case (docs/convergence.md). With
  # the lumped benchmark pantograph this damped catenary is converged at 0.25 ms (benchmark-300kmh.yaml
  # at 0.125 ms: σ, maximum and minimum within 0.03 %); this multibody case was not rerun at 0.125 ms.
  time_step: "0.25 ms"
  cosim: in-process                    # the multibody pantograph runs on the MB engine (co-simulation)
  # start_position / end_position: the defaults, 0 m (first support of the first modelled
  # span) to the end of the last modelled span (550 m)
analysis:
  # [V] thesis §11.2.5: the first 2–3 spans after contact starts are transient and discarded.
  # [A] spans 4–9 (165–495 m): whole spans after 3 spans of transient; span 10 is left out as a
  # run-out so the end of the record (and of the zero-phase filter) is outside the window.
  window: { spans: [4, 9] }
  filter: { cutoff: "20 Hz", order: 4 }  # [V] EN 50367 0–20 Hz
  supply: AC                           # [V] 25 kV AC: target Fm = 0.00097·v² + 70 = 157.3 N
