"""The paper's claims as data, each with a verdict on a directory of runs (the last table of report.md).

Every claim is checked on the runs `report` loads: `<root>/<task>/<reward>[_cw<w>]_seed<s>/` for the grid, and
`<root>/rnd_ablations/<name>/...` (any depth, e.g. an ablate.py --out per ablation) for the section 4.1 RND
ablations, which are compared with the push door cw 100 runs of the grid.

A run is successful when its final success (mean `Metrics/success_rate` of its last FINAL_WINDOW
iterations) exceeds 25% (the paper's 4.1). A run is complete when its last logged iteration is
`run.max_iterations - 1` of its config.yaml and that budget is at least the plan's (without a config.yaml: the
plan's budget). Verdicts: "reproduced" / "not reproduced" once every part has its planned complete runs, or
has enough of them that the rest cannot change its count's verdict (a part decided "not reproduced" decides
its claim), else "pending"; every row gives the measured numbers, those
of a pending part over the runs in so far.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from curiosity_rl.ablate import FINAL_WINDOW
from curiosity_rl.report import SMOOTH, Run, _smooth

REPRODUCED, NOT_REPRODUCED, PENDING = "reproduced", "not reproduced", "pending"
PAPER_TASKS = ("push_door", "pull_door", "package")
WEIGHTS = (50.0, 100.0, 200.0)  # Fig. 4's intrinsic weights
ABLATIONS_DIR = "rnd_ablations"
ABLATION_TASK = "push_door"  # the RND ablations run on the push door at cw 100 (experiments/ablations/rnd_*.yaml)
ABLATION_WEIGHT = 100.0
ABLATIONS = ("rnd_predictor_same_size", "rnd_reward_normalized", "rnd_state_unnormalized", "critic_policy_obs")


@dataclass(frozen=True)
class Plan:
    """How many runs, of how many iterations, a verdict waits for; the success criterion."""

    seeds: int = 3  # per formulation (and per RND ablation)
    default_seeds: int = 5  # curiosity at the task's default weight (Fig. 4, 5: seeds 1-5)
    iterations: dict[str, int] = field(default_factory=lambda: {"push_door": 1000, "pull_door": 2000,
                                                                "package": 2000})
    threshold: float = 0.25
    window: int = FINAL_WINDOW

    def budget(self, task: str) -> int:
        if task not in self.iterations:
            raise ValueError(f"no planned iteration budget for task {task!r}; planned: {sorted(self.iterations)}")
        return self.iterations[task]


@dataclass
class Verdict:
    key: str
    claim: str
    source: str  # the paper's figure / section
    ours: str  # the measured numbers
    verdict: str


@dataclass(frozen=True)
class Claim:
    key: str
    text: str
    source: str
    check: Callable[["Evidence"], tuple[str, str]]  # -> (verdict, ours)


@dataclass
class Evidence:
    """The loaded runs, grouped: the grid by (task, formulation), the RND ablations by name."""

    grid: dict[tuple[str, str], list[Run]]
    ablations: dict[str, list[Run]]
    plan: Plan


# ---------------------------------------------------------------------------------------------- runs
def split_runs(runs: list[Run], root: Path) -> tuple[list[Run], dict[str, list[Run]]]:
    """(grid runs, RND ablation runs by name): a run below `<root>/rnd_ablations/<name>/` is an ablation's."""
    grid, ablations = [], {}
    base = Path(root) / ABLATIONS_DIR
    for run in runs:
        name = _ablation_name(run, base)
        if name is None:
            grid.append(run)
        else:
            ablations.setdefault(name, []).append(run)
    return grid, ablations


def _ablation_name(run: Run, base: Path) -> str | None:
    if run.path is None:
        return None
    try:
        parts = Path(run.path).relative_to(base).parts
    except ValueError:
        return None
    return parts[0] if len(parts) > 1 else None


def group(runs: list[Run]) -> dict[tuple[str, str], list[Run]]:
    groups: dict[tuple[str, str], list[Run]] = {}
    for run in runs:
        groups.setdefault((run.task, run.formulation), []).append(run)
    return groups


