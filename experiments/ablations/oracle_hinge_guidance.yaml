# Pull-door study: an oracle, not the paper's method. Curiosity as trained plus privileged dense guidance
# on the hinge angle (A.3.1's dense_hinge_angle term, clipped at rewards.dense_hinge_clip = 1.8 rad, inside
# eq. (2)'s window), to ask whether a policy with this robot, observations and terminations can learn to
# pull the door into [1.5, 2.1] rad and keep it there, apart from whether the sparse reward finds it.
env:
  rewards:
    weights:
      dense_hinge_angle: 1.0
