iterations: 716
max_iterations: 2000
finished: false
final_success_last10: 0.0
torch_threads: 1
mujoco_threads: 1
checkpoint: model_700.pt
