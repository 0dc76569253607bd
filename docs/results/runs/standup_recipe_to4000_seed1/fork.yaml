forked_from: docs/results/runs/standup_recipe_fork800_seed1/model_1999.pt
iteration: 1999
config_differences: []