def evidence(runs: list[Run], root: Path, plan: Plan | None = None) -> Evidence:
    grid, ablations = split_runs(runs, root)
    return Evidence(group(grid), ablations, plan or Plan())


def is_complete(run: Run, plan: Plan) -> bool:
    """Its last iteration is its config's max_iterations - 1, a budget of at least the plan's."""
    budget = plan.budget(run.task)
    target = budget if run.max_iterations is None else run.max_iterations
    return target >= budget and int(np.nanmax(run.iteration)) >= target - 1


def is_successful(run: Run, plan: Plan) -> bool:
    return run.final_success(plan.window) > plan.threshold


def cw_formulation(weight: float) -> str:
    return f"curiosity_cw{weight:g}"  # run_dir.run_name's


@lru_cache(maxsize=None)
def default_weight(task: str) -> float:
    """The task YAML's rnd.weight (Table 1: push door and package 100, pull door 200)."""
    from curiosity_rl.envs.registry import load_config

    return float(load_config(task)["rnd"]["weight"])


def paper_best(task: str) -> float:
    """The paper's best policy success of a task, read from its env class's paper_results."""
    from curiosity_rl.envs.registry import paper_result

    text = paper_result(task, "curiosity")
    match = re.search(r"best policy (\d+(?:\.\d+)?)%", text)
    if match is None:
        raise ValueError(f"{task}: its env class's paper_results give no 'best policy N%' for curiosity "
                         f"(got {text!r})")
    return float(match.group(1)) / 100


