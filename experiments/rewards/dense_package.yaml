# A.3.1's naive dense baseline for the package: right wheel to the package's right side, left wheel to its
# left side, package to bin; no RND.
rnd:
  enabled: false
env:
  rewards:
    weights:
      dense_right_wheel_package: 1.0
      dense_left_wheel_package: 1.0
      dense_package_bin: 1.0
