forked_from: docs/results/runs/standup_recipe_seed2/model_1999.pt
iteration: 1999
config_differences: []
