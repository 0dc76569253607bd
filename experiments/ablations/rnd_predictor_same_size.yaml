# Paper 4.1, "RND Evaluation": "While a predictor of the same size as the target should be able to fully
# approximate the target, choosing a larger predictor leads to more consistent intrinsic reward curves over
# different training runs." The predictor here has the target's single hidden layer of 5 (default [5, 5]);
# paper_claims.py compares the seeds' spread of the intrinsic reward with the push door cw 100 runs.
rnd:
  predictor_hidden_dims: [5]
