# Action centre on the quadruped stance (the defaults before docs/results/standing.md).
env:
  control:
    default_joint_pos:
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
