# The robot's and the learning's settings, shared by every task. Task files extend this file (push_door.yaml
# and pull_door.yaml through door.yaml, package.yaml directly) and may only set keys that exist here, except
# in the sections marked "open for tasks" (config.TASK_EXTENSIBLE_SECTIONS), where a task file adds its own
# settings. Paper references: ../shared/paper.txt, Tables 1-3 and A.1.
env:
  num_envs: 1024
  seed: 0
  episode_length_s: 8.0          # A.1: episodes time out after 8 s
  sim:
    backend: batch               # physics backend (curiosity_rl/envs/sim): batch = mujoco.batch on the CPU;
                                 # warp = MuJoCo Warp, cpu device only for now (pip install -e ".[gpu]")
    timestep: 0.01               # physics at 100 Hz (docs/env.md "Physics cost"; 0.005 x 4 before the default CPU profile:
    decimation: 2                # experiments/ablations/physics_5ms.yaml); policy at 50 Hz
    nthread: 0                   # 0: all cores
    namespace: numpy             # arrays of the step path (envs/xp.py): numpy | torch (batch: torch.from_numpy
                                 # views on the CPU, the torch path checked against numpy; warp on CUDA: torch)
    nconmax: 64                  # warp only: contacts per world, pooled over all worlds (random actions: max 11)
    njmax: 256                   # warp only: constraint rows per world, a hard per-world limit (max seen 46)
    cuda_graph: true             # warp on CUDA only: capture the substep loop in a CUDA graph
    solver: newton
    iterations: 20
    ls_iterations: 10
    tolerance: 1.0e-8            # Newton's convergence tolerance (MuJoCo's default)
    ccd_iterations: 35           # iterations of the convex collision (wheel cylinders against boxes, capsules)
    contact_excludes: false      # skip the robot body pairs that cannot touch (constants.UNREACHABLE_BODY_PAIRS)
    cone: pyramidal              # ~1.5x faster than elliptic on this robot (shared/probes.md)
    impratio: 1.0
  control:
    actuator: native             # native: MuJoCo PD actuators | dc_motor: torque-speed envelope per substep
    action_clip: 10.0            # policy actions are clipped to [-clip, clip] before scaling
    leg_action_scale: 0.5        # rad of position target per unit action, around default_joint_pos
    wheel_action_scale: 10.0     # rad/s of wheel velocity target per unit action
    leg_kp: 80.0                 # N m / rad
    leg_kd: 2.0                  # N m s / rad
    leg_torque_limit: 80.0       # N m, continuous limit
    leg_saturation_torque: 120.0 # N m, stall torque of the DC-motor torque-speed line (dc_motor only)
    leg_velocity_limit: 7.5      # rad/s, no-load speed: no torque is available at this speed (dc_motor only)
    wheel_kd: 3.0                # N m s / rad, wheel velocity tracking gain
    wheel_torque_limit: 20.0     # N m
    wheel_saturation_torque: 30.0
    wheel_velocity_limit: 40.0   # rad/s (4 m/s at the rim)
    default_joint_pos:           # action centre (leg targets = default + scale * action), rad: the biped
      LF_HAA: 0.0                # stance (hind legs straight along -x_base), so that a zero action stands
      LF_HFE: 0.4                # (docs/results/standing.md: a quadruped centre never stood up)
      LF_KFE: -0.8
      RF_HAA: 0.0
      RF_HFE: 0.4
      RF_KFE: -0.8
      LH_HAA: 0.0
      LH_HFE: 1.5708
      LH_KFE: 0.0
      RH_HAA: 0.0
      RH_HFE: 1.5708
      RH_KFE: 0.0
  spawn:
    clearance: 0.01              # m between the lowest wheel and the floor at reset
    biped_fraction: 1.0          # fraction of resets that start on the hind wheels (base x-axis up); the
                                 # paper spawns on four wheels, see docs/results/standing.md for why not here
    standup_demos: ""            # npz of scripted stand-ups (benchmarks/standup_probe.py --record): training
                                 # resets start from their states, a reverse curriculum (envs/standup_demos.py)
    standup_curriculum: [0, 1000]  # iterations [start, end]: the demo window moves from the stood-up state
                                 # back to the four-wheel spawn; from `end` on, the spawn above
    standup_frontier: 0.0        # fraction of the curriculum's resets at the earliest state of its window
    joint_deviation_curriculum: []  # training only: Table 3's spawn joint deviation scaled from 0 to 1
                                 # over [start, end] iterations, or over each of several windows in order
                                 # ([[200, 350], [1000, 1300]]: drops to 0 at 1000 and ramps again);
                                 # [] (or [0, 0]): off, the full deviation always
    rise_practice:               # training only, not in the paper: a share of the episodes ends as a time-out
                                 # (bootstrapped, like the 8 s one) once it has stood up and `stood_s` passed,
                                 # so a sample holds more stand-ups; the share falls linearly from `share` at
                                 # window[0] to 0 at window[1] (docs/results/standing.md); share 0: off
      share: 0.0
      stood_s: 1.0
      window: [0, 0]
    quadruped_joint_pos:         # the quadruped spawn pose (Table 3's joint deviation is added to it)
      LF_HAA: 0.0
      LF_HFE: 0.4
      LF_KFE: -0.8
      RF_HAA: 0.0
      RF_HFE: 0.4
      RF_KFE: -0.8
      LH_HAA: 0.0
      LH_HFE: -0.4
      LH_KFE: 0.8
      RH_HAA: 0.0
      RH_HFE: -0.4
      RH_KFE: 0.8
    biped_joint_pos:             # the biped spawn pose: hind legs straight along the base's -x axis
      LF_HAA: 0.0
      LF_HFE: 0.4
      LF_KFE: -0.8
      RF_HAA: 0.0
      RF_HFE: 0.4
      RF_KFE: -0.8
      LH_HAA: 0.0
      LH_HFE: 1.5708
      LH_KFE: 0.0
      RH_HAA: 0.0
      RH_HFE: 1.5708
      RH_KFE: 0.0
  randomization:                 # Table 3: [mean, range]; each value is drawn from U(mean - range/2, mean + range/2).
                                 # Open for tasks: the task file adds its objects' entries
    friction: [0.75, 0.75]
    base_xy: [0.0, 0.6]          # m, x and y independently
    base_yaw: [0.0, 1.0]         # rad
    joint_deviation: [0.0, 1.0]  # rad, added to every joint's default position (clipped to its range)
    added_base_mass: [0.0, 10.0] # kg
  noise:                         # uniform noise U(-scale, scale) on the policy observations (A.1, [15]);
                                 # open for tasks: noise keys of a task's own observation terms
    enabled: true
    lin_vel: 0.1
    ang_vel: 0.2
    gravity: 0.05
    joint_pos: 0.01
    joint_vel: 1.5
    hooks: 0.01
    action: 0.0
    object_pos: 0.02             # m, task points seen by the camera (observations.camera_point): handle,
                                 # package, table, bin
  observations:
    fov_enabled: true            # A.1 "Field of View Simulation" (disabled for the package task, A.2)
    fov_half_angle_deg: 35.0     # cone half-angle around the camera axis
    distance_clip: 2.0           # m, clip of the distances in the curiosity state (3.3, 3.4)
  task:                          # open for tasks: the task file adds its own section (door.yaml: env.task.door)
    name: ""                     # the REGISTRY name of the task (set by each task file; recorded in every run)
    kind: ""                     # the env class's task_kind (door.yaml: door, package.yaml: package)
  terminations:
    base_height_min: 0.25        # m, base centre
    collision: true              # contacts below end an episode (A.1 "robot in collision")
    collision_parts: [base, hip, thigh, shank]   # parts whose contact with the world (door, wall, floor,
                                 # table, package) ends it; wheels and hooks never do
    self_collision: true         # contact between two robot parts (crossed legs, shank on base) ends it
                                 # (open for tasks: switches of the task's own terminations)
  rewards:                       # open for tasks: parameters of the task's reward terms
    standing_fraction_upright_deg: 30.0   # logged metric: base x-axis within this angle of vertical
    standing_fraction_height: 0.8         # and base centre above this height
    dense_distance_scale: 0.5    # m, kernel 1 - tanh(d / scale) of the tasks' dense distance terms
    only_positive: false         # clip each step's total task + standing + shaping reward at 0 (legged_gym's
                                 # only_positive_rewards, the pipeline of [15]); the intrinsic reward is not clipped
    weights:                     # Table 1; 0 disables a term. Penalty formulas carry their own minus sign.
      height: 0.5                # Open for tasks: the task file adds its terms (the env's reward_terms)
      upright: 0.5
      straight_shoulders: 0.5
      straight_knees: 0.25
      joint_torque: 1.5e-5
      joint_acc: 2.5e-7
      joint_vel: 2.5e-4
      action_rate: 1.0e-2
      part_contact: 0.0          # not in the paper: per robot part touching the world that does not terminate
      termination: 0.0           # not in the paper: -weight x dt once per episode that ends early (legged_gym's
                                 # termination term); a shaping term, so A.1's schedule scales it

