# The paper-like spawn: every episode starts on four wheels, so the policy must learn to rear up (Fig. 5,
# phase A). On our model this is not learned within our budgets (docs/results/standing.md).
env:
  spawn:
    biped_fraction: 0.0
