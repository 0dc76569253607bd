forked_from: docs/results/policies/package/model_2500.pt (copied with the metrics of docs/results/runs/package_shank_penalised_to3000_seed1 to a run directory)
iteration: 2500
config_differences:
- 'train.algorithm.gamma: 0.99 (source) vs 0.995 (command line)'
