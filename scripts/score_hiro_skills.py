#!/usr/bin/env python3
"""Score `manigraph learn` on HIRO snap-assembly successes against the controller's labels.

    cargo build --release
    python3 scripts/score_hiro_skills.py ../shared/data/hiro_snap/success [--shift SECONDS]

Reads R_State.dat of each trial (its first line, 0.0, excluded) only here, for scoring. With
one-to-one matching (each label matched to the nearest unused segment boundary), counts the
labelled phase boundaries that lie within 0.5 s of a segment boundary; reports segments per
trial, each trial's skill sequence, and whether the skill graph is one chain.
--shift S copies the trials with S seconds added to every timestamp (all three files) and
scores the copy, to check nothing depends on absolute times.
"""
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile


def shifted_copy(src, dst, shift):
    for trial in sorted(p for p in src.iterdir() if (p / "R_Torques.dat").exists()):
        out = dst / trial.name
        out.mkdir(parents=True)
        for f in trial.iterdir():
            lines = []
            for line in f.read_text().splitlines():
                fields = line.split()
                if fields:
                    fields[0] = repr(float(fields[0]) + shift)
                    lines.append("\t".join(fields))
            (out / f.name).write_text("\n".join(lines) + "\n")


def main():
    args = sys.argv[1:]
    shift = 0.0
    if "--shift" in args:
        i = args.index("--shift")
        shift = float(args[i + 1])
        del args[i : i + 2]
    # Everything after `--` goes to `manigraph learn` (e.g. `-- --noise robust`).
    extra = []
    if "--" in args:
        i = args.index("--")
        extra = args[i + 1 :]
        del args[i:]
    root = pathlib.Path(args[0] if args else "../shared/data/hiro_snap/success")
    binary = pathlib.Path(__file__).resolve().parent.parent / "target" / "release" / "manigraph"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        data = root
        if shift:
            data = tmp / "shifted"
            shifted_copy(root, data, shift)
        subprocess.run(
            [str(binary), "learn", str(data), "--out", str(tmp / "model"), *extra], check=True
        )
        graph = json.loads((tmp / "model" / "skill_graph.json").read_text())
        labels = {}
        for d in graph["demos"]:
            text = (data / d["id"] / "R_State.dat").read_text().split()
            labels[d["id"]] = [float(x) for x in text][1:]
    hit = total = 0
    n_segments = []
    for d in graph["demos"]:
        bounds = [s["start"] for s in d["segments"][1:]]
        n_segments.append(len(d["segments"]))
        unused = list(bounds)
        for t in labels[d["id"]]:
            total += 1
            close = sorted((abs(b - t), b) for b in unused if abs(b - t) <= 0.5)
            if close:
                hit += 1
                unused.remove(close[0][1])
        print(d["id"], [s["skill"] for s in d["segments"]], [round(b, 2) for b in bounds], "labels", labels[d["id"]])
    out_degree = {}
    for e in graph["edges"]:
        out_degree[e["from"]] = out_degree.get(e["from"], 0) + 1
    chain = all(v == 1 for v in out_degree.values()) and len(graph["start"]) == 1
    print(f"skills: {len(graph['nodes'])}; the graph is a single chain: {chain}")
    print(f"labelled boundaries within 0.5 s of a segment boundary (one-to-one): {hit}/{total} = {hit / max(total, 1):.1%}")
    print(f"segments per trial: {sum(n_segments) / len(n_segments):.2f}")


if __name__ == "__main__":
    main()
