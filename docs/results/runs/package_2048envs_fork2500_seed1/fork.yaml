forked_from: docs/results/policies/package/model_2500.pt (copied with the metrics of docs/results/runs/package_shank_penalised_to3000_seed1 to a run directory)
iteration: 2500
config_differences:
- 'env.num_envs: 512 (source) vs 2048 (command line)'
- 'train.save_interval: 100 (source) vs 50 (command line)'
