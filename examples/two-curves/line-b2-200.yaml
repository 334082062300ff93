# The line of line.yaml with one change to its layout rules, made after `railcosim check` flagged
# the 6000 m curve: the 7000 m row's b2 is +200 mm (200 mm towards the outside) instead of
# Table 16.1 catenary B's -50 mm. Every steady arm of the 6000 m curve is then pull-off, with
# 158–335 N of lateral force and 11.8–21.0° of angle, instead of push-off arms at 20 N and 68.3°.
# It trades the wide zig-zag (290 mm between successive supports) for a narrow one (40 mm), i.e.
# a narrower wear band on the strip, as the (+200, 0) stagger of thesis §16.6.2 does. Everything
# else, and every tag and reason, is as in line.yaml (docs/two-curves.md compares the two runs).
schema: railcosim.case/1
name: Two curves and a straight, layout by rules with b2 +200 mm at R 6000 m, two sections
description: "Operating-network catenary (thesis Table 16.2) on a line with a 6000 m left curve and a 2500 m right curve, masts and staggers from rules, two sections"
track:
  type: table
  table: track.csv                     # [A] the assumed line (header of track.csv)
  gauge: "1.5 m"                       # [A] distance of the rails' contact points (standard gauge + railhead)
catenary:
  spans: 41                            # [A] 41 spans laid from the rules (about 2.3 km), plus entry and exit spans
  span_length: "55 m"                  # [A] nominal span: with span_tables and rules it only sets the end ties' stiffness EA/L
  contact_wire_height: "5.3 m"         # [V] Table 16.2
  encumbrance: "1.25 m"                # [V] Table 16.2
  layout:
    # A row covers the radii above the next smaller row up to its own; b1 at even supports, + towards
    # the outside of the curve. [V] b1/b2: Table 16.1 catenary B (200 km/h); [A] l_max mapped into
    # the 52–60 m spans of Table 16.2 (catenary B's own l_max is 63 m, 54 m below 2000 m), and the
    # straight-track stagger ±200 mm of Table 16.2 (= catenary B's).
    rules:
      - { radius: inf,      max_span: "60 m", b1: "200 mm", b2: "-200 mm" }
      - { radius: "10000 m", max_span: "60 m", b1: "200 mm", b2: "-200 mm" }
      - { radius: "7000 m", max_span: "58 m", b1: "240 mm", b2: "200 mm" }   # the one change: Table 16.1 B gives -50 mm
      - { radius: "4000 m", max_span: "56 m", b1: "240 mm", b2: "0 mm" }
      - { radius: "3000 m", max_span: "54 m", b1: "240 mm", b2: "90 mm" }
      - { radius: "2000 m", max_span: "52 m", b1: "240 mm", b2: "240 mm" }
    span_step: "1 m"                   # [A] spans in whole metres
    masts: outside                     # [A] masts on the outside of each curve
  sections:
    spans_per_section: 24              # [A] about 1.4 km per section (at most 1.5 km, thesis §13.2)
    overlap_spans: 3                   # [A] a three-span overlap
    rise: "0.5 m"                      # [A]
    separation: "0.2 m"                # [A]
    anchor_offset: "0.5 m"             # [A]
  contact_wire:                        # [V] tension, Table 16.2; [A] the rest as the benchmark's (Table 14.1): not given
    mass_per_length: "1.35 kg/m"
    tension: "20 kN"
    bending_stiffness: "195 N*m^2"
    area: "150 mm^2"
    youngs_modulus: "100 GPa"
    claw_mass: "0.195 kg"
  messenger_wire:                      # [V] tension, Table 16.2; [A] the rest as the benchmark's
    mass_per_length: "1.08 kg/m"
    tension: "16.25 kN"
    bending_stiffness: "131.7 N*m^2"
    area: "120 mm^2"
    youngs_modulus: "97 GPa"
    claw_mass: "0.165 kg"
  droppers:
    # One span table per normalised span the rules lay (52, 54, 56, 58 and 60 m); each span takes
    # the table of its length, stretched to its chord (Eq. 16.3). [V] no pre-sag (§16.6.1). [A] the
    # network's tables are not published: drawn as the benchmark's (Table 14.2), the first and last
    # droppers 4.5 m from the supports and the others evenly between them, as few as keep them at
    # most 6 m apart (the benchmark's 5.75 m, rounded up): 9 droppers up to 56 m, 10 above. No
    # dropper lengths: the initialisation finds them (railcosim check prints the range of tensions).
    span_tables:
      - { span_length: "52 m", positions: ["4.5 m", "9.875 m", "15.25 m", "20.625 m", "26 m", "31.375 m", "36.75 m", "42.125 m", "47.5 m"] }
      - { span_length: "54 m", positions: ["4.5 m", "10.125 m", "15.75 m", "21.375 m", "27 m", "32.625 m", "38.25 m", "43.875 m", "49.5 m"] }
      - { span_length: "56 m", positions: ["4.5 m", "10.375 m", "16.25 m", "22.125 m", "28 m", "33.875 m", "39.75 m", "45.625 m", "51.5 m"] }
      - { span_length: "58 m", positions: ["4.5 m", "9.9444 m", "15.3889 m", "20.8333 m", "26.2778 m", "31.7222 m", "37.1667 m", "42.6111 m", "48.0556 m", "53.5 m"] }
      - { span_length: "60 m", positions: ["4.5 m", "10.1667 m", "15.8333 m", "21.5 m", "27.1667 m", "32.8333 m", "38.5 m", "44.1667 m", "49.8333 m", "55.5 m"] }
    axial_stiffness: "200 kN"
    compression_stiffness_ratio: 0
    mass_per_length: "0.117 kg/m"
  steady_arm: { length: "1.0 m", mass: "0.73 kg" }   # [A] as the benchmark example
  messenger_support: { vertical_stiffness: "500 kN/m" }   # [S]/[A] as the benchmark example
  damping: { alpha: "0.0125 1/s", beta: "0.0001 s" }   # [V] Table 16.2
  ends: { termination: absorbing, entry_spans: 2, exit_spans: 2 }
  # 12 elements: the default until 2026-12-14, kept so that the figures documented for this case stay
  # its own. The default is now 24: at 300 km/h 12 elements move the extremes of the contact force by
  # up to 7 % when doubled (docs/convergence.md).
  mesh: { elements_between_droppers: 12 }
