forked_from: runs/src_pkg/model_2500.pt
iteration: 2500
config_differences:
- 'env.task.package.near_bin_margin: 0.3 (source) vs 0.1 (command line)'
