#!/usr/bin/env bash
# Runs `manigraph evaluate` for grasp, unscrew and peg (20 successful + 20 faulty test
# executions) at each seed given and prints the scores per class (scripts/eval_summary.py).
#   bash scripts/evaluate_seeds.sh 2018 9071 31337
#   TASKS="grasp peg" bash scripts/evaluate_seeds.sh 2018      (a subset of the tasks)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -gt 0 ] || { echo "usage: $0 SEED..." >&2; exit 2; }
cargo build --release -q -p manigraph-cli
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for seed in "$@"; do
  tasks=(${TASKS:-grasp unscrew peg})
  for task in "${tasks[@]}"; do
    ./target/release/manigraph evaluate --task "$task" --successes 20 --failures 20 \
      --seed "$seed" --out "$out/$seed-$task.json" > /dev/null
  done
  echo "== seed $seed"
  files=()
  for task in "${tasks[@]}"; do files+=("$out/$seed-$task.json"); done
  python3 scripts/eval_summary.py "${files[@]}"
done