# RND (paper 2.1, 3.3, 4.1 "RND Evaluation"): target 1 hidden layer of 5, predictor 2 of 5, 1 output;
# curiosity-state normalisation on, reward normalisation off. rsl_rl multiplies the weight by step_dt.
rnd:
  enabled: true
  state: curiosity               # curiosity (the task's curiosity state) | full_obs (whole policy observation)
  weight: 100.0                  # Table 1, "cw"
  weight_schedule: null          # rsl_rl's schedule dict, e.g. {mode: linear, initial_step: 0, final_step: 1000, final_value: 0}
  predictor_hidden_dims: [5, 5]
  target_hidden_dims: [5]
  num_outputs: 1
  activation: elu
  learning_rate: 1.0e-3
  state_normalization: true
  reward_normalization: false

# Reward schedule of A.1: standing and shaping terms scaled by discovery_scale for discovery_iterations,
# then ramped linearly to 1 over ramp_iterations. The paper uses it for the package task only.
schedule:
  enabled: false
  discovery_iterations: 1000
  ramp_iterations: 500
  discovery_scale: 0.1
  groups: [standing, shaping]
  ramp_start_success: null       # not in the paper: a number in (0, 1] gates the ramp, which then starts at the
                                 # first iteration >= discovery_iterations after which the mean training success
                                 # of the last ramp_start_window iterations reaches it (envs/rewards.py RewardSchedule)
  ramp_start_window: 10

