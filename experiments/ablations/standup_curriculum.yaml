# Issue 14: the paper's spawn (four wheels) reached through a reverse curriculum of scripted stand-ups
# (benchmarks/standup_probe.py, docs/results/standing.md). Training resets start from the recorded stand-ups'
# states, from the stood-up state at iteration 0 back to the four-wheel spawn at `standup_curriculum[1]`;
# from then on every reset is the paper's four-wheel spawn. Evaluation and play always use the paper's spawn.
env:
  spawn:
    biped_fraction: 0.0
    standup_demos: docs/results/standup/demos.npz
    standup_curriculum: [0, 400]
