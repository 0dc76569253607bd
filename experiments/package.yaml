# Package from the table into the bin (paper 3.4): no FOV masking (A.2), table-force and package-velocity
# shaping terms (Table 1).
extends: common.yaml
env:
  task:
    name: package
    kind: package
  observations:
    fov_enabled: false
  rewards:
    weights:
      package_delivered: 1.0
      table_contact_force: 1.0e-5
      package_velocity: 1.0e-2
schedule:
  enabled: true                  # A.1: discovery phase (x0.1 for 1000 iterations), then a 500-iteration ramp
