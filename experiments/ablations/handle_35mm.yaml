# The door handle of the first release (before the lever moved to 60 mm): the lever's axis 35 mm off the door face, which
# leaves 21 mm behind the lever, less than the pull-door hook's 24 mm. Push- and pull-door results in
# docs/results dated before the pull-door study used it; rerun one with --overlay experiments/ablations/handle_35mm.yaml.
env:
  task:
    door:
      handle_standoff: 0.035
