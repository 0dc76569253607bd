forked_from: docs/results/runs/standup_recipe_2048envs_scaled_seed3/model_1000.pt
iteration: 1000
config_differences:
- 'env.spawn.joint_deviation_curriculum: [200, 350] (source) vs [[200, 350], [1000,
  1300]] (command line)'