pantographs:
  - name: pantograph
    model: lumped
    stages:                            # [V] Table 16.2, stage 1 lowest
      - { mass: "5.58 kg", stiffness: "178.45 N/m", damping: "108.39 N*s/m" }
      - { mass: "8.78 kg", stiffness: "15487 N/m", damping: "0.09 N*s/m" }
      - { mass: "7.75 kg", stiffness: "7000 N/m", damping: "45.85 N*s/m" }
    static_force: "160 N"              # [A] not tuned: about the benchmark's 161 N for Fm ≈ 157 N at 300 km/h
    roof_height: "4.05 m"              # [V] Table 16.2
    strip_length: "1.2 m"              # [A]
contact: { model: penalty, stiffness: "200 kN/m" }   # [V] §16.5.1
simulation:
  speed: "300 km/h"                    # [V] §16.6
  # 0.25 ms: the default until 2026-12-14, kept so that the figures documented for this case stay
  # its own. The default is now 0.125 ms: on the undamped EN 50318 case at 300 km/h, 0.25 ms misses
  # the 1 % convergence rule (docs/convergence.md). This case was not rerun at 0.125 ms.
  time_step: "0.25 ms"
  cosim: in-process                    # [V] §16.4–16.5: multibody pantograph on the track path, co-simulated
analysis:
  window: { spans: [6, 39] }           # [A] after 5 spans of transient, up to 2 spans before the end
