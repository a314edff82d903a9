#!/usr/bin/env bash
# Regenerates the figures of the README and docs/simulator.md: one simulated
# demonstration per task, every modality over time with the true primitives and contacts;
# and from `manigraph demo`, each task's segments by skill and detection rates, and the
# grasp's manipulation graph.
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
# The report's segment timelines (Fig. 6 D-F) and detection rates (Fig. 10), seed 2018.
"$bin" demo --out "$tmp/report" 2>/dev/null >/dev/null
for task in grasp unscrew peg; do
  cp "$tmp/report/$task/segments.svg" "docs/figures/$task-segments.svg"
  cp "$tmp/report/$task/rates.svg" "docs/figures/$task-rates.svg"
done
cp "$tmp/report/grasp/manipulation_graph.svg" docs/figures/grasp-manipulation-graph.svg
echo "wrote docs/figures/{grasp,unscrew,peg}-{demo,segments,rates}.svg, grasp-manipulation-graph.svg"
