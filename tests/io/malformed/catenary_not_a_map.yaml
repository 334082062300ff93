# malformed: catenary given as a number
# expect-key: catenary
# expect-line: 9
# expect-message: expected a map
schema: railcosim.case/1
name: en50318-300
description: EN 50318 reference catenary and pantograph, 300 km/h
track: { type: straight, heading: "0 deg" }
catenary: 10
pantographs:
  - name: front
    model: lumped
    stages:
      - { mass: "15 kg", stiffness: "50 N/m", damping: "90 N*s/m" }    # frame
      - { mass: "7.2 kg", stiffness: "4200 N/m", damping: "10 N*s/m" } # head, carries the strip
    static_force: "120 N"
    roof_height: "4.0 m"
    strip_length: "1.2 m"
    offset: "0 m"
contact: { model: penalty, stiffness: "50 kN/m" }
simulation:
  speed: "300 km/h"
  time_step: "0.5 ms"
  start_position: "0 m"
  end_position: "600 m"
  tolerance: "1e-9 m"
  max_iterations: 20
analysis:
  window: { spans: [5, 6] }
  filter: { cutoff: "20 Hz", order: 4 }
  supply: AC
  max_uplift_limit: "120 mm"
output: { sample_interval: "0 s" }
