# A.3.1's naive dense baseline for the doors: wheel-to-handle distance, handle angle, clipped hinge angle,
# added to the task, standing and shaping terms; no RND.
rnd:
  enabled: false
env:
  rewards:
    weights:
      dense_wheel_handle: 1.0
      dense_handle_angle: 1.0
      dense_hinge_angle: 1.0
