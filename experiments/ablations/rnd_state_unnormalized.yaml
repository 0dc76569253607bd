# Paper 4.1, "RND Evaluation": "In contrast, normalization of the curiosity state is crucial for a proper
# decay of the intrinsic reward over the course of training." The curiosity state reaches RND raw (no running
# mean / variance); paper_claims.py compares each run's final / peak intrinsic reward with the push door cw 100
# runs (a higher ratio: less decay).
rnd:
  state_normalization: false
