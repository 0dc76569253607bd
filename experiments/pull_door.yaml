# Pull door: opens towards the robot, which carries hooks on its front wheels (paper 4.1, footnote 2).
extends: door.yaml
env:
  task:
    name: pull_door
    door:
      opens: pull
      hooks: true
  rewards:
    weights:
      door_opened: 1.0
