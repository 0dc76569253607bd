forked_from: /work/main/docs/results/runs/standup_recipe_seed3/model_1999.pt
iteration: 1999
config_differences:
- 'env.num_envs: 512 (source) vs 2048 (command line)'
