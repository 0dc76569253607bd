# 2-core CPU profile: env count, network sizes and torch threads for the most learning per wall-clock
# minute on this machine (measurements in docs/results/).
env:
  num_envs: 512                 # 90% push-door success in fewer minutes than 256/1024 (docs/results/learning_speed.md)
  sim:
    nthread: 0
train:
  num_steps_per_env: 24
  actor:
    hidden_dims: [128, 64, 32]
  critic:
    hidden_dims: [128, 64, 32]
run:
  device: cpu
  torch_threads: 2
