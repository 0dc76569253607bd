forked_from: docs/results/runs/standup_recipe_seed3/model_1999.pt
iteration: 1999
config_differences: []
