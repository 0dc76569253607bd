# Package task: A.1's ramp waits until the task is learned (not in the paper, which starts it at iteration 1000).
# Evidence for trying it (docs/results/package.md section 5): the only package run that kept the task through
# the ramp entered it at 41% training success (the default's seed 1); the runs that lost it (grace with and
# without the termination penalty, seeds 2 and 3) entered it at 7-21%, and stood still or ended their episodes
# at once by its end. With this overlay the discovery scale holds from iteration 1000 on until the mean
# `Metrics/success_rate` of the last 10 iterations reaches 0.3; then the 500-iteration ramp runs as in A.1.
# A run whose success never gets there stays in the discovery phase, as with discovery_only.yaml.
schedule:
  enabled: true
  discovery_iterations: 1000     # the earliest start (A.1's)
  ramp_iterations: 500
  ramp_start_success: 0.3
  ramp_start_window: 10
