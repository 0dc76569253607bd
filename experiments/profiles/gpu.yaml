# The paper's scale: 4096 envs (simulated on the CPU cores, PPO on the GPU).
env:
  num_envs: 4096
train:
  num_steps_per_env: 24
  actor:
    hidden_dims: [512, 256, 128]
  critic:
    hidden_dims: [512, 256, 128]
run:
  device: cuda
  torch_threads: 4
