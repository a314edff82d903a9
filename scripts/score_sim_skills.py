#!/usr/bin/env python3
"""Scores a skill graph learned from simulated demonstrations against the teacher's true
primitives: the adjusted Rand index between learned skill and true primitive over time
samples (100 Hz, pooled over demonstrations), the number of skills and segments.

    manigraph simulate --task peg --demos 20 --seed 7 --out /tmp/peg
    manigraph learn /tmp/peg --out /tmp/peg/model
    python3 scripts/score_sim_skills.py /tmp/peg/model /tmp/peg [--table] [--reached] [--lags]

--reached puts each boundary where the primitive's actions were done instead of where the
next one's begin (the teacher's pause between them goes to the next primitive).
--table adds the seconds of each true primitive spent in each learned skill.
--lags adds, for each true primitive after the first, where the nearest learned skill
boundary lies relative to its start (s; negative: before it), median and range over the
demonstrations.

Reads DATA/demos/NAME.truth.json for the truth (the learner never does).
"""
import json
import statistics
import sys
from collections import Counter
from math import comb
from pathlib import Path


def label_at(intervals, t):
    for start, end, label in intervals:
        if start <= t < end:
            return label
    return None


def adjusted_rand_index(a, b):
    pairs = Counter(zip(a, b))
    rows, cols = Counter(a), Counter(b)
    n = len(a)
    index = sum(comb(v, 2) for v in pairs.values())
    sum_rows = sum(comb(v, 2) for v in rows.values())
    sum_cols = sum(comb(v, 2) for v in cols.values())
    expected = sum_rows * sum_cols / comb(n, 2)
    maximum = (sum_rows + sum_cols) / 2
    return 1.0 if maximum == expected else (index - expected) / (maximum - expected)


def main():
    model, data = Path(sys.argv[1]), Path(sys.argv[2])
    graph = json.loads((model / "skill_graph.json").read_text())
    learned, true = [], []
    segments = 0
    lags = {}
    for demo in graph["demos"]:
        truth = json.loads((data / "demos" / f"{demo['id']}.truth.json").read_text())
        prims = [(p["start"], p["end"], p["name"]) for p in truth["primitives"]]
        if "--reached" in sys.argv[3:]:
            # A primitive ends when its actions are done; the teacher's pause that follows
            # belongs to the next one.
            reached = [p["reached"] for p in truth["primitives"]]
            prims = [(0.0 if i == 0 else reached[i - 1],
                      end if i == len(prims) - 1 else reached[i], name)
                     for i, (_, end, name) in enumerate(prims)]
        segs = [(s["start"], s["end"], s["skill"]) for s in demo["segments"]]
        segments += len(segs)
        bounds = [start for start, _, _ in segs[1:]]
        for start, _, name in prims[1:]:
            if bounds:
                lags.setdefault(name, []).append(min((b - start for b in bounds), key=abs))
        end = prims[-1][1]
        for k in range(int(end * 100)):
            t = k / 100
            a, b = label_at(segs, t), label_at(prims, t)
            if a is not None and b is not None:
                learned.append(a)
                true.append(b)
    n = len(graph["demos"])
    print(f"{n} demonstrations, {len(graph['nodes'])} skills "
          f"({len(set(true))} true primitives), {segments / n:.1f} segments per demonstration, "
          f"ARI over {len(true)} time samples: {adjusted_rand_index(learned, true):.3f}")
    if "--table" in sys.argv[3:]:
        # Seconds of each true primitive (rows) spent in each learned skill (columns).
        skills = sorted(set(learned))
        pairs = Counter(zip(true, learned))
        print("primitive".ljust(12) + "".join(f"{s:>8}" for s in skills))
        for name in dict.fromkeys(true):
            print(name.ljust(12) + "".join(f"{pairs[(name, s)] / 100:8.1f}" for s in skills))
    if "--lags" in sys.argv[3:]:
        print("primitive   nearest boundary - start (s): median [min, max]")
        for name, values in lags.items():
            values = sorted(values)
            print(f"{name.ljust(12)}{statistics.median(values):+.2f} "
                  f"[{values[0]:+.2f}, {values[-1]:+.2f}] over {len(values)}")


if __name__ == "__main__":
    main()
