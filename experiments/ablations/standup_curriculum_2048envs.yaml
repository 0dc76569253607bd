# On top of standup_curriculum.yaml: the same recipe at 2048 envs, its phases scaled to the samples
# (4x the samples per iteration, so a quarter of the iterations per phase): demos over iterations 0-200, the
# joint deviation ramp over 200-350, the paper's spawn from 350. From the paper's spawn, over 500 evaluation
# episodes: seed 2 91.6% at iteration 1000, seed 3 93.0% at 1500, seed 1 9.2% at 1000 (it learns to sit);
# docs/results/standing.md, "The scaled recipe at 2048 envs to 1000 iterations" and "Three seeds of the
# 2048-env recipe within 2000 iterations".
#   python -m curiosity_rl.train --task push_door --overlay experiments/ablations/standup_curriculum.yaml \
#       --overlay experiments/ablations/standup_curriculum_2048envs.yaml
env:
  num_envs: 2048
  spawn:
    standup_curriculum: [0, 200]
    joint_deviation_curriculum: [200, 350]
train:
  save_interval: 50
