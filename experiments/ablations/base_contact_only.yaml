# Pull-door study: only the base touching the world ends an episode (legged_gym's ANYmal termination);
# leg-leg contact still does. Hips, thighs and shanks touching the world are penalised instead, -1 per
# touching part per second. Evidence for trying it: with cw 200 (seed 1, model_700) the episodes that pulled
# the door past 1.0 rad ended by collision in 26%, mostly the right thigh against the wall or the door.
env:
  terminations:
    collision_parts: [base]
  rewards:
    weights:
      part_contact: 1.0
