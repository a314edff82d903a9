#!/usr/bin/env python3
"""Prints the scores of `manigraph evaluate` outputs (EVAL.json files) as a table:
per class the rate, then false alarms, novelty per held-out class and per held-out fault
kind, and the injected faults.

    python3 scripts/eval_summary.py EVAL.json [EVAL.json ...]
"""
import json
import sys

for path in sys.argv[1:]:
    e = json.load(open(path))
    print(f"{e['task']}: {e['skills']} skills, {e['modes']} modes, overall {e['overall_rate']:.3f}, "
          f"false alarms {e['false_alarm_rate']:.3f}")
    for c in e["classes"]:
        mark = "" if c["executions"] < 5 or c["rate"] >= 0.9 else "  < 0.9"
        flagged = "" if c["truth"] == "success" else f" (called a failure: {c['flagged']})"
        print(f"  skill {c['skill']}: {c['truth']}: {c['correct']}/{c['executions']}{flagged}{mark}")
    failed = [c for c in e["classes"] if c["truth"] != "success"]
    if failed:
        print(f"  failed skills called a failure (known or novel): "
              f"{sum(c['flagged'] for c in failed)}/{sum(c['executions'] for c in failed)}")
    for n in e["novel"]:
        others = ", ".join(f"{k} {v}" for k, v in n.get("labels", {}).items() if k != "novel")
        drawn = f", {n['drawn']} drawn for this test" if n.get("drawn") else ""
        print(f"  held out '{n['held_out']}': novel {n['detected']}/{n['executions']}{drawn}"
              + (f" (otherwise called: {others})" if others else ""))
    for n in e.get("novel_kinds", []):
        others = ", ".join(f"{k} {v}" for k, v in n["labels"].items() if k != "novel")
        print(f"  fault kind '{n['held_out']}' held out: novel {n['detected']}/{n['executions']}"
              + (f" (otherwise called: {others})" if others else ""))
    for f in e["faults"]:
        print(f"  fault {f['kind']}: steps {f['steps']}, harmful training {f['training']}, "
              f"test {f['test']}, drawn for the novelty test {f.get('novelty', 0)}, unobserved {f['unobserved']}, outcomes {f['outcomes']}")
