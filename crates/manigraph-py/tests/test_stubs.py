"""The type stubs (`crates/manigraph-py/manigraph.pyi`, which maturin installs beside the
compiled module with `py.typed`) against the module itself, and what a type checker makes
of code that uses them."""
import subprocess
import sys
import textwrap


def mypy(*args, cwd):
    """`python -m ARGS` run in `cwd`, where mypy keeps its cache."""
    return subprocess.run(
        [sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd
    )


def test_the_stubs_match_the_compiled_module(tmp_path):
    # Names, parameters, their defaults and kinds, classes that cannot be subclassed.
    allow = tmp_path / "allowlist.txt"
    # The compiled submodule, which the package's __init__ re-exports whole.
    allow.write_text("manigraph.manigraph\n")
    r = mypy("mypy.stubtest", "manigraph", "--allowlist", str(allow), cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_type_checker_accepts_the_readme_calls_and_names_a_wrong_one(tmp_path):
    good = tmp_path / "good.py"
    good.write_text(textwrap.dedent("""\
        import numpy as np
        import manigraph

        cuts = manigraph.segment(np.zeros((10, 2)), hazard="1.5s", model="diag")
        first: int = int(cuts[0]) if len(cuts) else 0
        graph = manigraph.ManipulationGraph.load("model/manipulation_graph.json")
        verdict = graph.monitor(3, np.zeros(18), stop=[0.0, 0.0, 1.0])
        label: str = verdict["verdict"]
        score = verdict["novelty_score"]
        for s in manigraph.recorded_skills("ex.mcap"):
            if s["signature"] is not None:
                graph.monitor(s["skill"], s["signature"], stop=s["stop"])
        skills = manigraph.SkillGraph.load("model/skill_graph.json")
        path: list[int] = skills.sample_traversal(seed=1)
        goal = skills.goals()[0]["position"]
        episode = manigraph.read_recording(
            "dataset", episode=1, column_kinds={"observation.state": "pose"})
        rows = episode["observation/state"]["values"].shape[0]
        """))
    r = mypy("mypy", "--strict", str(good), cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    bad = tmp_path / "bad.py"
    bad.write_text(textwrap.dedent("""\
        import manigraph

        graph = manigraph.ManipulationGraph.load("m.json")
        graph.monitor("3", [0.0])
        manigraph.segment([0.0], model="full")
        manigraph.read_recording("dataset", column_kinds={"observation.state": "joints"})
        """))
    r = mypy("mypy", str(bad), cwd=tmp_path)
    assert r.returncode == 1
    assert 'bad.py:4: error: Argument 1 to "monitor"' in r.stdout, r.stdout
    assert 'bad.py:5: error: Argument "model" to "segment"' in r.stdout, r.stdout
    assert 'bad.py:6: error: Dict entry 0 has incompatible type' in r.stdout, r.stdout
