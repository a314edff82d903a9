#!/usr/bin/env bash
# How far the segmenter's pruned recursion is from the exact one: segments simulated
# demonstrations (grasp 15, unscrew 10, peg 20 at SEED) and, if present, the HIRO
# snap-assembly successes, once with the default pruning and once exactly (`--exact`), and
# prints per group how many of the exact MAP changepoints the pruned run reproduces (within
# 2 samples), how many recordings come out identical, and the time each run took.
#   bash scripts/pruning_agreement.sh [SEED] [-- SEGMENT_ARGS...]     (default seed 4242)
set -euo pipefail
cd "$(dirname "$0")/.."
seed=4242
[[ $# -gt 0 && "$1" != "--" ]] && { seed=$1; shift; }
[[ "${1:-}" == "--" ]] && shift
cargo build --release -q -p manigraph-cli
bin=$PWD/target/release/manigraph
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
list=$work/recordings
: > "$list"
for task_n in grasp:15 unscrew:10 peg:20; do
  task=${task_n%%:*}; n=${task_n##*:}
  "$bin" simulate --task "$task" --demos "$n" --seed "$seed" --out "$work/$task" > /dev/null
  for f in "$work/$task"/demos/*.mcap; do echo "$task $f" >> "$list"; done
done
hiro=../shared/data/hiro_snap/success
if [[ -d $hiro ]]; then
  for d in "$hiro"/S-*; do echo "hiro $d" >> "$list"; done
fi
run() { # run NAME ARGS...: segments every recording into $work/NAME/GROUP-BASENAME.json
  local name=$1; shift
  mkdir -p "$work/$name"
  local start=$(date +%s.%N)
  while read -r group path; do
    "$bin" segment "$path" "$@" --out "$work/$name/$group-$(basename "$path").json"
  done < "$list"
  echo "$name: $(echo "$(date +%s.%N) - $start" | bc) s"
}
run pruned "$@"
run exact --exact "$@"
python3 - "$work" <<'PY'
import json, pathlib, sys
work = pathlib.Path(sys.argv[1])
groups = {}
for exact in sorted((work / "exact").glob("*.json")):
    a = json.loads(exact.read_text())["changepoints"]
    b = json.loads((work / "pruned" / exact.name).read_text())["changepoints"]
    g = groups.setdefault(exact.name.split("-")[0], [0, 0, 0, 0, 0])
    g[0] += 1
    g[1] += len(a)
    g[2] += sum(any(abs(x - y) <= 2 for y in b) for x in a)
    g[3] += len(b)
    g[4] += a == b
print("group    recordings  exact changepoints  reproduced  pruned changepoints  identical")
for name, (n, na, hit, nb, same) in groups.items():
    print(f"{name:8} {n:10} {na:19} {hit / max(na, 1):10.1%} {nb:20} {same:10}")
PY
