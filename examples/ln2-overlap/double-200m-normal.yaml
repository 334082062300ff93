# LN2 catenary (TGV Atlantique line) in tensioning sections with overlaps, and the
# Faiveley CX pantograph at 300 km/h: the overlap study of thesis §13.5.
# This file (double-200m-normal.yaml, written by make_cases.py): two pantographs 200 m apart, ten-span window 1242-1782 m (normal). The other
# files of this directory: the same line with pairs of pantographs 31, 100, 200 and 400 m apart,
# and the ten-span window in a normal part of the second section (docs/overlaps.md).
#
# Data: ../shared/data/catenaries-and-pantographs.md §2 (thesis Table 13.1) and §4 (CX, thesis
# Table 12.1). Tags: [V] verified in the thesis, [A] assumption, with its reason.
schema: railcosim.case/1
name: LN2 overlap study, CX pantograph, 300 km/h, double-200m, normal window
description: "LN2 catenary, sections with 3-span overlaps, Faiveley CX lumped pantograph, 300 km/h"
track: { type: straight }
catenary:
  # [A] 54 m spans (Table 13.1: 45–54 m; the longest, to take the 8 droppers 6.75 m apart of the
  # table) and 43 modelled spans (2322 m): sections of 22 spans (1188 m, within the 1.2 km of the
  # data file) sharing 3-span overlaps; the studied overlap, sections 1–2, is at 918–1080 m (a
  # second one, sections 2–3, at 1944–2106 m, lies beyond the windows). The second section's
  # regular spans 24–33 (1242–1782 m) give the normal-section window.
  spans: 43
  span_length: "54 m"
  contact_wire_height: "5.08 m"        # [V] Table 13.1
  encumbrance: "1.4 m"                 # [V] Table 13.1
  stagger: ["0.2 m", "-0.2 m"]         # [A] Table 13.1 gives "stagger 0.40 m", read as the total sweep ±0.2 m
  sections:
    spans_per_section: 22              # [A] 22 × 54 m = 1188 m ≈ the 1.2 km sections of the data file
    overlap_spans: 3                   # [A] a three-span overlap (Fig. 13.6 shows the LN2 arrangement; no numbers)
    rise: "0.5 m"                      # [A] out-of-running wire 0.5 m above the working height at its anchor
    separation: "0.2 m"                # [A] usual 200 mm between the two contact wires in the overlap
    anchor_offset: "0.5 m"             # [A] the wire is led 0.5 m further out to its anchor
  contact_wire:
    mass_per_length: "1.334 kg/m"      # [V] Table 13.1
    tension: "20 kN"                   # [V]
    area: "150 mm^2"                   # [V]
    youngs_modulus: "120 GPa"          # [V]
    bending_stiffness: "215 N*m^2"     # [A] E·πr⁴/4 of the solid 150 mm² section (r = 6.91 mm); not given
    claw_mass: "0.195 kg"              # [V] at the droppers
  messenger_wire:
    mass_per_length: "0.605 kg/m"      # [V]
    tension: "14 kN"                   # [V]
    area: "65.5 mm^2"                  # [V]
    youngs_modulus: "84.7 GPa"         # [V]
    bending_stiffness: "10 N*m^2"      # [A] a stranded cable bends far more easily than its solid section (29 N·m²); not given
    claw_mass: "0.165 kg"              # [V]
  droppers:
    # [V] 8 droppers 6.75 m apart (Table 13.1); [A] centred in the 54 m span.
    positions: ["3.375 m", "10.125 m", "16.875 m", "23.625 m", "30.375 m", "37.125 m", "43.875 m", "50.625 m"]
    # [A] no pre-sag: Table 13.1 gives none (the dropper lengths 1.075–1.25 m follow from the
    # messenger sag, and the initialisation finds them).
    axial_stiffness: "1.0164 MN"       # [V] 12 mm² × 84.7 GPa
    compression_stiffness_ratio: 0     # slack in compression
    mass_per_length: "0.11 kg/m"       # [V]
  steady_arm:
    length: "1.22 m"                   # [V] Table 13.1
    mass: "1.305 kg"                   # [V] 1.07 kg/m × 1.22 m
    registration_mass: "0.2 kg"        # [V] claw at the contact wire
    axial_stiffness: "10.16 MN"        # [V] 120 mm² × 84.7 GPa
    # The arm's angle (Table 13.1: −10°) is not imposed: as in §16.3.4 it follows from the force the
    # arm carries after the initialisation.
  messenger_support:
    vertical_stiffness: "0 N/m"        # [A] pinned: Table 13.1 gives no support elasticity
  damping: { alpha: "0.0272 1/s", beta: "0 s" }   # [V]/[A] data file §2: C = 0.0272·M
  ends: { termination: absorbing, entry_spans: 2, exit_spans: 2 }   # [A] as the benchmark examples
  mesh: { elements_between_droppers: 8 }   # [A] 8 elements of 0.84 m between droppers (the thesis asks ≥ 6)
pantographs:
  - name: leading
    model: lumped
    stages:                            # [V] thesis Table 12.1, stage 1 lowest
      - { mass: "4.80 kg", stiffness: "1.0 N/m", damping: "32.0 N*s/m" }
      - { mass: "4.63 kg", stiffness: "5400 N/m", damping: "5.0 N*s/m" }
      - { mass: "8.50 kg", stiffness: "6045 N/m", damping: "10.0 N*s/m" }
    static_force: "152 N"              # [V] data file §4: 152 N for Fm 157.3 N at 300 km/h on LN2
    roof_height: "4.05 m"              # [A] not given; as the benchmark (4.05 m)
    strip_length: "1.2 m"              # [A] usual usable length
  - name: trailing
    model: lumped
    stages:                            # [V] thesis Table 12.1, stage 1 lowest
      - { mass: "4.80 kg", stiffness: "1.0 N/m", damping: "32.0 N*s/m" }
      - { mass: "4.63 kg", stiffness: "5400 N/m", damping: "5.0 N*s/m" }
      - { mass: "8.50 kg", stiffness: "6045 N/m", damping: "10.0 N*s/m" }
    static_force: "152 N"              # [V] data file §4: 152 N for Fm 157.3 N at 300 km/h on LN2
    roof_height: "4.05 m"              # [A] not given; as the benchmark (4.05 m)
    strip_length: "1.2 m"              # [A] usual usable length
    offset: "200 m"                    # [V] §13.5.1: 200 m behind the leading pantograph
contact: { model: penalty, stiffness: "50 kN/m" }   # [A] EN 50318's 50 kN/m; the thesis ch. 13 value is not in the data file
simulation:
  speed: "300 km/h"                    # [V] §13.5.1
  # 0.25 ms: the default until 2026-12-14, kept so that the figures documented for this case stay
  # its own. The default is now 0.125 ms: on the undamped EN 50318 case at 300 km/h, 0.25 ms misses
  # the 1 % convergence rule (docs/convergence.md). On this line the single pantograph in the normal
  # window moves by about 1 % at 0.125 ms (σ −1.3 %; docs/overlaps.md).
  time_step: "0.25 ms"
  # The CX pantograph's first stage is very soft (k1 = 1 N/m); solved together with the catenary
  # (cosim: none) the run diverges within a few steps (a known defect, see the issue notes), so the
  # pantograph runs on the multibody engine, co-simulated in this process.
  cosim: in-process
  start_position: "918 m"              # [A] 6 spans of transient before the window (make_cases.py)
  end_position: "2036 m"
analysis:
  # [V] §13.5.1: ten-span windows; this one lies in regular spans of section 2 (spans 24–33).
  window: { from: "1242 m", to: "1782 m" }
  supply: AC
