# Package from the table into the bin (paper 3.4): no FOV masking (A.2), table-force and package-velocity
# shaping terms (Table 1). Adds the package's keys to common.yaml's sections that are open for tasks
# (config.TASK_EXTENSIBLE_SECTIONS); the env is envs/package_env.py.
extends: common.yaml
env:
  randomization:
    package_mass: [1.375, 1.0]   # kg
    package_xy: [0.0, 0.0]       # m, offset of the package on the table, x and y independently (its centre
                                 # is kept over the table top); not randomised in training (A.3.3)
    bin_xy: [0.0, 0.0]           # m, offset of the bin, x and y independently (kept clear of the table)
  task:
    name: package
    kind: package
    package:
      bin_height: 1.0            # m above the bin floor that still counts as "above the bin" (eq. 3)
      near_bin_margin: 0.3       # m around the bin where the package may leave table and wheels
  observations:
    fov_enabled: false
  terminations:
    package_unsupported: true    # A.1: the package must touch the table or a front wheel, except near the bin
    package_unsupported_grace_s: 0.0   # s it may stay unsupported before the episode ends (0: the paper's
                                 # instant check; experiments/ablations/package_support_grace.yaml: 0.1)
    collision_parts: [base, hip, thigh]   # shank-contact penalty: a shank touching the world (package, table, bin, floor)
                                 # is penalised (part_contact) instead of ending the episode; with the doors'
                                 # scope seed 1 found 0-3% (its commonest terminating contact: a front shank
                                 # on the package), with this one 41% at iteration 1000 (docs/results/package.md)
  rewards:
    weights:
      part_contact: 1.0          # -1 per second per touching shank (legged_gym's collision penalty)
      package_delivered: 1.0
      table_contact_force: 1.0e-5
      package_velocity: 1.0e-2
      dense_right_wheel_package: 0.0   # A.3.1 dense baseline (experiments/rewards/dense_package.yaml)
      dense_left_wheel_package: 0.0
      dense_package_bin: 0.0
schedule:
  enabled: true                  # A.1: discovery phase (x0.1 for 1000 iterations), then a 500-iteration ramp
