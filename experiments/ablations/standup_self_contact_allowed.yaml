# With the stand-up recipe (standup_curriculum.yaml, apply it first), contact between two robot parts
# (legs crossing, a front shank on a hind thigh in the crouch) no longer ends an episode; any part but a wheel
# touching the world still does. Evidence for trying it (docs/results/standing.md, "Two levers measured"): of the
# recipe seed 2's model_1999 episodes that end by collision, 87 of 211 show a leg-leg contact on their last
# step and most of the rest in the first second show none (a brief contact within the step); 162 of 211 end
# within 1.0 s, in the rise. legged_gym's ANYmal C, the paper's lineage, simulates no self-collision
# (self_collisions = 1) and terminates on base contact only. Here the legs still collide physically.
env:
  terminations:
    self_collision: false
# Measured (seeds 1 and 2, 2000 iterations): more episodes stand up (51 / 80% of 500, recipe 43 / 62%), door
# success no better (30% / 0%, recipe 32 / 51%), and with leg-on-leg contact terminating again the policies
# stand up in 2-3%: they lean on it. A negative result; the default scope stays.
