# Pull-door study: A.1's discovery-phase reward schedule (standing and shaping terms x0.1 for 1000
# iterations, then ramped to 1 over 500), which the paper uses for the package task, applied to a door.
# Evidence for trying it: with cw 200 (seed 1) the policy pulled the door wide at iteration 700 and lost the
# pull as the intrinsic reward faded; a pull that falls or collides costs up to 8 s of standing reward
# (~1 per step at full scale) while a door swinging through the window pays a few tenths of a second.
schedule:
  enabled: true
