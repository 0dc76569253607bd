# Package task: a penalty on episodes that end early (legged_gym's termination term; not in the paper's Table 1).
# Evidence for trying it: package runs whose task reward stays rare collapse into deliberate leg crossings
# within ~0.1 s of the spawn once the intrinsic reward has faded, in the ramp (seeds 2 and 3) and even at the
# discovery scale (grace + discovery only, seed 2, iteration ~1150): a leaning robot's steps cost about four
# times what the standing terms pay it, so ending the episode is its best return. 250 x dt = -5 per early end
# at full scale (-0.5 at A.1's x0.1), above the ~-0.4 a leaning robot's next ~100 steps cost at x0.1.
# The three-seed runs of docs/results/package.md section 5 set it to 100 (--set env.rewards.weights.termination=100).
env:
  rewards:
    weights:
      termination: 250.0