# rsl_rl OnPolicyRunner config, in rsl_rl's own schema (obs_groups and algorithm.rnd_cfg are filled in
# from the rnd section by curiosity_rl.train).
train:
  critic_obs: critic             # not rsl_rl's: what the critic sees, critic (the policy terms noise-free plus
                                 # privileged ones) | policy (the policy's observations only); run_dir.runner_cfg
                                 # maps it to obs_groups["critic"] (experiments/ablations/critic_policy_obs.yaml)
  num_steps_per_env: 24
  save_interval: 100
  check_for_nan: true
  actor:
    class_name: MLPModel
    hidden_dims: [256, 128, 64]
    activation: elu
    obs_normalization: true      # paper 3.2: observations are empirically normalised
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
  critic:
    class_name: MLPModel
    hidden_dims: [256, 128, 64]
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: PPO
    learning_rate: 1.0e-3
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.005
    max_grad_norm: 1.0
    use_clipped_value_loss: true
    schedule: adaptive
    desired_kl: 0.01

run:
  max_iterations: 2000           # A.1: 2000 policy updates
  device: cpu
  torch_threads: 2
  init_at_random_ep_len: true
  exploration:                   # snapshots of the curiosity state for `python -m curiosity_rl.explore`
    enabled: true                # (curiosity_rl/exploration.py): every `every` iterations `samples` random
    every: 20                    # (step, env) pairs of the rollout keep their raw curiosity state, context
    samples: 128                 # and RND error; every `rnd_every`-th snapshot also keeps the RND modules.
    rnd_every: 5                 # <1% of an iteration, ~150 KB per 2000 iterations (docs/results/exploration.md)
