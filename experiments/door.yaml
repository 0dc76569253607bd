# The door tasks' settings (paper 3.1-3.3, A.1 "Door Model", Tables 1 and 3), shared by push_door.yaml and
# pull_door.yaml, which extend this file. It adds the door's keys to common.yaml's sections that are open for
# tasks (config.TASK_EXTENSIBLE_SECTIONS); the env is envs/door_env.py.
extends: common.yaml
env:
  randomization:
    door_tau_const: [[10.0, 0.0], [10.0, 0.0]]   # [hinge, handle] mean, range; N m
    door_stiffness: [[0.0, 5.0], [0.0, 5.0]]     # N m / rad
    door_damping: [[25.0, 1.0], [25.0, 1.0]]     # N m s / rad
    handle_height: [1.0, 0.0]    # m; not randomised in training (A.3.3), widened by the OOD sweep
  task:
    kind: door
    door:
      opens: push                # push | pull
      hooks: false
      success_range: [1.5, 2.1]  # rad, eq. (2)
      unlock_threshold: 0.45     # rad of handle press that unlatches the door
      handle_standoff: 0.06      # m, door face to the lever's axis (0.035 before the lever moved: no room for a hook)
  rewards:
    dense_hinge_clip: 1.8        # rad, clip of the dense hinge-angle term
    weights:
      door_opened: 0.0           # the task reward, eq. (2): set by each door task
      dense_wheel_handle: 0.0    # A.3.1 dense baseline (experiments/rewards/dense_door.yaml)
      dense_handle_angle: 0.0
      dense_hinge_angle: 0.0
