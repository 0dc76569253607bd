# Paper 4.1, "RND Evaluation": "Normalizing the reward empirically as in [9] does not improve training and
# prevents the reward from converging to values close to zero." The intrinsic reward is divided by a running
# std (rsl_rl's reward_normalization); paper_claims.py compares each run's final / peak intrinsic reward with
# the push door cw 100 runs.
rnd:
  reward_normalization: true
