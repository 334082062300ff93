# Two pantographs 40 m apart on the short test case; the run ends at 200 m, so the trailing one
# covers only part of the analysis window (60–180 m).
# Data: the EN 50318 reference (examples/en50318/300kmh.yaml) on 4 spans, coarse numerics (fast, not converged).
schema: railcosim.case/1
name: short test case
track: { type: straight }
catenary:
  spans: 4
  span_length: "60 m"
  contact_wire_height: "5.3 m"
  encumbrance: "1.2 m"
  stagger: ["0.2 m", "-0.2 m"]
  contact_wire: { mass_per_length: "1.35 kg/m", tension: "20 kN", bending_stiffness: "195 N*m^2", area: "150 mm^2", youngs_modulus: "120 GPa" }
  messenger_wire: { mass_per_length: "1.07 kg/m", tension: "16 kN", bending_stiffness: "131.7 N*m^2", area: "120 mm^2", youngs_modulus: "110 GPa" }
  droppers:
    positions: ["5.0 m", "10.5 m", "17.0 m", "23.5 m", "30.0 m", "36.5 m", "43.0 m", "49.5 m", "55.0 m"]
    stiffness: "100 kN/m"
  steady_arm: { length: "1.0 m", mass: "1 kg" }
  messenger_support: { vertical_stiffness: "50 kN/m" }
  ends: { termination: absorbing }
  mesh: { elements_between_droppers: 4 }
pantographs:
  - name: reference
    stages:
      - { mass: "15 kg", stiffness: "50 N/m", damping: "90 N*s/m" }
      - { mass: "7.2 kg", stiffness: "4200 N/m", damping: "10 N*s/m" }
    static_force: "120 N"
  - name: trailing
    stages:
      - { mass: "15 kg", stiffness: "50 N/m", damping: "90 N*s/m" }
      - { mass: "7.2 kg", stiffness: "4200 N/m", damping: "10 N*s/m" }
    static_force: "120 N"
    offset: "40 m"
    roof_height: "4.0 m"
contact: { model: penalty, stiffness: "50 kN/m" }
simulation: { speed: "300 km/h", time_step: "1 ms", start_position: "50 m", end_position: "200 m" }
analysis: { window: { spans: [2, 3] } }
