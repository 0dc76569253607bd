iterations: 1000
max_iterations: 1000
finished: true
final_success_last10: 0.0
torch_threads: 1
mujoco_threads: 1
checkpoint: null
