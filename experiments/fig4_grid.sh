#!/bin/bash
# The Fig. 4 grid of docs/results/fig4/README.md as two lanes of one 1-thread run each, for a 2-core machine:
#   nohup bash experiments/fig4_grid.sh a >> fig4_lane_a.log 2>&1 &
#   nohup bash experiments/fig4_grid.sh b >> fig4_lane_b.log 2>&1 &
# Each lane runs its grids in order; a rerun skips every complete run, restores what the archive holds and
# resumes the unfinished run from its last checkpoint. The two lanes never share a grid (two launchers on the
# same grid would start the same runs). The lanes hold about the same number of iterations.
# FIG4_OUT (default runs/fig4) and FIG4_ARCHIVE (default docs/results/fig4) move the runs and the archive;
# FIG4_DRY_RUN=1 lists what each of the lane's grids has left (ablate --dry-run) and starts nothing.
# A grid with a failed run does not stop the lane (the lane exits 1 at its end); Ctrl-C or SIGTERM does (130).
set -uo pipefail
lane=${1:-}
if [[ "$lane" != a && "$lane" != b ]]; then
  echo "usage: bash experiments/fig4_grid.sh a|b   (the lane: a = pull door grid, push door grid and seeds 4-5," >&2
  echo "       two RND ablations; b = package grid, package and pull door seeds 4-5, two RND ablations)" >&2
  exit 2
fi
out=${FIG4_OUT:-runs/fig4}
archive=${FIG4_ARCHIVE:-docs/results/fig4}
one=(--workers 1 --threads 1)
[[ "${FIG4_DRY_RUN:-0}" == 1 ]] && one+=(--dry-run)
status=0
ablate() {
  python -m curiosity_rl.ablate "$@" "${one[@]}"
  local rc=$?
  if (( rc == 130 )); then exit 130; fi  # stopped by hand or at a session's end: the lane stops too
  if (( rc != 0 )); then status=1; fi
}
grid() { ablate "$@" --out "$out" --archive "$archive"; }
rnd_ablation() {
  ablate --task push_door --rewards curiosity --cw 100 --seeds 1-3 --max-iterations 1000 \
      --overlay "experiments/ablations/$1.yaml" --out "$out/rnd_ablations/$1" --archive "$archive/rnd_ablations/$1"
}
if [[ $lane == a ]]; then
  grid --task pull_door --rewards curiosity,sparse,dense --cw 50,100,200 --seeds 1-3
  grid --task push_door --rewards curiosity,sparse,dense --cw 50,100,200 --seeds 1-3 --max-iterations 1000
  grid --task push_door --rewards curiosity --cw 100 --seeds 4-5 --max-iterations 1000
  rnd_ablation rnd_predictor_same_size
  rnd_ablation rnd_reward_normalized
else
  grid --task package --rewards curiosity,sparse,dense --cw 50,100,200 --seeds 1-3
  grid --task package --rewards curiosity --cw 100 --seeds 4-5
  grid --task pull_door --rewards curiosity --cw 200 --seeds 4-5
  rnd_ablation rnd_state_unnormalized
  rnd_ablation critic_policy_obs
fi
exit $status
