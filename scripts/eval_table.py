#!/usr/bin/env python3
"""Prints README table rows (one per EVAL.json of `manigraph evaluate`, in the order given): task, seed, skills
(the paper's count), overall rate, classes with >= 5 executions below 0.9, successes flagged
as failures, failed skills caught, held-out failure classes found novel.

    python3 scripts/eval_table.py DIR/SEED-TASK.json ...   (the seed is read from the name)
"""
import json
import re
import sys
from pathlib import Path

PAPER = {"grasp": 5, "unscrew": 3, "peg": 8}


def short(task, truth):
    """A failure class's name as the README's tables write it."""
    contact, _, state = truth.partition("; ")
    if task == "unscrew":
        return "off the screw" if contact == "none" else state
    if task == "peg":
        where = state.replace("over ", "").split(", ")
        place = "the surface" if where[0] == "surface" else where[0]
        wall = " at a wall" if "against a wall" in where else ""
        if contact == "none":
            return f"above {place}, touching nothing{wall}"
        if "above it" in where:
            return f"above {place}{wall}"
        return f"on {place}{wall}"
    return state.removesuffix(", on table")


def row(path):
    e = json.loads(Path(path).read_text())
    task = e["task"]
    seed = re.match(r"(\d+)", Path(path).name).group(1)
    low = [f"skill {c['skill']} {short(task, c['truth']) if c['truth'] != 'success' else 'success'} "
           f"{c['correct']}/{c['executions']}"
           for c in e["classes"] if c["executions"] >= 5 and c["rate"] < 0.9]
    failed = [c for c in e["classes"] if c["truth"] != "success"]
    caught = f"{sum(c['flagged'] for c in failed)}/{sum(c['executions'] for c in failed)}"
    novel = e["novel"]
    if task == "peg":
        misses = [f"{short(task, n['held_out'])} {n['detected']}/{n['executions']}"
                  for n in novel if n["executions"] and n["rate"] < 0.8]
        held = (f"{len(novel)} classes: {sum(n['detected'] for n in novel)}/"
                f"{sum(n['executions'] for n in novel)}" + (f" ({', '.join(misses)})" if misses else ""))
    elif task == "unscrew":
        held = ", ".join(f"{short(task, n['held_out'])} {n['detected']}/{n['executions']}" for n in novel)
    else:
        held = ", ".join(f"{n['detected']}/{n['executions']}" for n in novel)
    return (f"| {task} | {seed} | {e['skills']} ({PAPER.get(task, '?')}) | {e['overall_rate']:.3f} | "
            f"{'; '.join(low) or '—'} | {e['false_alarm_rate']:.3f} | {caught} | {held} |")


def main():
    for path in sys.argv[1:]:
        print(row(path))


if __name__ == "__main__":
    main()
