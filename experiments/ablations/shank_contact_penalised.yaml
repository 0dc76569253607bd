# Pull-door study: a narrower collision termination, as legged_gym's ANYmal does it. Base, hips and thighs
# touching the world still end an episode, as does leg-leg contact; a shank touching the world (the door,
# its lever, the wall) is penalised instead, -1 per touching shank per second (legged_gym's collision term).
# Evidence for trying it: in the first 60 mm pull-door run, RF_SHANK x handle was the commonest contact at
# collision terminations (model_600), and the door stalls at 0.3-0.5 rad against the pressing front leg.
env:
  terminations:
    collision_parts: [base, hip, thigh]
  rewards:
    weights:
      part_contact: 1.0
