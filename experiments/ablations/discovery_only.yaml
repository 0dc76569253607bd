# Pull-door study: A.1's discovery phase (standing and shaping terms x0.1) for the whole 2000-iteration budget, no
# ramp. Evidence for trying it: with the full schedule (seed 1, cw 200) the pull was learned in discovery
# (55% of deterministic episodes in the window at iteration 1100) and lost in the ramp, whether the rewards
# were clipped at 0 (8% at 1400, action std growing to 1.7) or not (collapse into immediate terminations);
# the paper presents its shaping phase as making behaviour "more pleasing", not as part of discovering it.
schedule:
  enabled: true
  discovery_iterations: 2000
