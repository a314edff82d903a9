#!/usr/bin/env python3
"""Score manigraph's default segmenter beside ruptures' PELT and BinSeg on a TCPD folder.

    pip install ruptures numpy
    cargo build --release
    python3 scripts/ruptures_tcpd.py fixtures/tcpd

ruptures: l2 cost, penalty 3·log(n) on z-scored data (missing values carried forward).
Metrics: the TCPD F1 (margin 5, alpha 0.5) and cover, as in manigraph's `score` module;
means over the univariate series except quality_control_*.
"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import ruptures as rpt


def true_positives(truth, pred, margin=5):
    pred = set(pred)
    hits = 0
    for t in sorted(truth):
        close = sorted((abs(t - x), x) for x in pred if abs(t - x) <= margin)
        if close:
            hits += 1
            pred.remove(close[0][1])
    return hits


def f1(annotations, pred, n):
    keep = lambda s: {i for i in s if 1 <= i <= n - 2} | {0}
    x = keep(pred)
    sets = [keep(a) for a in annotations]
    union = set().union(*sets)
    p = true_positives(union, x) / len(x)
    r = sum(true_positives(t, x) / len(t) for t in sets) / len(sets)
    return 0.0 if p + r == 0 else p * r / (0.5 * r + 0.5 * p)


def segments(points, n):
    cuts = sorted({i for i in points if 0 < i < n} | {0}) + [n]
    return [(a, b) for a, b in zip(cuts, cuts[1:])]


def cover(annotations, pred, n):
    ps = segments(pred, n)
    total = 0.0
    for a in annotations:
        c = 0.0
        for s, e in segments(a, n):
            best = max(max(0, min(e, pe) - max(s, ps_)) / (max(e, pe) - min(s, ps_)) for ps_, pe in ps)
            c += (e - s) * best
        total += c / n
    return total / len(annotations)


def load(path):
    d = json.loads(path.read_text())
    x = np.array([[np.nan if v is None else v for v in s["raw"]] for s in d["series"]], dtype=float).T
    for j in range(x.shape[1]):
        col = x[:, j]
        for i in range(len(col)):
            if np.isnan(col[i]):
                col[i] = col[i - 1] if i > 0 and not np.isnan(col[i - 1]) else np.nanmean(col)
    std = x.std(axis=0)
    std[std == 0] = 1.0
    return (x - x.mean(axis=0)) / std


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "fixtures/tcpd")
    annotations = json.loads((root / "annotations.json").read_text())
    binary = pathlib.Path(__file__).resolve().parent.parent / "target" / "release" / "manigraph"
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "scores.json"
        subprocess.run([str(binary), "score-tcpd", str(root), "--json", str(out)], check=True, stdout=subprocess.DEVNULL)
        ours = {s["name"]: s for s in json.loads(out.read_text())}
    rows = []
    for path in sorted(root.glob("*/*.json")):
        name = path.stem
        x = load(path)
        n = len(x)
        truth = list(annotations[name].values())
        pen = 3 * math.log(n)
        pelt = [b for b in rpt.Pelt(model="l2", min_size=1, jump=1).fit(x).predict(pen=pen) if b < n]
        binseg = [b for b in rpt.Binseg(model="l2", min_size=1, jump=1).fit(x).predict(pen=pen) if b < n]
        m = ours[name]["changepoints"]
        rows.append((name, [(f1(truth, p, n), cover(truth, p, n)) for p in ([], pelt, binseg, m)]))
    methods = ["no change", "PELT", "BinSeg", "manigraph"]
    print("| series | " + " | ".join(f"{m} F1 / cover" for m in methods) + " |")
    print("|---|" + "---|" * len(methods))
    for name, scores in rows:
        print(f"| {name} | " + " | ".join(f"{a:.3f} / {b:.3f}" for a, b in scores) + " |")
    counted = [s for name, s in rows if not name.startswith("quality_control")]
    means = [(np.mean([s[k][0] for s in counted]), np.mean([s[k][1] for s in counted])) for k in range(len(methods))]
    print(f"| **mean of {len(counted)}** | " + " | ".join(f"**{a:.3f} / {b:.3f}**" for a, b in means) + " |")


if __name__ == "__main__":
    main()
