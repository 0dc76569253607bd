"""experiments/fig4_grid.sh: the two lanes' ablate commands, with a stand-in `python` that records them."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "experiments" / "fig4_grid.sh"


def _lane(tmp_path: Path, lane: str, exit_codes: str = "0", **env: str) -> tuple[int, list[str], str]:
    """Run a lane with `python` recording its arguments and exiting with the next of `exit_codes`."""
    bin_dir, calls = tmp_path / "bin", tmp_path / "calls.txt"
    bin_dir.mkdir(parents=True, exist_ok=True)
    (tmp_path / "codes").write_text(exit_codes)
    fake = bin_dir / "python"
    fake.write_text(f'#!/bin/bash\necho "$*" >> {calls}\nn=$(wc -l < {calls})\n'
                    f'codes=($(cat {tmp_path / "codes"}))\nexit ${{codes[$(( (n - 1) % ${{#codes[@]}} ))]}}\n')
    fake.chmod(0o755)
    result = subprocess.run(["bash", str(SCRIPT), lane], cwd=ROOT, capture_output=True, text=True,
                            env={**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", **env})
    lines = calls.read_text().splitlines() if calls.exists() else []
    return result.returncode, lines, result.stderr


@pytest.mark.parametrize("lane, first, last", [
    ("a", "--task pull_door --rewards curiosity,sparse,dense --cw 50,100,200 --seeds 1-3 --out runs/fig4 "
          "--archive docs/results/fig4", "rnd_reward_normalized"),
    ("b", "--task package --rewards curiosity,sparse,dense --cw 50,100,200 --seeds 1-3 --out runs/fig4 "
          "--archive docs/results/fig4", "critic_policy_obs"),
])
def test_each_lane_runs_its_five_grids_with_one_thread_each(tmp_path, lane, first, last):
    rc, calls, _ = _lane(tmp_path, lane)
    assert rc == 0 and len(calls) == 5
    assert all(c.startswith("-m curiosity_rl.ablate ") and c.endswith("--workers 1 --threads 1") for c in calls)
    assert first in calls[0] and f"--overlay experiments/ablations/{last}.yaml" in calls[-1]
    assert f"--out runs/fig4/rnd_ablations/{last} --archive docs/results/fig4/rnd_ablations/{last}" in calls[-1]


def test_the_two_lanes_cover_the_plan_once(tmp_path):
    grids = []
    for lane in ("a", "b"):
        _, calls, _ = _lane(tmp_path / lane, lane)
        grids += [c.split(" --out ")[0] for c in calls]
    assert len(grids) == len(set(grids)) == 10
    assert sum("--seeds 4-5" in g for g in grids) == 3  # each task's default formulation, seeds 4 and 5


def test_settings_from_the_environment(tmp_path):
    _, calls, _ = _lane(tmp_path, "a", FIG4_OUT="/x/runs", FIG4_ARCHIVE="/x/archive", FIG4_DRY_RUN="1")
    assert "--out /x/runs --archive /x/archive" in calls[0] and all(c.endswith("--dry-run") for c in calls)


def test_a_failed_grid_does_not_stop_the_lane_but_a_stop_does(tmp_path):
    rc, calls, _ = _lane(tmp_path / "failed", "b", exit_codes="1 0")
    assert rc == 1 and len(calls) == 5
    rc, calls, _ = _lane(tmp_path / "stopped", "b", exit_codes="130")
    assert rc == 130 and len(calls) == 1


def test_an_unknown_lane_is_refused(tmp_path):
    rc, calls, err = _lane(tmp_path, "c")
    assert rc == 2 and calls == [] and "usage: bash experiments/fig4_grid.sh a|b" in err
