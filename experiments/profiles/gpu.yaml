# The paper's scale on one GPU: 4096 envs, the physics on MuJoCo Warp (pip install -e ".[gpu]") and the env's
# step path in torch on the same device (envs/xp.py), PPO on CUDA. Not yet run on a GPU here.
env:
  num_envs: 4096
  sim:
    backend: warp
    namespace: torch
train:
  num_steps_per_env: 24
  actor:
    hidden_dims: [512, 256, 128]
  critic:
    hidden_dims: [512, 256, 128]
run:
  device: cuda
  torch_threads: 4
