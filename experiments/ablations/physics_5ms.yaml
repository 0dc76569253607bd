# The physics of the first release (before the default CPU profile): 200 Hz physics, 4 substeps per 20 ms policy step,
# Newton 20 / 10 iterations. Every result in docs/results dated before 2026-12-14 was trained with it;
# rerun one with --overlay experiments/ablations/physics_5ms.yaml.
env:
  sim:
    timestep: 0.005
    decimation: 4
    iterations: 20
    ls_iterations: 10
