"""What rsl_rl's RND extension lacks: curiosity-state choices, YAML -> rnd_cfg mapping, diagnostics."""

from curiosity_rl.rnd.curiosity import CURIOSITY_STATES, obs_groups_for, rnd_cfg_from_yaml

__all__ = ["CURIOSITY_STATES", "obs_groups_for", "rnd_cfg_from_yaml"]
