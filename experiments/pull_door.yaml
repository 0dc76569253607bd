# Pull door: opens towards the robot, which carries hooks on its front wheels (paper 4.1, footnote 2).
extends: door.yaml
env:
  task:
    name: pull_door
    door:
      opens: pull
      hooks: true
  rewards:
    weights:
      door_opened: 1.0
# The pull-door protocol (docs/results/pull_door.md section 7): cw 200, the top of Table 1's sweep, and A.1's discovery
# phase (standing and shaping terms x0.1) for the whole 2000 iterations, without the shaping ramp: with the
# ramp the learned pull collapsed into immediate terminations; without it seeds 1 and 3 end at 62.5% and 61.1%
# training success, seed 2 at 17.5%. The paper uses the schedule for the package task only.
rnd:
  weight: 200.0
schedule:
  enabled: true
  discovery_iterations: 2000
