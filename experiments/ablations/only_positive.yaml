# Pull-door study: clip each step's extrinsic reward (task + standing + shaping) at 0, legged_gym's
# only_positive_rewards (the pipeline of the paper's [15]). Evidence for trying it: with the discovery
# schedule (cw 200, seed 1) the pull door reached 34% success at iteration 1166, then, as the ramp raised the
# shaping penalties under an action std of 1.4, every episode ended by collision within 8-16 steps (iterations
# 1220-1300): the penalties made each step's reward negative and ending the episode at once paid.
env:
  rewards:
    only_positive: true
