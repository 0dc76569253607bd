# Push door (paper 3.1-3.3): opens away from the robot; task reward 1.5 < q_hinge < 2.1.
extends: door.yaml
env:
  task:
    name: push_door
    door:
      opens: push
  rewards:
    weights:
      door_opened: 1.0
