#!/usr/bin/env bash
# Skill learning on simulated demonstrations, scored against the simulator's truth:
# for each seed, simulates grasp (15), unscrew (10) and peg (20) demonstrations, runs
# `manigraph learn` and prints score_sim_skills.py's summary (skills, segments per
# demonstration, time-sample ARI against the true primitives).
#   bash scripts/sim_skills.sh [SEED...] [-- LEARN_ARGS...]     (default seed 4242)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=()
while [[ $# -gt 0 && "$1" != "--" ]]; do seeds+=("$1"); shift; done
[[ "${1:-}" == "--" ]] && shift
[[ ${#seeds[@]} -eq 0 ]] && seeds=(4242)
cargo build --release -q -p manigraph-cli
bin=target/release/manigraph
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for seed in "${seeds[@]}"; do
  for task_n in grasp:15 unscrew:10 peg:20; do
    task=${task_n%%:*}; n=${task_n##*:}; dir="$work/$seed/$task"
    "$bin" simulate --task "$task" --demos "$n" --seed "$seed" --out "$dir" > /dev/null
    "$bin" learn "$dir" --out "$dir/model" "$@" > /dev/null
    echo "seed $seed $task: $(python3 scripts/score_sim_skills.py "$dir/model" "$dir" | tail -1)"
  done
done
