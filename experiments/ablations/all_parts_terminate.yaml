# The collision scope of A.1 read literally ("an episode terminates early if the robot is in collision"): any
# contact of base, hip, thigh or shank with the world ends the episode, and nothing is penalised instead.
# The door tasks' default; on the package task it restores the scope it had before the shank-contact penalty (its default now
# penalises shank contacts, docs/results/package.md).
env:
  terminations:
    collision_parts: [base, hip, thigh, shank]
  rewards:
    weights:
      part_contact: 0.0
