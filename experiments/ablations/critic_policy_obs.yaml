# Paper 4.1, "Curiosity State Evaluation": "Using a curiosity state instead of the observation space allows the
# use of privileged information which might not be directly observable in the real world, but is available in
# simulation." The paper names no privileged critic; ours (train.critic_obs: critic, docs/env.md) sees the
# policy terms noise-free and unmasked plus base height and, for doors, hinge and handle angles and velocities
# and the unlocked / marker-visible flags (package: its velocity and contact flags). Here the critic sees the
# policy's own (noisy, FOV-masked) observations, so privileged information reaches learning through the
# curiosity state alone; paper_claims.py counts the successful push door runs.
train:
  critic_obs: policy
