//! The command-line contract, run through the built binary.

use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn manigraph(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_manigraph"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// A fresh folder, removed with everything in it when the test ends.
fn scratch(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("manigraph-cli-{name}-"))
        .tempdir()
        .expect("temp dir")
}

fn changepoints(json: &str) -> (serde_json::Value, Vec<usize>) {
    let v: serde_json::Value = serde_json::from_str(json.trim()).expect("one JSON object");
    let cps = v["changepoints"]
        .as_array()
        .expect("changepoints")
        .iter()
        .map(|x| x.as_u64().expect("index") as usize)
        .collect();
    (v, cps)
}

#[test]
fn segment_finds_mean_shifts_in_a_32_channel_csv() {
    let (n, d) = (1000, 32);
    let mut rng = StdRng::seed_from_u64(2026);
    let noise = Normal::new(0.0, 1.0).expect("valid");
    let mut text = (0..d)
        .map(|j| format!("ch{j}"))
        .collect::<Vec<_>>()
        .join(",")
        + "\n";
    for t in 0..n {
        let level = if (t / 200) % 2 == 1 { 3.0 } else { 0.0 };
        let row: Vec<String> = (0..d)
            .map(|j| {
                format!(
                    "{:.6}",
                    noise.sample(&mut rng) + if j < d / 2 { level } else { 0.0 }
                )
            })
            .collect();
        text += &(row.join(",") + "\n");
    }
    let dir = scratch("shifts");
    let path = dir.path().join("shifts.csv");
    std::fs::write(&path, text).expect("write");
    let (ok, stdout, stderr) = manigraph(&["segment", path.to_str().expect("utf-8")]);
    assert!(ok, "{stderr}");
    let (v, cps) = changepoints(&stdout);
    assert_eq!(v["n_obs"], 1000);
    assert!(v.get("times").is_none(), "no time column, no times");
    assert_eq!(cps.len(), 4, "{cps:?}");
    for (c, truth) in cps.iter().zip([200, 400, 600, 800]) {
        assert!(c.abs_diff(truth) <= 2, "{cps:?}");
    }
}

