iterations: 647
max_iterations: 1000
finished: false
final_success_last10: 0.2367
torch_threads: 1
mujoco_threads: 1
checkpoint: model_600.pt