def _pct(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{100 * x:.0f}%"


def combine(verdicts: list[str]) -> str:
    """A claim's verdict from its parts': one part not reproduced decides it, else any pending keeps it open."""
    if NOT_REPRODUCED in verdicts:
        return NOT_REPRODUCED
    if PENDING in verdicts or not verdicts:
        return PENDING
    return REPRODUCED


# ---------------------------------------------------------------------------------------------- counts
@dataclass
class Part:
    """One group of runs a claim counts, with how many complete runs it waits for."""

    task: str
    label: str
    runs: list[Run]
    planned: int

    def complete(self, plan: Plan) -> list[Run]:
        return [r for r in self.runs if is_complete(r, plan)]

    def decided(self, plan: Plan) -> bool:
        return len(self.complete(plan)) >= self.planned


def count_part(part: Part, plan: Plan, ok: Callable[[int, int], bool]) -> tuple[str, str]:
    """(verdict, text) of a count claim: `ok(successful, runs)` over the complete runs once the planned are in,
    or before, once no outcome of the runs still to come could change it (package cw 100 at 0 of 3 complete
    cannot reach 4 of 5); while pending, the text counts every run so far and says how many are complete."""
    complete = part.complete(plan)
    good = sum(is_successful(r, plan) for r in complete)
    if part.decided(plan):
        return (REPRODUCED if ok(good, len(complete)) else NOT_REPRODUCED), f"{part.label} {good}/{len(complete)}"
    left = part.planned - len(complete)
    outcomes = {ok(good + more, part.planned) for more in range(left + 1)}
    if complete and len(outcomes) == 1:
        return ((REPRODUCED if outcomes.pop() else NOT_REPRODUCED),
                f"{part.label} {good}/{len(complete)} ({left} of {part.planned} still to come cannot change it)")
    so_far = sum(is_successful(r, plan) for r in part.runs)  # the unfinished runs' too, as they stand
    return PENDING, (f"{part.label} {so_far}/{len(part.runs)} so far ({len(complete)}/{part.planned} complete, "
                     f"{plan.budget(part.task)} it)")


def _count_claim(parts: list[tuple[Part, Callable[[int, int], bool]]], plan: Plan) -> tuple[str, str]:
    results = [count_part(part, plan, ok) for part, ok in parts]
    return combine([v for v, _ in results]), "; ".join(text for _, text in results)


def _grid_part(ev: Evidence, task: str, formulation: str, planned: int, label: str | None = None) -> Part:
    return Part(task, label or f"{task} {formulation}", ev.grid.get((task, formulation), []), planned)


def _weight_seeds(task: str, weight: float, plan: Plan) -> int:
    return plan.default_seeds if weight == default_weight(task) else plan.seeds


def none_learned(good: int, n: int) -> bool:
    return good == 0


def at_least(fraction: float) -> Callable[[int, int], bool]:
    return lambda good, n: n > 0 and good >= fraction * n - 1e-9


# ---------------------------------------------------------------------------------------------- claims a-e
def check_sparse(ev: Evidence) -> tuple[str, str]:
    return _count_claim([(_grid_part(ev, task, "sparse", ev.plan.seeds), none_learned) for task in PAPER_TASKS],
                        ev.plan)


def check_dense(ev: Evidence) -> tuple[str, str]:
    parts = [(_grid_part(ev, "push_door", "dense", ev.plan.seeds), at_least(2 / 3))]
    parts += [(_grid_part(ev, task, "dense", ev.plan.seeds), none_learned) for task in ("pull_door", "package")]
    verdict, text = _count_claim(parts, ev.plan)
    push = ev.grid.get(("push_door", "dense"), [])
    if push:
        mean = float(np.nanmean([r.final_success(ev.plan.window) for r in push]))
        text += f"; push_door dense mean final success {_pct(mean)} (paper 91% average)"
    return verdict, text


def check_default_weight(ev: Evidence) -> tuple[str, str]:
    parts = [(_grid_part(ev, task, cw_formulation(default_weight(task)), ev.plan.default_seeds), at_least(4 / 5))
             for task in PAPER_TASKS]
    return _count_claim(parts, ev.plan)


def check_every_weight(ev: Evidence) -> tuple[str, str]:
    parts = [(_grid_part(ev, task, cw_formulation(w), _weight_seeds(task, w, ev.plan)), at_least(1 / 3))
             for task in PAPER_TASKS for w in WEIGHTS]
    return _count_claim(parts, ev.plan)


def check_best_policy(ev: Evidence) -> tuple[str, str]:
    verdicts, texts = [], []
    for task in PAPER_TASKS:
        verdict, text = _best_policy(ev, task)
        verdicts.append(verdict)
        texts.append(text)
    return combine(verdicts), "; ".join(texts)


def _best_policy(ev: Evidence, task: str) -> tuple[str, str]:
    """Best final success of the task's curiosity runs against the paper's; waits for the Fig. 4 grid."""
    paper = paper_best(task)
    grid = [_grid_part(ev, task, cw_formulation(w), _weight_seeds(task, w, ev.plan)) for w in WEIGHTS]
    decided = all(part.decided(ev.plan) for part in grid)
    runs = [r for (t, f), members in ev.grid.items() if t == task and f.startswith("curiosity")
            for r in members]
    counted = [r for r in runs if is_complete(r, ev.plan)] if decided else runs
    finals = [r.final_success(ev.plan.window) for r in counted]
    best = max((f for f in finals if np.isfinite(f)), default=float("nan"))
    text = f"{task} best {_pct(best)} of {len(counted)} runs (paper {_pct(paper)})"
    if not decided:
        done = sum(len(part.complete(ev.plan)) for part in grid)
        return PENDING, text + f" so far ({done}/{sum(p.planned for p in grid)} of the cw 50/100/200 grid complete)"
    return (REPRODUCED if np.isfinite(best) and abs(best - paper) <= 0.10 + 1e-9 else NOT_REPRODUCED), text


# ---------------------------------------------------------------------------------------------- claims f
def intrinsic_curves(runs: list[Run]) -> np.ndarray:
    """The runs' intrinsic reward curves, each smoothed over SMOOTH iterations, cut to the shortest."""
    curves = [_smooth(r.intrinsic, SMOOTH) for r in runs if r.intrinsic is not None]
    if not curves:
        return np.empty((0, 0))
    length = min(c.size for c in curves)
    return np.array([c[:length] for c in curves])


def seed_spread(runs: list[Run]) -> float:
    """How far the seeds' intrinsic reward curves lie apart: the across-seed std (ddof 1) at each iteration,
    averaged over iterations, over the mean curve's average (scale-free; nan under 2 runs)."""
    curves = intrinsic_curves(runs)
    if curves.shape[0] < 2:
        return float("nan")
    with np.errstate(invalid="ignore"):
        std = np.nanmean(np.nanstd(curves, axis=0, ddof=1))
        level = np.nanmean(np.nanmean(curves, axis=0))
    return float(std / level) if level > 0 else float("nan")


def final_over_peak(run: Run, window: int) -> float:
    """Final intrinsic reward (mean of the last `window` iterations) over the peak of its smoothed curve."""
    if run.intrinsic is None:
        return float("nan")
    values = run.intrinsic[np.isfinite(run.intrinsic)]
    peak = np.nanmax(_smooth(run.intrinsic, SMOOTH)) if values.size else float("nan")
    if not values.size or not peak > 0:
        return float("nan")
    return float(np.mean(values[-window:]) / peak)


def decay_ratio(runs: list[Run], window: int) -> float:
    ratios = [final_over_peak(r, window) for r in runs]
    ratios = [x for x in ratios if np.isfinite(x)]
    return float(np.mean(ratios)) if ratios else float("nan")


def ablation_runs(ev: Evidence, name: str) -> list[Run]:
    """An ablation's push door cw 100 runs (others in its folder are not its comparison)."""
    return [r for r in ev.ablations.get(name, [])
            if r.task == ABLATION_TASK and r.formulation == cw_formulation(ABLATION_WEIGHT)]


def default_runs(ev: Evidence) -> list[Run]:
    """The grid's push door cw 100 runs, which every RND ablation is compared with."""
    return ev.grid.get((ABLATION_TASK, cw_formulation(ABLATION_WEIGHT)), [])


def _comparison(ev: Evidence, name: str) -> tuple[Part, Part]:
    default = Part(ABLATION_TASK, f"{ABLATION_TASK} {cw_formulation(ABLATION_WEIGHT)}", default_runs(ev),
                   _weight_seeds(ABLATION_TASK, ABLATION_WEIGHT, ev.plan))
    return Part(ABLATION_TASK, f"{ABLATION_TASK} {name}", ablation_runs(ev, name), ev.plan.seeds), default


def _compare(ev: Evidence, name: str, measure: Callable[[list[Run]], float], what: str,
             expect_higher: bool = True) -> tuple[str, str]:
    """The ablation's `measure` against the default's over their complete runs (or all runs so far)."""
    ablation, default = _comparison(ev, name)
    decided = ablation.decided(ev.plan) and default.decided(ev.plan)
    sets = [(p.complete(ev.plan) if decided else p.runs) for p in (ablation, default)]
    values = [measure(runs) for runs in sets]
    text = (f"{what}: {name} {_num(values[0])} ({len(sets[0])} runs) vs default cw 100 {_num(values[1])} "
            f"({len(sets[1])} runs)")
    if not decided:
        return PENDING, text + (f" so far ({len(ablation.complete(ev.plan))}/{ablation.planned} and "
                                f"{len(default.complete(ev.plan))}/{default.planned} complete)")
    if not all(np.isfinite(values)):
        return PENDING, text + f" (not measurable: no {what} for the complete runs)"
    higher = values[0] > values[1]
    return (REPRODUCED if higher == expect_higher else NOT_REPRODUCED), text


def _num(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{x:.3g}"


def check_predictor_same_size(ev: Evidence) -> tuple[str, str]:
    return _compare(ev, "rnd_predictor_same_size", seed_spread, "seed spread of the intrinsic reward")


def check_reward_normalized(ev: Evidence) -> tuple[str, str]:
    return _compare(ev, "rnd_reward_normalized", lambda runs: decay_ratio(runs, ev.plan.window),
                    "final/peak intrinsic reward")


def check_state_unnormalized(ev: Evidence) -> tuple[str, str]:
    return _compare(ev, "rnd_state_unnormalized", lambda runs: decay_ratio(runs, ev.plan.window),
                    "final/peak intrinsic reward")


def check_critic_policy_obs(ev: Evidence) -> tuple[str, str]:
    ablation, default = _comparison(ev, "critic_policy_obs")
    verdict, text = count_part(ablation, ev.plan, at_least(1 / 3))
    _, default_text = count_part(default, ev.plan, at_least(4 / 5))
    return verdict, f"{text} (default, privileged critic: {default_text})"


CLAIMS: tuple[Claim, ...] = (
    Claim("a", "sparse reward (extrinsic only) learns no task: 0/N successful on every task", "Fig. 4, 4.1",
          check_sparse),
    Claim("b", "dense reward learns the push door (>= 2/3 runs successful; paper 91% average) but neither the "
               "pull door nor the package (0/N)", "Fig. 4, 4.1 Emerging Behaviors", check_dense),
    Claim("c", "curiosity at each task's default weight (push door cw 100, pull door cw 200, package cw 100) "
               "is successful in >= 4/5 seeds", "Fig. 4, Fig. 5", check_default_weight),
    Claim("d", "every intrinsic weight of 50, 100, 200 is successful in >= 1/3 runs (\"the weight of the "
               "intrinsic reward does not require extensive tuning\")", "Fig. 4, 4.1 RND Evaluation",
          check_every_weight),
    Claim("e", "best policy within 10 points of the paper's best (push door 99%, pull door 92%, package 99%)",
          "Fig. 8, 4.1", check_best_policy),
    Claim("f1", "a predictor the same size as the target gives less consistent intrinsic reward curves "
                "(larger spread across seeds than the [5, 5] predictor)", "4.1 RND Evaluation",
          check_predictor_same_size),
    Claim("f2", "intrinsic reward normalisation prevents the reward from converging to values close to zero "
                "(higher final/peak intrinsic reward)", "4.1 RND Evaluation", check_reward_normalized),
    Claim("f3", "without curiosity state normalisation the intrinsic reward does not decay properly (higher "
                "final/peak intrinsic reward)", "4.1 RND Evaluation", check_state_unnormalized),
    Claim("f4", "privileged information in the curiosity state suffices: the push door is learned (>= 1/3 "
                "runs) with the critic on the policy's observations only", "4.1 Curiosity State Evaluation",
          check_critic_policy_obs),
)


def check_root(root: str | Path, plan: Plan | None = None) -> list[Verdict]:
    """Every claim's verdict on the runs under `root` (report.find_runs)."""
    from curiosity_rl.report import find_runs

    return evaluate(evidence(find_runs(Path(root)), Path(root), plan))


def evaluate(ev: Evidence) -> list[Verdict]:
    """Every claim's verdict, in CLAIMS' order."""
    verdicts = []
    for claim in CLAIMS:
        verdict, ours = claim.check(ev)
        verdicts.append(Verdict(claim.key, claim.text, claim.source, ours, verdict))
    return verdicts


def claims_table(verdicts: list[Verdict]) -> str:
    lines = ["| claim | paper | ours | verdict |", "|---|---|---|---|"]
    for v in verdicts:
        lines.append(f"| ({v.key}) {_cell(v.claim)} | {_cell(v.source)} | {_cell(v.ours)} | **{v.verdict}** |")
    return "\n".join(lines)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def ablation_table(ev: Evidence) -> str:
    """One line per RND ablation (and the default): runs, complete, successful, spread, final/peak."""
    lines = ["| ablation | runs | complete | successful | seed spread of the intrinsic reward | "
             "final/peak intrinsic reward |", "|---|---|---|---|---|---|"]
    rows = [("default (push_door cw 100)", default_runs(ev))]
    rows += [(name, ablation_runs(ev, name)) for name in sorted(ev.ablations)]
    for name, runs in rows:
        done = sum(is_complete(r, ev.plan) for r in runs)
        good = sum(is_successful(r, ev.plan) for r in runs)
        lines.append(f"| {name} | {len(runs)} | {done} | {good}/{len(runs)} | {_num(seed_spread(runs))} | "
                     f"{_num(decay_ratio(runs, ev.plan.window))} |")
    return "\n".join(lines)
