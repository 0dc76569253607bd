"""Curiosity states and the mapping of our `rnd` YAML section onto rsl_rl's `algorithm.rnd_cfg`.

The env computes each task's curiosity state (paper 3.3 / 3.4) as the `rnd_state` observation group:
doors [q_hinge, q_handle, q_hinge_dot, q_handle_dot, min(|r_CH|, 2)], package [package velocity,
min(d_PB, 2), min(d_CP, 2)]. "full_obs" feeds RND the whole policy observation instead, the original RND
formulation the paper compares against ("Curiosity State Evaluation", 4.1).

`train.critic_obs` picks the critic's observation group: "critic" (the env's privileged group, the default)
or "policy" (the actor's observations only; experiments/ablations/critic_policy_obs.yaml).
"""

from __future__ import annotations

import copy

# rnd.state -> the observation groups rsl_rl's RND reads.
CURIOSITY_STATES: dict[str, list[str]] = {
    "curiosity": ["rnd_state"],
    "full_obs": ["policy"],
}

# train.critic_obs -> the observation groups rsl_rl's critic reads.
CRITIC_OBS: dict[str, list[str]] = {
    "critic": ["critic"],
    "policy": ["policy"],
}

# Keys of our `rnd` section passed to rsl_rl's RandomNetworkDistillation unchanged.
_RSL_RL_KEYS = ("weight", "weight_schedule", "predictor_hidden_dims", "target_hidden_dims", "num_outputs",
                "activation", "learning_rate", "state_normalization", "reward_normalization")


def rnd_cfg_from_yaml(rnd: dict) -> dict | None:
    """rsl_rl's `rnd_cfg` from our `rnd` section, or None when RND is off.

    rsl_rl multiplies `weight` by the env's step_dt itself (paper Table 1's weight is per second).
    """
    if not rnd["enabled"]:
        return None
    _check_state(rnd["state"])
    cfg = {key: copy.deepcopy(rnd[key]) for key in _RSL_RL_KEYS}
    if cfg["weight_schedule"] is None:
        cfg.pop("weight_schedule")
    return cfg


def obs_groups_for(rnd: dict, critic_obs: str = "critic") -> dict[str, list[str]]:
    """rsl_rl's `obs_groups`: actor on `policy`, critic on the group `critic_obs` names (train.critic_obs),
    RND on the chosen curiosity state."""
    groups = {"actor": ["policy"], "critic": list(CRITIC_OBS[check_critic_obs(critic_obs)])}
    if rnd["enabled"]:
        groups["rnd_state"] = list(CURIOSITY_STATES[_check_state(rnd["state"])])
    return groups


def _check_state(state: str) -> str:
    if state not in CURIOSITY_STATES:
        raise ValueError(f"rnd.state must be one of {sorted(CURIOSITY_STATES)}, got {state!r}")
    return state


def check_critic_obs(critic_obs: str) -> str:
    if critic_obs not in CRITIC_OBS:
        raise ValueError(f"train.critic_obs must be one of {sorted(CRITIC_OBS)}, got {critic_obs!r}")
    return critic_obs
