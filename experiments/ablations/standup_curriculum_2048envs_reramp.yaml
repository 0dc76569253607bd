# On top of standup_curriculum.yaml and standup_curriculum_2048envs.yaml: the joint deviation ramp run
# a second time, from 0 again at iteration 1000 to Table 3's full deviation at 1300 (the paper's spawn from 1300
# on). Seed 1 of the 2048-env recipe learns to sit once the first ramp ends (9.2% door success at 1000); forked
# there with this second ramp it stands up again. From the paper's spawn, over 500 evaluation episodes, forks at
# 1000: seed 1 91.0% at 1650, seed 2 96.2% at 1500, seed 3 92.0% at 1600 (with one ramp seed 3 passed 90% at 1400).
# docs/results/standing.md, "A second deviation ramp in the recipe".
#   python -m curiosity_rl.train --task push_door --overlay experiments/ablations/standup_curriculum.yaml \
#       --overlay experiments/ablations/standup_curriculum_2048envs.yaml \
#       --overlay experiments/ablations/standup_curriculum_2048envs_reramp.yaml
env:
  spawn:
    joint_deviation_curriculum: [[200, 350], [1000, 1300]]
