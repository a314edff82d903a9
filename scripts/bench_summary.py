#!/usr/bin/env python3
"""Summarise the BOCPD criterion benchmark: ns per hypothesis·step, samples/s, ratios.

Run `cargo bench -p manigraph-bench --bench bocpd` first; this reads
target/criterion/bocpd_*/*/*/new/estimates.json (mean point estimates).
"""
import json
import pathlib
import sys

T = 1000
HYP_STEPS = T * (T + 1) // 2
root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")


def mean_seconds(group, impl, d):
    path = root / group / impl / str(d) / "new" / "estimates.json"
    if not path.exists():
        return None
    return json.loads(path.read_text())["mean"]["point_estimate"] * 1e-9


print("| d | manigraph exact: ns/hyp·step | samples/s | changepoint crate exact: ns/hyp·step | samples/s | ratio | manigraph pruned: samples/s | pruned vs exact |")
print("|---|---|---|---|---|---|---|---|")
for d in (1, 8, 32):
    ours = mean_seconds("bocpd_exact", "manigraph", d)
    theirs = mean_seconds("bocpd_exact", "changepoint_crate", d)
    pruned = mean_seconds("bocpd_pruned", "manigraph", d)
    if ours is None or theirs is None:
        continue
    cells = [
        str(d),
        f"{ours / HYP_STEPS * 1e9:.0f}",
        f"{T / ours:,.0f}",
        f"{theirs / HYP_STEPS * 1e9:.0f}",
        f"{T / theirs:,.0f}",
        f"{theirs / ours:.1f}×",
        f"{T / pruned:,.0f}" if pruned else "–",
        f"{ours / pruned:.1f}×" if pruned else "–",
    ]
    print("| " + " | ".join(cells) + " |")
