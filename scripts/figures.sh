#!/usr/bin/env bash
# Regenerates the figures of the README and docs/simulator.md: one simulated
# demonstration per task, every modality over time with the true primitives and contacts.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p manigraph-cli
bin=./target/release/manigraph
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for task in grasp unscrew peg; do
  "$bin" simulate --task "$task" --demos 1 --seed 1 --out "$tmp/$task" >/dev/null
  "$bin" plot "$tmp/$task/demos/$task-demo-000.mcap" \
    --truth "$tmp/$task/demos/$task-demo-000.truth.json" \
    --out "docs/figures/$task-demo.svg"
done
echo "wrote docs/figures/{grasp,unscrew,peg}-demo.svg"
