forked_from: runs/standup_2048_scaled/push_door/curiosity_cw100_seed1/model_1000.pt
iteration: 1000
config_differences:
- 'env.spawn.joint_deviation_curriculum: [200, 350] (source) vs [1000, 1300] (command
  line)'
