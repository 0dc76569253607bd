# Example task (docs/env.md "Adding a task"): touch a target point with a front wheel; the env is
# curiosity_rl/envs/examples/reach_target.py. It adds its keys to common.yaml's sections that are open for
# tasks (config.TASK_EXTENSIBLE_SECTIONS) and sets the rest like any overlay.
extends: ../common.yaml
env:
  randomization:
    target_pos: [[0.7, 0.0, 1.0], [0.4, 0.6, 0.4]]   # m, world [x, y, z] mean and range, drawn at each reset
  task:
    name: reach_target
    kind: reach_target
    target:
      radius: 0.15               # m, front wheel centre to target that counts as reached
  rewards:
    weights:
      target_reached: 1.0        # +1 per second within the radius