#[test]
fn segment_reads_a_hiro_trial_and_reports_times() {
    let trial = fixtures().join("hiro_snap/success/S-02");
    let dir = scratch("hiro");
    let out = dir.path().join("seg.json");
    let (ok, stdout, stderr) = manigraph(&[
        "segment",
        trial.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.is_empty());
    let (v, cps) = changepoints(&std::fs::read_to_string(&out).expect("written"));
    assert_eq!(v["n_obs"], 6659);
    let times = v["times"].as_array().expect("times");
    assert_eq!(times.len(), cps.len());
    assert!(!cps.is_empty() && cps.iter().all(|&c| c > 0 && c < 6659));
    // 200 Hz from t = 0: index i is at i / 200 s.
    for (c, t) in cps.iter().zip(times) {
        assert!((t.as_f64().expect("seconds") - *c as f64 / 200.0).abs() < 1e-9);
    }
}

#[test]
fn segment_online_and_offline_agree_on_a_clear_change() {
    let dir = scratch("online");
    let path = dir.path().join("step.csv");
    let mut text = String::from("t,a\n");
    for i in 0..300 {
        let v = if i < 150 { 0.0 } else { 5.0 } + 0.1 * ((i * 7919) % 13) as f64 / 13.0;
        text += &format!("{},{v}\n", i as f64 * 0.01);
    }
    std::fs::write(&path, text).expect("write");
    let p = path.to_str().expect("utf-8");
    let (_, offline, _) = manigraph(&["segment", p, "--hazard", "100"]);
    let (ok, online, stderr) = manigraph(&["segment", p, "--hazard", "1s", "--online"]);
    assert!(ok, "{stderr}");
    let (v, cps) = changepoints(&online);
    assert_eq!(cps, vec![150]);
    assert!((v["times"][0].as_f64().expect("time") - 1.5).abs() < 1e-9);
    assert_eq!(changepoints(&offline).1, vec![150]);
}

#[test]
fn bad_input_is_a_clear_error_naming_the_place() {
    let dir = scratch("bad");
    let path = dir.path().join("bad.csv");
    std::fs::write(&path, "t,a\n0,1\n1,oops\n").expect("write");
    let (ok, _, stderr) = manigraph(&["segment", path.to_str().expect("utf-8")]);
    assert!(!ok);
    assert!(
        stderr.contains("bad.csv") && stderr.contains("line 3") && stderr.contains("column 2 (a)"),
        "{stderr}"
    );
    let (ok, _, stderr) = manigraph(&[
        "segment",
        dir.path().join("missing.csv").to_str().expect("utf-8"),
    ]);
    assert!(!ok && stderr.contains("missing.csv"), "{stderr}");
    let (ok, _, stderr) =
        manigraph(&["segment", path.to_str().expect("utf-8"), "--hazard", "soon"]);
    assert!(!ok && stderr.contains("--hazard"), "{stderr}");
    let tcpd = fixtures().join("tcpd/bank/bank.json");
    let (ok, _, stderr) = manigraph(&["segment", tcpd.to_str().expect("utf-8"), "--hazard", "2s"]);
    assert!(!ok && stderr.contains("time base"), "{stderr}");
    // A failed --out leaves nothing behind.
    let out = dir.path().join("no-such-dir").join("out.json");
    let (ok, _, _) = manigraph(&[
        "segment",
        tcpd.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(!ok && !out.exists());
}

#[test]
fn score_tcpd_meets_the_quality_bar_on_the_fixtures() {
    let (ok, stdout, stderr) = manigraph(&[
        "score-tcpd",
        fixtures().join("tcpd").to_str().expect("utf-8"),
    ]);
    assert!(ok, "{stderr}");
    let summary = stdout
        .lines()
        .find(|l| l.starts_with("mean over 14 univariate"))
        .expect("summary line");
    let numbers: Vec<f64> = summary
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    let (f1, cover) = (numbers[numbers.len() - 2], numbers[numbers.len() - 1]);
    assert!(f1 >= 0.70 && cover >= 0.65, "{summary}");
    assert_eq!(
        stdout
            .lines()
            .filter(|l| l.starts_with("quality_control"))
            .count(),
        2,
        "listed but not counted"
    );
}

#[test]
fn learn_writes_the_skill_graph_files() {
    let dir = scratch("learn");
    let out = dir.path().join("model");
    let dir = fixtures().join("hiro_snap/success");
    let (ok, stdout, stderr) = manigraph(&[
        "learn",
        dir.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("1 demonstrations"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("skill_graph.json")).expect("json written"),
    )
    .expect("valid");
    assert_eq!(json["schema_version"], 2);
    assert_eq!(json["demos"][0]["id"], "S-02");
    let segments = json["demos"][0]["segments"].as_array().expect("segments");
    assert!(segments.len() >= 2);
    assert_eq!(segments[0]["start"], 0.0);
    assert!(
        std::fs::read_to_string(out.join("skill_graph.dot"))
            .expect("dot written")
            .starts_with("digraph")
    );
    // Failure trials without a pose log cannot give goal poses: a clear error.
    let (ok, _, stderr) = manigraph(&[
        "learn",
        fixtures()
            .join("hiro_snap/failure")
            .to_str()
            .expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        !ok && stderr.contains("R_CartPos.dat") && stderr.contains("E-02"),
        "{stderr}"
    );
}

#[test]
fn simulate_writes_demos_and_failures_with_their_truth_and_repeats_byte_for_byte() {
    let run = |name: &str| {
        let out = scratch(name);
        let (ok, stdout, stderr) = manigraph(&[
            "simulate",
            "--task",
            "grasp",
            "--demos",
            "2",
            "--failures",
            "1",
            "--seed",
            "9",
            "--out",
            out.path().to_str().expect("utf-8 path"),
        ]);
        assert!(ok, "{stderr}");
        assert_eq!(stdout.lines().count(), 3, "{stdout}");
        out
    };
    let (a, b) = (run("simulate_a"), run("simulate_b"));
    for file in [
        "demos/grasp-demo-000.mcap",
        "demos/grasp-demo-001.mcap",
        "demos/grasp-demo-000.truth.json",
        "failures/grasp-failure-000.mcap",
        "failures/grasp-failure-000.truth.json",
    ] {
        let x = std::fs::read(a.path().join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let y = std::fs::read(b.path().join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(x == y, "{file} differs between two runs with the same seed");
    }
    let truth: serde_json::Value = serde_json::from_slice(
        &std::fs::read(a.path().join("failures/grasp-failure-000.truth.json")).expect("truth"),
    )
    .expect("json");
    assert_ne!(truth["outcome"], "success");
}

#[test]
fn simulate_rejects_a_bad_scene_naming_the_line() {
    let dir = scratch("simulate_bad_scene");
    let scene = dir.path().join("scene.json");
    std::fs::write(&scene, "{\n  \"name\": \"x\",\n  \"tool\": 5\n}\n").expect("write");
    let (ok, _, stderr) = manigraph(&[
        "simulate",
        "--task",
        scene.to_str().expect("utf-8 path"),
        "--demos",
        "1",
        "--seed",
        "1",
        "--out",
        dir.path().join("out").to_str().expect("utf-8 path"),
    ]);
    assert!(!ok);
    assert!(stderr.contains("scene.json, line 3"), "{stderr}");
}

#[test]
fn learn_reads_simulated_mcap_and_csv_recordings_and_ignores_the_truth() {
    for format in ["mcap", "csv"] {
        let scratch_dir = scratch(&format!("learn_sim_{format}"));
        let dir = scratch_dir.path();
        let (ok, _, stderr) = manigraph(&[
            "simulate",
            "--task",
            "unscrew",
            "--demos",
            "3",
            "--seed",
            "4",
            "--format",
            format,
            "--out",
            dir.to_str().expect("utf-8"),
        ]);
        assert!(ok, "{stderr}");
        let out = dir.join("model");
        let (ok, stdout, stderr) = manigraph(&[
            "learn",
            dir.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        assert!(ok, "{format}: {stderr}");
        assert!(stdout.contains("3 demonstrations"), "{format}: {stdout}");
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("skill_graph.json")).expect("json written"),
        )
        .expect("valid");
        let ids: Vec<&str> = json["demos"]
            .as_array()
            .expect("demos")
            .iter()
            .filter_map(|d| d["id"].as_str())
            .collect();
        assert_eq!(
            ids,
            ["unscrew-demo-000", "unscrew-demo-001", "unscrew-demo-002"],
            "{format}"
        );
    }
}

#[test]
fn evaluate_and_learn_name_what_is_wrong_and_write_nothing() {
    let dir = scratch("bad-evaluate");
    let out = dir.path().join("eval.json");
    let (ok, _, stderr) = manigraph(&[
        "evaluate",
        "--task",
        "no-such-task",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        !ok && stderr.contains("--task") && stderr.contains("no-such-task"),
        "{stderr}"
    );
    assert!(!out.exists());
    let (ok, _, stderr) = manigraph(&[
        "evaluate",
        "--task",
        "grasp",
        "--demos",
        "0",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(!ok && stderr.contains("--demos"), "{stderr}");
    assert!(!out.exists());
    let scratch_dir = scratch("bad-min-segment");
    let model = scratch_dir.path();
    let (ok, _, stderr) = manigraph(&[
        "learn",
        fixtures()
            .join("hiro_snap/success")
            .to_str()
            .expect("utf-8"),
        "--out",
        model.to_str().expect("utf-8"),
        "--min-segment=-1",
    ]);
    assert!(!ok && stderr.contains("min_segment"), "{stderr}");
    assert!(!model.join("skill_graph.json").exists());
}

#[test]
fn explore_learns_the_manipulation_graph_from_a_saved_skill_graph() {
    let scratch_dir = scratch("explore");
    let dir = scratch_dir.path();
    let path = |p: &Path| p.to_str().expect("utf-8").to_owned();
    let (sim, model) = (dir.join("sim"), dir.join("model"));
    let (ok, _, stderr) = manigraph(&[
        "simulate",
        "--task",
        "grasp",
        "--demos",
        "15",
        "--seed",
        "11",
        "--out",
        &path(&sim),
    ]);
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = manigraph(&["learn", &path(&sim), "--out", &path(&model)]);
    assert!(ok, "{stderr}");
    let explore = |model: &Path, demos: bool| {
        let mut args = vec![
            "explore".to_owned(),
            "--task".into(),
            "grasp".into(),
            "--model".into(),
            path(model),
            "--seed".into(),
            "3".into(),
            "--traversals".into(),
            "4".into(),
            "--failures".into(),
            "2".into(),
        ];
        if demos {
            args.extend(["--demos".into(), path(&sim)]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, stdout, stderr) = manigraph(&args);
        assert!(ok, "{stderr}");
        assert!(stdout.contains("contact modes"), "{stdout}");
        let read = |name: &str| std::fs::read_to_string(model.join(name)).expect(name);
        (
            read("manipulation_graph.json"),
            serde_json::from_str::<serde_json::Value>(&read("exploration.json")).expect("json"),
            stderr,
        )
    };
    let (graph_text, exploration, _) = explore(&model, true);
    let graph: serde_json::Value = serde_json::from_str(&graph_text).expect("json");
    let skills: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(model.join("skill_graph.json")).expect("skill graph"),
    )
    .expect("json");
    let n_skills = skills["nodes"].as_array().expect("nodes").len();
    let states = graph["states"].as_array().expect("states");
    assert!(
        states
            .iter()
            .all(|s| (s["skill"].as_u64().expect("skill") as usize) < n_skills)
    );
    let kinds: Vec<&str> = states.iter().filter_map(|s| s["kind"].as_str()).collect();
    assert!(
        kinds.contains(&"success") && kinds.iter().any(|k| *k != "success"),
        "{kinds:?}"
    );
    let mut out_of: BTreeMap<u64, f64> = BTreeMap::new();
    for e in graph["edges"].as_array().expect("edges") {
        *out_of.entry(e["from"].as_u64().expect("from")).or_default() +=
            e["probability"].as_f64().expect("probability");
    }
    assert!(!out_of.is_empty());
    assert!(
        out_of.values().all(|p| (p - 1.0).abs() < 1e-9),
        "{out_of:?}"
    );
    assert!(model.join("manipulation_graph.dot").is_file());
    // With the demonstrations' truth, the kind that skips a teacher step is placed and
    // does harm; without it, it is left out, and said so.
    let faults = |e: &serde_json::Value, kind: &str| {
        e["faults"]
            .as_array()
            .expect("faults")
            .iter()
            .find(|f| f["kind"] == kind)
            .map(|f| f["training"].as_u64().expect("training"))
    };
    assert_eq!(exploration["unplaced"].as_array().map(Vec::len), Some(0));
    assert!(
        faults(&exploration, "missed_grasp") > Some(0),
        "{exploration}"
    );
    let bare = dir.join("bare");
    std::fs::create_dir_all(&bare).expect("dir");
    std::fs::copy(
        model.join("skill_graph.json"),
        bare.join("skill_graph.json"),
    )
    .expect("copy");
    let (_, without, stderr) = explore(&bare, false);
    assert_eq!(without["unplaced"], serde_json::json!(["missed_grasp"]));
    assert_eq!(faults(&without, "missed_grasp"), Some(0));
    assert!(
        stderr.contains("missed_grasp") && stderr.contains("--demos"),
        "{stderr}"
    );
    // The same seed, the same graph.
    let (again, _, _) = explore(&model, true);
    assert_eq!(again, graph_text);
    // Another process monitors executions with the saved graphs.
    let monitor = |extra: &[&str]| {
        let mut args = vec!["monitor", "--task", "grasp", "--model"];
        let model = path(&model);
        args.push(&model);
        args.extend(extra);
        manigraph(&args)
    };
    let verdicts: Vec<&str> = kinds.iter().copied().chain(["novel"]).collect();
    let report =
        |stdout: &str| -> serde_json::Value { serde_json::from_str(stdout).expect("json") };
    let (ok, stdout, stderr) = monitor(&["--seed", "5"]);
    assert!(ok, "{stderr}");
    let clean = report(&stdout);
    assert_eq!(clean["task_success"], true, "{clean}");
    let skills = clean["skills"].as_array().expect("skills");
    assert!(!skills.is_empty());
    for s in skills {
        let verdict = s["verdict"].as_str().expect("verdict");
        assert!(verdicts.contains(&verdict), "{verdict}");
        // The truth as training labelled it: a success, or the contact state it ended in.
        let state = s["contact_state"].as_str().expect("contact state");
        let truth = s["truth"].as_str().expect("truth from exploration.json");
        assert!(truth == "success" || truth == state, "{s}");
        // Where the arm stopped, and what a novel verdict went by.
        assert_eq!(s["stop_mm"].as_array().map(Vec::len), Some(3), "{s}");
        let by = s["novel_by"].as_str();
        assert_eq!(by.is_some(), verdict == "novel", "{s}");
        assert!(by.is_none_or(|b| b == "touch" || b == "stop"), "{s}");
    }
    let sim_dir = path(&sim);
    let as_mcap = path(&dir.join("missed.mcap"));
    let as_csv = path(&dir.join("missed"));
    // The same execution, recorded as MCAP and as CSV, then monitored from each recording
    // below: the verdicts it had live.
    let record = |out: &str| {
        let (ok, stdout, stderr) = monitor(&[
            "--seed",
            "5",
            "--fault",
            "missed_grasp",
            "--demos",
            &sim_dir,
            "--record",
            out,
        ]);
        assert!(ok, "{stderr}");
        report(&stdout)
    };
    let missed = record(&as_mcap);
    assert_eq!(record(&as_csv), missed);
    for file in [&as_mcap, &as_csv] {
        let model = path(&model);
        let (ok, stdout, stderr) =
            manigraph(&["monitor", "--model", &model, "--recording", file.as_str()]);
        assert!(ok, "{file}: {stderr}");
        let again = report(&stdout);
        let (live, later) = (missed["skills"].as_array(), again["skills"].as_array());
        let (live, later) = (live.expect("skills"), later.expect("skills"));
        assert_eq!(live.len(), later.len(), "{file}: {stdout}");
        for (a, b) in live.iter().zip(later) {
            for key in ["skill", "verdict", "mode", "novel_by"] {
                assert_eq!(a[key], b[key], "{file}: {key}: {a} against {b}");
            }
            let close =
                |x: &serde_json::Value, y: &serde_json::Value| match (x.as_f64(), y.as_f64()) {
                    (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                    _ => x == y,
                };
            assert!(
                close(&a["novelty_score"], &b["novelty_score"]),
                "{file}: {a} against {b}"
            );
            for k in 0..3 {
                assert!(
                    close(&a["stop_mm"][k], &b["stop_mm"][k]),
                    "{file}: {a} against {b}"
                );
            }
        }
    }
    // A recording that says nothing of its skills: a demonstration.
    let demo = std::fs::read_dir(sim.join("demos"))
        .expect("demos")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .expect("an MCAP demonstration");
    let (ok, _, stderr) = manigraph(&[
        "monitor",
        "--model",
        &path(&model),
        "--recording",
        &path(&demo),
    ]);
    assert!(!ok && stderr.contains("manigraph/skills"), "{stderr}");
    // The recording is read with the choices of any recording: a topic to read by its
    // definition must be in it; and they are for a recording, not a simulated execution.
    let (ok, _, stderr) = manigraph(&[
        "monitor",
        "--model",
        &path(&model),
        "--recording",
        &as_mcap,
        "--ros-topic",
        "gripper/force",
    ]);
    assert!(
        !ok && stderr.contains("topic /gripper/force, chosen to be read, is not in the recording"),
        "{stderr}"
    );
    let (ok, _, stderr) = monitor(&["--tf-tool", "tool"]);
    assert!(
        !ok && stderr.contains("choose what to read of a --recording"),
        "{stderr}"
    );
    assert_eq!(missed["task_success"], false, "{stdout}");
    let failed: Vec<&serde_json::Value> = missed["skills"]
        .as_array()
        .expect("skills")
        .iter()
        .filter(|s| s["truth"] != "success")
        .collect();
    assert!(!failed.is_empty(), "{stdout}");
    assert!(
        failed.iter().all(|s| s["truth"] == s["contact_state"]),
        "{stdout}"
    );
    let (ok, _, stderr) = monitor(&["--fault", "missed_grasp"]);
    assert!(!ok && stderr.contains("--demos"), "{stderr}");
    let (ok, _, stderr) = monitor(&["--fault", "no_such_kind"]);
    assert!(!ok && stderr.contains("pose_error"), "{stderr}");
}

#[test]
fn explore_names_a_skill_graph_it_cannot_read_and_writes_nothing() {
    let dir = scratch("explore-bad");
    let model = dir.path();
    let graph = model.join("skill_graph.json");
    let run = || {
        manigraph(&[
            "explore",
            "--task",
            "grasp",
            "--model",
            model.to_str().expect("utf-8"),
        ])
    };
    let (ok, _, stderr) = run();
    assert!(
        !ok && stderr.contains("skill_graph.json") && stderr.contains("manigraph learn"),
        "{stderr}"
    );
    std::fs::write(&graph, r#"{"schema_version": 1, "nodes": []}"#).expect("write");
    let (ok, _, stderr) = run();
    assert!(
        !ok && stderr.contains("skill_graph.json") && stderr.contains("schema_version 1"),
        "{stderr}"
    );
    std::fs::write(
        &graph,
        "{\"schema_version\": 2,\n \"goal_frame\": \"world\", \"nodes\": 3}",
    )
    .expect("write");
    let (ok, _, stderr) = run();
    assert!(!ok && stderr.contains("line 2"), "{stderr}");
    assert!(!model.join("manipulation_graph.json").exists());
    assert!(!model.join("exploration.json").exists());
}

#[test]
fn lerobot_datasets_segment_by_episode_and_learn_from_every_episode() {
    let v2 = fixtures().join("lerobot/v2.1");
    let v3 = fixtures().join("lerobot/v3.0");
    let (v2, v3) = (v2.to_str().expect("utf-8"), v3.to_str().expect("utf-8"));
    let kinds = [
        "--column-kind",
        "observation.state=pose",
        "--column-kind",
        "observation.force_torque=wrench",
    ];
    // One file of two episodes: an episode must be chosen.
    let (ok, _, stderr) = manigraph(&["segment", v3]);
    assert!(!ok && stderr.contains("2 episodes"), "{stderr}");
    let (ok, stdout, stderr) =
        manigraph(&[&["segment", v3, "--episode", "1"], &kinds[..]].concat());
    assert!(ok, "{stderr}");
    let (v, cps) = changepoints(&stdout);
    assert_eq!(v["n_obs"], 2001, "E-06's rows");
    assert!(!cps.is_empty());
    let (ok, _, stderr) = manigraph(&[
        "segment",
        v3,
        "--episode",
        "1",
        "--column-kind",
        "observation.state=force",
    ]);
    assert!(
        !ok && stderr.contains("unknown kind \"force\"") && stderr.contains("object_pose"),
        "{stderr}"
    );
    // --episode is for LeRobot datasets alone.
    let trial = fixtures().join("hiro_snap/success/S-02");
    let (ok, _, stderr) = manigraph(&["segment", trial.to_str().expect("utf-8"), "--episode", "0"]);
    assert!(!ok && stderr.contains("--episode"), "{stderr}");

    let dir = scratch("lerobot");
    let out = dir.path().join("model");
    let out = out.to_str().expect("utf-8");
    let (ok, stdout, stderr) = manigraph(&["learn", v2, "--out", out]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("2 demonstrations"), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(out).join("skill_graph.json")).expect("written"),
    )
    .expect("valid");
    let ids: Vec<&str> = json["demos"]
        .as_array()
        .expect("demos")
        .iter()
        .map(|d| d["id"].as_str().expect("id"))
        .collect();
    assert_eq!(ids, ["episode_000000", "episode_000001"]);
    // Both episodes are of task 0.
    let (ok, stdout, stderr) = manigraph(&["learn", v2, "--out", out, "--task-index", "0"]);
    assert!(ok && stdout.contains("2 demonstrations"), "{stderr}");
    let (ok, _, stderr) = manigraph(&["learn", v2, "--out", out, "--task-index", "3"]);
    assert!(
        !ok && stderr.contains("no demonstrations found"),
        "{stderr}"
    );
    // A folder of the dataset's episode files, and one of HIRO trials.
    let files = fixtures().join("lerobot/v2.1/data/chunk-000");
    let files = files.to_str().expect("utf-8");
    let (ok, stdout, stderr) = manigraph(&["learn", files, "--out", out, "--task-index", "0"]);
    assert!(ok && stdout.contains("2 demonstrations"), "{stderr}");
    let (ok, _, stderr) = manigraph(&["learn", files, "--out", out, "--task-index", "3"]);
    assert!(
        !ok && stderr.contains("no demonstrations found"),
        "{stderr}"
    );
    let hiro = fixtures().join("hiro_snap/success");
    let (ok, _, stderr) = manigraph(&[
        "learn",
        hiro.to_str().expect("utf-8"),
        "--out",
        out,
        "--task-index",
        "0",
    ]);
    assert!(
        !ok && stderr.contains("are for LeRobot datasets"),
        "{stderr}"
    );
    // The v3.0 dataset's pose is `observation.state`: without its kind, no goal poses.
    let (ok, _, stderr) = manigraph(&["learn", v3, "--out", out]);
    assert!(
        !ok && stderr.contains("--column-kind COLUMN=pose"),
        "{stderr}"
    );
    let (ok, stdout, stderr) = manigraph(&[&["learn", v3, "--out", out], &kinds[..]].concat());
    assert!(ok && stdout.contains("2 demonstrations"), "{stderr}");
}

/// Copies the files directly in `from` into the new folder `to`.
fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for entry in std::fs::read_dir(from).expect("lists") {
        let path = entry.expect("entry").path();
        std::fs::copy(&path, to.join(path.file_name().expect("name"))).expect("copies");
    }
}

#[test]
fn ros2_bags_segment_and_learn_as_the_same_trials_in_a_lerobot_dataset() {
    let bag = fixtures().join("rosbag2/sqlite3");
    let db3 = bag.join("sqlite3.db3");
    let (bag, db3) = (bag.to_str().expect("utf-8"), db3.to_str().expect("utf-8"));
    let (ok, folder, stderr) = manigraph(&["segment", bag]);
    assert!(ok, "{stderr}");
    let (ok, file, stderr) = manigraph(&["segment", db3, "--format", "rosbag2"]);
    assert!(ok && file == folder, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&folder).expect("json");
    assert_eq!(json["n_obs"], 2001);
    // Not a bag.
    let trial = fixtures().join("hiro_snap/success/S-02");
    let (ok, _, stderr) = manigraph(&[
        "segment",
        trial.to_str().expect("utf-8"),
        "--format",
        "rosbag2",
    ]);
    assert!(
        !ok && stderr.contains("no metadata.yaml and no .db3 files"),
        "{stderr}"
    );
    // The trials S-02 and E-06 as two bag folders, in the order of the LeRobot dataset's
    // episodes: the same skills, to the goals' last digits (both hold the float64 values).
    let dir = scratch("rosbag2");
    let demos = dir.path().join("demos");
    copy_folder(
        &fixtures().join("rosbag2/sqlite3_file_zstd"),
        &demos.join("a_S-02"),
    );
    copy_folder(&fixtures().join("rosbag2/sqlite3"), &demos.join("b_E-06"));
    let learned_with = |input: &Path, out: &str, extra: &[&str]| -> serde_json::Value {
        let out = dir.path().join(out);
        let mut args = vec![
            "learn",
            input.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ];
        args.extend_from_slice(extra);
        let (ok, stdout, stderr) = manigraph(&args);
        assert!(ok && stdout.contains("2 demonstrations"), "{stderr}");
        serde_json::from_str(
            &std::fs::read_to_string(out.join("skill_graph.json")).expect("written"),
        )
        .expect("valid")
    };
    let learned = |input: &Path, out: &str| learned_with(input, out, &[]);
    let from_bags = learned(&demos, "bags");
    let from_lerobot = learned(&fixtures().join("lerobot/v2.1"), "lerobot");
    let ids: Vec<&str> = from_bags["demos"]
        .as_array()
        .expect("demos")
        .iter()
        .map(|d| d["id"].as_str().expect("id"))
        .collect();
    assert_eq!(ids, ["a_S-02", "b_E-06"]);
    // The bag's times are whole nanoseconds: durations agree to 1e-9 s.
    assert_json_close(&from_bags["nodes"], &from_lerobot["nodes"], "nodes");
    assert_json_close(&from_bags["edges"], &from_lerobot["edges"], "edges");
    assert_eq!(from_bags["nodes"].as_array().map(Vec::len), Some(12));
    // Their topics read by the definitions the bags hold instead: the same skills.
    let by_definition = learned_with(
        &demos,
        "by_definition",
        &["--ros-topic", "pose=pose", "--ros-topic", "wrench=wrench"],
    );
    assert_json_close(&by_definition["nodes"], &from_bags["nodes"], "nodes");
    assert_json_close(&by_definition["edges"], &from_bags["edges"], "edges");
    // Which learn does take: the pose topic read as another kind leaves no pose.
    let out = dir.path().join("no_pose");
    let (ok, _, stderr) = manigraph(&[
        "learn",
        demos.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--ros-topic",
        "pose=other",
    ]);
    assert!(!ok && stderr.contains("--ros-topic TOPIC=pose"), "{stderr}");
}

/// `a` and `b` alike, their numbers within 1e-9 (relative to 1 + |b|).
fn assert_json_close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().expect("f64"), y.as_f64().expect("f64"));
            assert!(
                (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
                "{at}: {x} against {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                assert_json_close(x, y, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, x) in x {
                assert_json_close(x, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn a_tf_frame_is_the_tool_pose_of_a_ros_recording() {
    let bag = fixtures().join("rosbag2/tf");
    let bag = bag.to_str().expect("utf-8");
    // The wrench alone, and with the tool's pose from /tf.
    let (ok, alone, stderr) = manigraph(&["segment", bag]);
    assert!(ok, "{stderr}");
    let (ok, with_tool, stderr) = manigraph(&["segment", bag, "--tf-tool", "tool"]);
    assert!(ok && with_tool != alone, "{stderr}");
    let (ok, _, stderr) = manigraph(&["segment", bag, "--tf-tool", "gripper"]);
    assert!(
        !ok && stderr.contains("frame gripper is not in the recording's transforms"),
        "{stderr}"
    );
    let trial = fixtures().join("hiro_snap/success/S-02");
    let (ok, _, stderr) = manigraph(&[
        "segment",
        trial.to_str().expect("utf-8"),
        "--tf-tool",
        "tool",
    ]);
    assert!(
        !ok && stderr.contains(
            "--tf-tool, --tf-object, --tf-base, --urdf, --ros-topic, --stamps and --joint-fields are for ROS recordings"
        ),
        "{stderr}"
    );
    let dir = scratch("tf");
    let svg = dir.path().join("tf.svg");
    let (ok, _, stderr) = manigraph(&[
        "plot",
        bag,
        "--tf-tool",
        "tool",
        "--tf-base",
        "camera",
        "--out",
        svg.to_str().expect("utf-8"),
    ]);
    assert!(ok && svg.is_file(), "{stderr}");
    // learn needs the tool's pose: from /tf when the frame is named.
    let demos = dir.path().join("demos");
    for name in ["a", "b"] {
        copy_folder(&fixtures().join("rosbag2/tf"), &demos.join(name));
    }
    let out = dir.path().join("model");
    let (demos, out) = (demos.to_str().expect("utf-8"), out.to_str().expect("utf-8"));
    let (ok, _, stderr) = manigraph(&["learn", demos, "--out", out]);
    assert!(!ok && stderr.contains("--tf-tool FRAME"), "{stderr}");
    let (ok, stdout, stderr) = manigraph(&["learn", demos, "--out", out, "--tf-tool", "tool"]);
    assert!(ok && stdout.contains("2 demonstrations"), "{stderr}");
}

#[test]
fn inspect_lists_streams_and_transforms_as_a_table_or_json() {
    let bag = fixtures().join("rosbag2/tf");
    let bag = bag.to_str().expect("utf-8");
    let (ok, table, stderr) = manigraph(&["inspect", bag]);
    assert!(ok, "{stderr}");
    assert!(table.contains("streams (1):"), "{table}");
    assert!(
        table.contains("base → link1  moving, 101 stamps, 1.000 s to 3.000 s"),
        "{table}"
    );
    assert!(table.contains("link2 → tool  static"), "{table}");
    let (ok, out, stderr) = manigraph(&["inspect", bag, "--tf-tool", "tool", "--json"]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    let streams = json["streams"].as_array().expect("streams");
    let names: Vec<&str> = streams
        .iter()
        .map(|s| s["name"].as_str().expect("name"))
        .collect();
    assert_eq!(names, ["wrench", "tf/tool"]);
    assert_eq!(streams[1]["kind"], "pose");
    assert_eq!(streams[1]["samples"], 299);
    assert_eq!(
        streams[0]["rate_hz"]
            .as_f64()
            .map(|r| (r - 100.0).abs() < 1e-6),
        Some(true)
    );
    assert_eq!(json["transforms"].as_array().map(Vec::len), Some(4));
    // Any recording: a HIRO trial has streams and nothing else.
    let trial = fixtures().join("hiro_snap/success/S-02");
    let (ok, out, stderr) = manigraph(&["inspect", trial.to_str().expect("utf-8"), "--json"]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(json["streams"].as_array().map(Vec::len), Some(2));
    assert_eq!(json["transforms"].as_array().map(Vec::len), Some(0));
}

#[test]
fn the_biotac_drivers_hand_message_gives_each_biotacs_streams() {
    let bag = fixtures().join("rosbag1/biotac_hand.bag");
    let bag = bag.to_str().expect("utf-8");
    let (ok, out, stderr) = manigraph(&["inspect", bag, "--json"]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    let streams = json["streams"].as_array().expect("streams");
    assert_eq!(streams.len(), 8, "{out}");
    let rate = |name: &str| {
        streams
            .iter()
            .find(|s| s["name"] == name)
            .and_then(|s| s["rate_hz"].as_f64())
            .unwrap_or_else(|| panic!("no stream {name}: {out}"))
    };
    assert!((rate("biotac_pub/bt3/electrodes") - 100.0).abs() < 1e-6);
    assert!((rate("biotac_pub/bt1/vibration") - 2200.0).abs() < 1.0);
    // The segmenter takes them as any recording's streams.
    let (ok, out, stderr) = manigraph(&["segment", bag]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert!(json["n_obs"].as_u64().is_some_and(|n| n > 0), "{out}");
}

#[test]
fn a_topic_of_any_type_is_read_by_its_definition_when_chosen() {
    let bag = fixtures().join("rosbag2/topics_sqlite3");
    let bag = bag.to_str().expect("utf-8");
    // Unchosen, its topics are listed as skipped, with their types.
    let (ok, out, stderr) = manigraph(&["inspect", bag, "--json"]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(json["streams"].as_array().map(Vec::len), Some(0), "{out}");
    let skipped: Vec<&str> = json["skipped_topics"]
        .as_array()
        .expect("skipped")
        .iter()
        .map(|t| t["type"].as_str().expect("type"))
        .collect();
    assert!(skipped.contains(&"robotiq_ft_sensor/msg/FtSensor"), "{out}");
    let (ok, out, stderr) = manigraph(&[
        "inspect",
        bag,
        "--ros-topic",
        "/ft=wrench",
        "--ros-topic",
        "imu",
        "--json",
    ]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    let streams = json["streams"].as_array().expect("streams");
    let kinds: Vec<(&str, &str)> = streams
        .iter()
        .map(|s| {
            (
                s["name"].as_str().expect("name"),
                s["kind"].as_str().expect("kind"),
            )
        })
        .collect();
    assert_eq!(kinds, [("imu", "other"), ("ft", "wrench")]);
    assert_eq!(streams[1]["samples"], 100);
    let (ok, out, stderr) = manigraph(&["segment", bag, "--ros-topic", "ft=wrench"]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert!(json["n_obs"].as_u64().is_some_and(|n| n > 0), "{out}");
    // A kind that is none, and a topic choice for a recording that is not ROS.
    let (ok, _, stderr) = manigraph(&["inspect", bag, "--ros-topic", "ft=force"]);
    assert!(!ok);
    assert!(stderr.contains("`force` is not a stream kind"), "{stderr}");
    let trial = fixtures().join("hiro_snap/success/S-02");
    let (ok, _, stderr) = manigraph(&[
        "segment",
        trial.to_str().expect("utf-8"),
        "--ros-topic",
        "ft",
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("--ros-topic, --stamps and --joint-fields are for ROS recordings"),
        "{stderr}"
    );
}

#[test]
fn inspect_and_segment_read_at_the_stamps_chosen() {
    let bag = fixtures().join("rosbag1/unstamped.bag");
    let bag = bag.to_str().expect("utf-8");
    // The pose's stamps are unset: at its log times, and listed.
    let (ok, table, stderr) = manigraph(&["inspect", bag]);
    assert!(ok, "{stderr}");
    assert!(
        table.contains("topics with unset header stamps (1;")
            && table.contains("  tool_pose  100 messages"),
        "{table}"
    );
    assert!(
        table.contains("wrench  wrench  100 samples, 2.998 s to 4.978 s"),
        "{table}"
    );
    let (ok, out, stderr) = manigraph(&["inspect", bag, "--stamps", "log", "--json"]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(json["unstamped_topics"], serde_json::json!([]), "{out}");
    let wrench = &json["streams"]
        .as_array()
        .expect("streams")
        .iter()
        .find(|s| s["name"] == "wrench")
        .expect("a wrench")
        .clone();
    assert!(
        (wrench["start_s"].as_f64().expect("start") - 3.0).abs() < 1e-9,
        "{out}"
    );
    let (ok, _, stderr) = manigraph(&["segment", bag, "--stamps", "log"]);
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = manigraph(&["inspect", bag, "--stamps", "bag"]);
    assert!(!ok);
    assert!(
        stderr.contains("'bag'") && stderr.contains("header, log"),
        "{stderr}"
    );
}

#[test]
fn inspect_reads_the_joint_fields_chosen() {
    let bag = fixtures().join("rosbag1/shared_topics.bag");
    let bag = bag.to_str().expect("utf-8");
    let (ok, table, stderr) = manigraph(&["inspect", bag, "--joint-fields", "position,effort"]);
    assert!(ok, "{stderr}");
    assert!(
        table.contains("joint_states/arm_joint_1/effort  other  200 samples, 10.005 s"),
        "{table}"
    );
    let (ok, table, _) = manigraph(&["inspect", bag]);
    assert!(ok && !table.contains("/effort"), "{table}");
    let (ok, _, stderr) = manigraph(&["inspect", bag, "--joint-fields", "torque"]);
    assert!(!ok);
    assert!(
        stderr.contains("`torque` is not a JointState field (one of position, velocity, effort)"),
        "{stderr}"
    );
}

#[test]
fn inspect_places_the_robots_links_by_its_urdf() {
    let bag = fixtures().join("rosbag2/shared_topics");
    let urdf = fixtures().join("urdf/arm.urdf");
    let (bag, urdf) = (bag.to_str().expect("utf-8"), urdf.to_str().expect("utf-8"));
    let (ok, table, stderr) = manigraph(&["inspect", bag, "--urdf", urdf, "--tf-tool", "tool0"]);
    assert!(ok, "{stderr}");
    assert!(
        table.contains("tf/tool0  pose  200 samples, 10.000 s to 11.990 s"),
        "{table}"
    );
    assert!(table.contains("flange → tool0  static"), "{table}");
    // Without it the bag has no transforms.
    let (ok, table, _) = manigraph(&["inspect", bag]);
    assert!(ok && !table.contains("tool0"), "{table}");
    let (ok, _, stderr) = manigraph(&["inspect", bag, "--urdf", "no/such.urdf"]);
    assert!(!ok);
    assert!(stderr.contains("no/such.urdf: cannot read"), "{stderr}");
}

/// The gantry's joint positions (fixtures/urdf/gantry.urdf) that place its tool at the
/// pose `row` (x y z qw qx qy qz): the position, then yaw, pitch and roll.
fn gantry_joints(row: &[f64]) -> [f64; 6] {
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        row[3], row[4], row[5], row[6],
    ));
    let (roll, pitch, yaw) = q.euler_angles();
    [row[0], row[1], row[2], yaw, pitch, roll]
}

#[test]
fn learn_from_joint_states_and_a_urdf_finds_the_skills_the_tool_pose_gives() {
    use manigraph::io::mcap;
    use manigraph::signals::{Stream, StreamKind};
    let scratch_dir = scratch("learn_urdf");
    let dir = scratch_dir.path();
    let sim = dir.join("sim");
    let (ok, _, stderr) = manigraph(&[
        "simulate",
        "--task",
        "unscrew",
        "--demos",
        "3",
        "--seed",
        "4",
        "--out",
        sim.to_str().expect("utf-8"),
    ]);
    assert!(ok, "{stderr}");
    // Each demonstration twice: with its tool pose and the gantry's joints that place the
    // tool there, and with the joints alone (the pose left for the URDF to make).
    let (posed, jointed) = (dir.join("posed"), dir.join("jointed"));
    for d in [&posed, &jointed] {
        std::fs::create_dir_all(d).expect("mkdir");
    }
    let mut files: Vec<_> = std::fs::read_dir(sim.join("demos"))
        .expect("demos")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 3);
    for file in &files {
        let mut recording = mcap::read(file).unwrap_or_else(|e| panic!("{e}"));
        let pose = recording
            .streams
            .iter()
            .position(|s| s.kind == StreamKind::Pose)
            .expect("a tool pose");
        let tool = &recording.streams[pose];
        let names = [
            "gantry_x",
            "gantry_y",
            "gantry_z",
            "gantry_yaw",
            "gantry_pitch",
            "gantry_roll",
        ];
        let mut joints = Stream::empty(
            "arm/joints",
            StreamKind::Other,
            names.map(str::to_owned).to_vec(),
        );
        joints.times = tool.times.clone();
        joints.values = (0..tool.times.len())
            .flat_map(|i| gantry_joints(tool.row(i)))
            .collect();
        recording.streams.push(joints);
        let name = file.file_name().expect("name");
        mcap::write(&posed.join(name), &recording).expect("writes");
        recording.streams.remove(pose);
        mcap::write(&jointed.join(name), &recording).expect("writes");
    }
    let learn = |demos: &Path, extra: &[&str]| -> serde_json::Value {
        let out = demos.join("model");
        let mut args = vec![
            "learn",
            demos.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ];
        args.extend_from_slice(extra);
        let (ok, _, stderr) = manigraph(&args);
        assert!(ok, "{stderr}");
        serde_json::from_str(&std::fs::read_to_string(out.join("skill_graph.json")).expect("read"))
            .expect("json")
    };
    let urdf = fixtures().join("urdf/gantry.urdf");
    let by_pose = learn(&posed, &[]);
    let by_joints = learn(
        &jointed,
        &["--urdf", urdf.to_str().expect("utf-8"), "--tf-tool", "tool"],
    );
    assert_eq!(by_pose["nodes"].as_array().map(Vec::len), Some(3));
    assert_eq!(
        by_pose["nodes"].as_array().map(Vec::len),
        by_joints["nodes"].as_array().map(Vec::len)
    );
    assert_eq!(by_pose["edges"], by_joints["edges"]);
    let demos = |j: &serde_json::Value| j["demos"].as_array().expect("demos").clone();
    for (a, b) in demos(&by_pose).iter().zip(&demos(&by_joints)) {
        let (sa, sb) = (
            a["segments"].as_array().expect("a"),
            b["segments"].as_array().expect("b"),
        );
        assert_eq!(sa.len(), sb.len(), "{}", a["id"]);
        for (x, y) in sa.iter().zip(sb) {
            assert_eq!(
                (&x["start"], &x["end"], &x["skill"]),
                (&y["start"], &y["end"], &y["skill"])
            );
            let number = |v: &serde_json::Value| v.as_f64().expect("number");
            let (p, q) = (&x["goal_pose"]["position"], &y["goal_pose"]["position"]);
            for k in 0..3 {
                assert!((number(&p[k]) - number(&q[k])).abs() < 1e-9, "{p} {q}");
            }
            // One rotation, whatever the quaternion's sign.
            let (p, q) = (
                &x["goal_pose"]["orientation"],
                &y["goal_pose"]["orientation"],
            );
            let dot: f64 = (0..4).map(|k| number(&p[k]) * number(&q[k])).sum();
            assert!((dot.abs() - 1.0).abs() < 1e-9, "{p} {q}");
        }
    }
}

/// CSV rows of two channels whose means jump at rows 150 and 300, with Gaussian noise (σ
/// 0.3, seeded), and a time column at 100 Hz.
fn step_rows() -> Vec<String> {
    use rand::{SeedableRng, rngs::StdRng};
    use rand_distr::{Distribution, Normal};
    let mut rng = StdRng::seed_from_u64(7);
    let noise = Normal::new(0.0, 0.3).expect("normal");
    (0..450)
        .map(|i: usize| {
            let level = [0.0, 2.0, -1.0][i / 150];
            let (a, b) = (noise.sample(&mut rng), noise.sample(&mut rng));
            format!("{:.2},{:.4},{:.4}", i as f64 * 0.01, level + a, -level + b)
        })
        .collect()
}

#[test]
fn stream_decides_as_rows_come_what_segment_decides_online() {
    let dir = scratch("stream");
    let csv = dir.path().join("steps.csv");
    std::fs::write(&csv, format!("t,a,b\n{}\n", step_rows().join("\n"))).expect("writes");
    let csv = csv.to_str().expect("utf-8");
    let (ok, batch, stderr) = manigraph(&["segment", csv, "--online"]);
    assert!(ok, "{stderr}");
    // Calibrated on every row, it z-scores and sets its prior as `segment` does.
    let (ok, streamed, stderr) = manigraph(&["stream", csv, "--calibrate", "450"]);
    assert!(ok, "{stderr}");
    let lines: Vec<serde_json::Value> = streamed
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let last = lines.last().expect("a last line");
    let batch: serde_json::Value = serde_json::from_str(&batch).expect("json");
    assert_eq!(last, &batch);
    let decided: Vec<u64> = lines[..lines.len() - 1]
        .iter()
        .map(|l| {
            let c = l["changepoint"].as_u64().expect("changepoint");
            assert_eq!(l["decided_at"].as_u64(), Some(c + 10), "{l}");
            c
        })
        .collect();
    assert_eq!(serde_json::json!(decided), batch["changepoints"]);
    assert_eq!(decided.len(), 2, "{streamed}");
}

#[test]
fn stream_prints_each_changepoint_before_the_input_ends() {
    use std::io::{BufRead, BufReader, Write};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_manigraph"))
        .args(["stream", "-", "--calibrate", "100"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let mut stdin = child.stdin.take().expect("stdin");
    let stdout = child.stdout.take().expect("stdout");
    let (tx, rx) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            if tx.send(line.expect("reads")).is_err() {
                break;
            }
        }
    });
    let rows = step_rows();
    // The first step, and the 10 rows after it that decide it: the pipe stays open.
    writeln!(stdin, "t,a,b\n{}", rows[..170].join("\n")).expect("writes");
    stdin.flush().expect("flushes");
    let first = rx
        .recv_timeout(std::time::Duration::from_secs(60))
        .expect("a changepoint while the input is still open");
    let first: serde_json::Value = serde_json::from_str(&first).expect("json");
    assert_eq!(first["changepoint"].as_u64(), Some(150), "{first}");
    assert_eq!(first["decided_time"].as_f64(), Some(1.6), "{first}");
    writeln!(stdin, "{}", rows[170..].join("\n")).expect("writes");
    drop(stdin);
    let rest: Vec<String> = rx.iter().collect();
    reader.join().expect("reader");
    assert!(child.wait().expect("exits").success());
    assert_eq!(rest.len(), 2, "{rest:?}");
    assert!(rest[0].contains("\"changepoint\":300"), "{rest:?}");
}

#[test]
fn stream_names_the_line_and_column_at_fault() {
    use std::io::Write;
    use std::process::Stdio;
    let run = |input: &str, args: &[&str]| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_manigraph"))
            .args(["stream", "-"])
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("runs");
        child
            .stdin
            .take()
            .expect("stdin")
            .write_all(input.as_bytes())
            .expect("writes");
        let out = child.wait_with_output().expect("exits");
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let err = run("t,a\n0.0,1\n0.1,x\n", &[]);
    assert!(
        err.contains("standard input, line 3, column 2 (a): not a number: \"x\""),
        "{err}"
    );
    let err = run("t,a\n0.0,1\n0.1,2,3\n", &[]);
    assert!(
        err.contains("line 3: 3 fields, the first line has 2"),
        "{err}"
    );
    let err = run("t,a\n0.0,1\n0.1,2\n0.1,3\n", &[]);
    assert!(err.contains("line 4: time 0.1 does not increase"), "{err}");
    let err = run("1,2\n3,4\n", &["--calibrate", "2s"]);
    assert!(err.contains("--calibrate 2s needs a time column"), "{err}");
    let err = run("1,2\n", &["--calibrate", "1"]);
    assert!(err.contains("expected rows (200) or seconds (2s)"), "{err}");
}
