iterations: 1000
max_iterations: 1000
finished: true
final_success_last10: 0.9248
torch_threads: 1
mujoco_threads: 1
checkpoint: model_999.pt
