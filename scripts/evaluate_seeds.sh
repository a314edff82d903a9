#!/usr/bin/env bash
# Runs `manigraph evaluate` for grasp, unscrew and peg (20 successful + 20 faulty test
# executions) at each seed given and prints the scores per class (scripts/eval_summary.py).
#   bash scripts/evaluate_seeds.sh 2018 9071 31337
#   TASKS="grasp peg" bash scripts/evaluate_seeds.sh 2018      (a subset of the tasks)
#   JOBS=2 OUT=evals bash scripts/evaluate_seeds.sh 2018 9071  (two evaluations at a time;
#     keeps evals/SEED-TASK.json, for scripts/eval_table.py and scripts/bars.py)
#   EVAL_ARGS="--training-traversals 20" bash scripts/evaluate_seeds.sh 2018  (more options)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -gt 0 ] || { echo "usage: $0 SEED..." >&2; exit 2; }
cargo build --release -q -p manigraph-cli
if [ -n "${OUT:-}" ]; then
  out=$OUT
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
tasks=(${TASKS:-grasp unscrew peg})
for seed in "$@"; do
  for task in "${tasks[@]}"; do echo "$seed $task"; done
done | xargs -P "${JOBS:-1}" -n 2 sh -c '
  ./target/release/manigraph evaluate --task "$1" --successes 20 --failures 20 \
    --seed "$0" --out "'"$out"'/$0-$1.json" '"${EVAL_ARGS:-}"' > /dev/null'
for seed in "$@"; do
  echo "== seed $seed"
  files=()
  for task in "${tasks[@]}"; do files+=("$out/$seed-$task.json"); done
  python3 scripts/eval_summary.py "${files[@]}"
done
