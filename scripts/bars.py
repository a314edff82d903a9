#!/usr/bin/env python3
"""Which of the monitor's bars each evaluation misses, per task, and the totals.

    python3 scripts/bars.py evals/*.json        (files named SEED-TASK.json, as
                                                  `OUT=evals bash scripts/evaluate_seeds.sh` keeps them)

The bars: every class with at least 5 test executions recognised at >= 0.9, successes
flagged as failures at most 10 % of the time, each held-out failure class found novel in
>= 80 % of its executions. Per task it prints how many seeds meet all three, the mean
overall rate, the held-out failures found novel, the known failures recognised and the
false alarms (mean and worst), then each seed that misses a bar with what it misses, and
the fault kinds held out of training (`novel_kinds`): found novel over all the seeds.
"""
import collections
import json
import os
import sys


def misses(e):
    out = []
    for c in e["classes"]:
        if c["executions"] >= 5 and c["rate"] < 0.9:
            out.append(f"skill {c['skill']} {c['truth']} {c['correct']}/{c['executions']}")
    if e["false_alarm_rate"] > 0.1:
        out.append(f"false alarms {e['false_alarm_rate']:.3f}")
    for n in e["novel"]:
        if n["executions"] > 0 and n["rate"] < 0.8:
            out.append(f"held out {n['held_out']} {n['detected']}/{n['executions']} novel")
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    by_task = collections.defaultdict(list)
    for path in sys.argv[1:]:
        seed, task = os.path.basename(path)[: -len(".json")].rsplit("-", 1)
        by_task[task].append((seed, json.load(open(path))))
    for task, runs in by_task.items():
        novel = sum(n["detected"] for _, e in runs for n in e["novel"])
        held = sum(n["executions"] for _, e in runs for n in e["novel"])
        known = [c for _, e in runs for c in e["classes"] if c["truth"] != "success"]
        right = sum(c["correct"] for c in known)
        total = sum(c["executions"] for c in known)
        alarms = [e["false_alarm_rate"] for _, e in runs]
        met = sum(not misses(e) for _, e in runs)
        overall = sum(e["overall_rate"] for _, e in runs) / len(runs)
        print(f"{task}: bars met at {met} of {len(runs)} seeds, mean overall {overall:.3f}, "
              f"held-out found novel {novel}/{held}, known failures {right}/{total}, "
              f"false alarms {sum(alarms) / len(alarms):.4f} (worst {max(alarms):.3f})")
        for seed, e in runs:
            if misses(e):
                print(f"   {seed}: " + "; ".join(misses(e)))
        kinds = collections.defaultdict(lambda: [0, 0])
        for _, e in runs:
            for n in e.get("novel_kinds", []):
                kinds[n["held_out"]][0] += n["detected"]
                kinds[n["held_out"]][1] += n["executions"]
        if kinds:
            print("   fault kinds held out, found novel: "
                  + ", ".join(f"{k} {d}/{x}" for k, (d, x) in kinds.items()))


if __name__ == "__main__":
    main()
