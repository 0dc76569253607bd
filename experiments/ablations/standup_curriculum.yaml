# The paper's spawn (four wheels, Table 3's joint deviation) reached through two training curricula
# (docs/results/standing.md). Iterations 0-800: resets start from the states of scripted stand-ups
# (benchmarks/standup_probe.py --record), from the stood-up state back to the four-wheel spawn, half of them at
# the earliest state of the window. Iterations 800-1400: the four-wheel spawn, its joint deviation growing
# from 0 to Table 3's +-0.5 rad; from 1400 on, the paper's spawn as evaluation and play always use it.
# The four-wheel pose is a crouch (the stand-up script's settle pose): the paper does not give its spawn pose,
# and from the shallower default stance the policy never learned to wind up first.
env:
  spawn:
    biped_fraction: 0.0
    standup_demos: docs/results/standup/demos.npz
    standup_curriculum: [0, 800]
    standup_frontier: 0.5
    joint_deviation_curriculum: [800, 1400]
    quadruped_joint_pos:
      LF_HAA: 0.0
      LF_HFE: 0.70
      LF_KFE: -1.42
      RF_HAA: 0.0
      RF_HFE: 0.70
      RF_KFE: -1.42
      LH_HAA: 0.0
      LH_HFE: -0.87
      LH_KFE: 1.34
      RH_HAA: 0.0
      RH_HFE: -0.87
      RH_KFE: 1.34
