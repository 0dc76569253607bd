env:
  num_envs: 512
  seed: 4
  episode_length_s: 8.0
  sim:
    backend: batch
    timestep: 0.01
    decimation: 2
    nthread: 1
    namespace: numpy
    nconmax: 64
    njmax: 256
    cuda_graph: true
    solver: newton
    iterations: 20
    ls_iterations: 10
    tolerance: 1.0e-08
    ccd_iterations: 35
    contact_excludes: false
    cone: pyramidal
    impratio: 1.0
  control:
    actuator: native
    action_clip: 10.0
    leg_action_scale: 0.5
    wheel_action_scale: 10.0
    leg_kp: 80.0
    leg_kd: 2.0
    leg_torque_limit: 80.0
    leg_saturation_torque: 120.0
    leg_velocity_limit: 7.5
    wheel_kd: 3.0
    wheel_torque_limit: 20.0
    wheel_saturation_torque: 30.0
    wheel_velocity_limit: 40.0
    default_joint_pos:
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
  spawn:
    clearance: 0.01
    biped_fraction: 1.0
    standup_demos: ''
    standup_curriculum:
    - 0
    - 1000
    standup_frontier: 0.0
    joint_deviation_curriculum: []
    rise_practice:
      share: 0.0
      stood_s: 1.0
      window:
      - 0
      - 0
    quadruped_joint_pos:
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
    biped_joint_pos:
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
  randomization:
    friction:
    - 0.75
    - 0.75
    base_xy:
    - 0.0
    - 0.6
    base_yaw:
    - 0.0
    - 1.0
    joint_deviation:
    - 0.0
    - 1.0
    added_base_mass:
    - 0.0
    - 10.0
    package_mass:
    - 1.375
    - 1.0
    package_xy:
    - 0.0
    - 0.0
    bin_xy:
    - 0.0
    - 0.0
  noise:
    enabled: true
    lin_vel: 0.1
    ang_vel: 0.2
    gravity: 0.05
    joint_pos: 0.01
    joint_vel: 1.5
    hooks: 0.01
    action: 0.0
    object_pos: 0.02
  observations:
    fov_enabled: false
    fov_half_angle_deg: 35.0
    distance_clip: 2.0
  task:
    name: package
    kind: package
    package:
      bin_height: 1.0
      near_bin_margin: 0.3
  terminations:
    base_height_min: 0.25
    collision: true
    collision_parts:
    - base
    - hip
    - thigh
    self_collision: true
    package_unsupported: true
    package_unsupported_grace_s: 0.0
  rewards:
    standing_fraction_upright_deg: 30.0
    standing_fraction_height: 0.8
    dense_distance_scale: 0.5
    only_positive: false
    weights:
      height: 0.5
      upright: 0.5
      straight_shoulders: 0.5
      straight_knees: 0.25
      joint_torque: 1.5e-05
      joint_acc: 2.5e-07
      joint_vel: 0.00025
      action_rate: 0.01
      part_contact: 1.0
      termination: 0.0
      package_delivered: 1.0
      table_contact_force: 1.0e-05
      package_velocity: 0.01
      dense_right_wheel_package: 0.0
      dense_left_wheel_package: 0.0
      dense_package_bin: 0.0
rnd:
  enabled: true
  state: curiosity
  weight: 100.0
  weight_schedule: null
  predictor_hidden_dims:
  - 5
  - 5
  target_hidden_dims:
  - 5
  num_outputs: 1
  activation: elu
  learning_rate: 0.001
  state_normalization: true
  reward_normalization: false
schedule:
  enabled: true
  discovery_iterations: 1000
  ramp_iterations: 500
  discovery_scale: 0.1
  groups:
  - standing
  - shaping
  ramp_start_success: null
  ramp_start_window: 10
train:
  critic_obs: critic
  num_steps_per_env: 24
  save_interval: 100
  check_for_nan: true
  actor:
    class_name: MLPModel
    hidden_dims:
    - 128
    - 64
    - 32
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
  critic:
    class_name: MLPModel
    hidden_dims:
    - 128
    - 64
    - 32
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: PPO
    learning_rate: 0.001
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
  max_iterations: 2000
  device: cpu
  torch_threads: 1
  init_at_random_ep_len: true
  exploration:
    enabled: true
    every: 20
    samples: 128
    rnd_every: 5
