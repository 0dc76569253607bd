# Original RND: the curiosity module on the whole policy observation (paper 4.1, "Curiosity State Evaluation").
rnd:
  state: full_obs
