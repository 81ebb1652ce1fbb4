//! The `shellflow` command line, end to end: exit codes, the JSON report, overrides, checking,
//! the node catalogue and the disk cache between two processes.

use std::path::Path;
use std::process::{Command, Output};

fn shellflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shellflow")).current_dir(dir).args(args).output().expect("run shellflow")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

const GRAPH: &str = r#"Graph(
    version: 1,
    nodes: {
        "a":   Constant(value: 1.5),
        "r":   Round(x: "a", save: "out/r.txt"),
        "top": Multiply(x: "r", factor: 2.0),
    },
)
"#;

fn workspace(graph: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("g.ron"), graph).unwrap();
    dir
}

fn report(o: &Output) -> serde_json::Value {
    serde_json::from_str(&stdout(o)).unwrap_or_else(|e| panic!("not JSON ({e}):\n{}", stdout(o)))
}

fn statuses(report: &serde_json::Value) -> Vec<(String, String)> {
    report["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| (n["id"].as_str().unwrap().to_string(), n["status"].as_str().unwrap().to_string()))
        .collect()
}

#[test]
fn run_prints_a_table_and_writes_saves() {
    let dir = workspace(GRAPH);
    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("ran: a, r, top"), "{}", stdout(&out));
    assert_eq!(std::fs::read_to_string(dir.path().join("out/r.txt")).unwrap(), "2\n");
}

#[test]
fn report_json_is_one_document_with_every_node() {
    let dir = workspace(GRAPH);
    let out = shellflow(dir.path(), &["run", "g.ron", "--report", "json"]);
    assert!(out.status.success());
    let report = report(&out);
    assert!(report["graph"].as_str().unwrap().ends_with("g.ron"));
    assert_eq!(
        statuses(&report),
        [("a".into(), "ran".into()), ("r".into(), "ran".into()), ("top".into(), "ran".into())]
    );
    for node in report["nodes"].as_array().unwrap() {
        assert!(node["ms"].is_number() && node["error"].is_null() && node["kind"].is_string());
    }
}

#[test]
fn a_second_run_in_a_new_process_comes_from_the_disk_cache() {
    let dir = workspace(GRAPH);
    shellflow(dir.path(), &["run", "g.ron"]);
    let second = report(&shellflow(dir.path(), &["run", "g.ron", "--report", "json"]));
    assert!(statuses(&second).iter().all(|(_, s)| s == "cached"), "{second}");
    let bypass = report(&shellflow(dir.path(), &["run", "g.ron", "--report", "json", "--no-cache"]));
    assert!(statuses(&bypass).iter().all(|(_, s)| s == "ran"), "{bypass}");
}

#[test]
fn set_overrides_a_parameter_and_early_cut_off_keeps_the_rest() {
    let dir = workspace(GRAPH);
    shellflow(dir.path(), &["run", "g.ron"]);
    let out = shellflow(dir.path(), &["run", "g.ron", "--report", "json", "--set", "a.value=1.7"]);
    let report = report(&out);
    assert_eq!(
        statuses(&report),
        [("a".into(), "ran".into()), ("r".into(), "ran".into()), ("top".into(), "cached".into())],
        "1.7 still rounds to 2"
    );
}

#[test]
fn a_failing_node_makes_the_exit_status_one_and_shows_its_error() {
    let dir = workspace(
        "Graph(version: 1, nodes: { \"a\": Constant(value: 1.0), \"f\": Fail(x: \"a\", message: \"no good\"), \"g\": Multiply(x: \"f\"), \"h\": Multiply(x: \"a\") })",
    );
    let out = shellflow(dir.path(), &["run", "g.ron", "--report", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let report = report(&out);
    assert_eq!(
        statuses(&report),
        [
            ("a".into(), "ran".into()),
            ("f".into(), "failed".into()),
            ("g".into(), "blocked".into()),
            ("h".into(), "ran".into())
        ]
    );
    assert_eq!(report["nodes"][1]["error"], "no good");
    assert!(stderr(&out).contains("error in node \"f\" (Fail): no good"));
}

#[test]
fn check_reports_every_error_with_its_place_and_exits_two() {
    let dir = workspace("Graph(\n    version: 1,\n    nodes: {\n        \"a\": Constnt(value: 1.0),\n        \"b\": Multiply(x: \"zz\"),\n    },\n)\n");
    let out = shellflow(dir.path(), &["check", "g.ron"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("g.ron:4:14: error[unknown-kind] in node \"a\": unknown node kind `Constnt`"), "{err}");
    assert!(err.contains("g.ron:5:26: error[unknown-input] in node \"b\""), "{err}");
    assert!(err.contains("2 errors in the graph"), "{err}");
    let ok = shellflow(dir.path(), &["check", "g.ron", "--set", "a.value=2"]);
    assert_eq!(ok.status.code(), Some(2), "overrides do not fix a broken file");
}

#[test]
fn check_accepts_a_good_graph() {
    let dir = workspace(GRAPH);
    let out = shellflow(dir.path(), &["check", "g.ron"]);
    assert!(out.status.success());
    assert!(stdout(&out).contains("ok (3 nodes)"));
}

#[test]
fn a_bad_override_is_a_usage_error() {
    let dir = workspace(GRAPH);
    let out = shellflow(dir.path(), &["run", "g.ron", "--set", "a.value"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("NODE.PARAM=VALUE"), "{}", stderr(&out));
    let out = shellflow(dir.path(), &["run", "g.ron", "--set", "nope.value=1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("the graph has no node \"nope\""), "{}", stderr(&out));
}

#[test]
fn nodes_lists_every_kind_with_ports_parameters_and_defaults() {
    let out = shellflow(Path::new("."), &["nodes"]);
    assert!(out.status.success());
    let text = stdout(&out);
    for kind in [
        "Import(",
        "Enneper(",
        "EllipsoidUmbilic(",
        "Catenoid(",
        "Torus(",
        "Cylinder(",
        "HeightField(",
        "Refine(mesh: Mesh)",
        "Constant(",
    ] {
        assert!(text.contains(kind), "`{kind}` missing from:\n{text}");
    }
    assert!(text.contains("size_mm"));
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&shellflow(Path::new("."), &["nodes", "--json"]))).unwrap();
    let enneper = json.as_array().unwrap().iter().find(|k| k["kind"] == "Enneper").unwrap();
    assert_eq!(enneper["output"], "Mesh");
    assert!(enneper["params"].as_array().unwrap().iter().any(|p| p["name"] == "order" && p["default"] == "2"));
}

#[test]
fn help_and_unknown_commands_follow_clap_conventions() {
    let help = shellflow(Path::new("."), &["--help"]);
    assert!(help.status.success());
    for cmd in ["run", "check", "watch", "nodes"] {
        assert!(stdout(&help).contains(cmd));
    }
    let bad = shellflow(Path::new("."), &["frobnicate"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(!stderr(&bad).is_empty());
}

#[test]
fn a_missing_graph_file_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = shellflow(dir.path(), &["run", "nowhere.ron"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("nowhere.ron"), "{}", stderr(&out));
}

#[test]
fn the_shipped_graphs_check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for entry in std::fs::read_dir(root.join("graphs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let out = shellflow(root, &["check", path.to_str().unwrap()]);
            assert!(out.status.success(), "{}: {}", path.display(), stderr(&out));
        }
    }
}

const PIPELINE: &str = r#"Graph(
    version: 1,
    nodes: {
        "surface": Enneper(order: 2, size_mm: 300.0, resolution: 6),
        "topo":    TopologicalCut(mesh: "surface", save: "out/topo.partition.json"),
        "size":    SizeCut(partition: "topo"),
        "angle":   AngleCut(partition: "size", gamma_deg: 90.0),
        "paths":   Paths(partition: "angle"),
        "offset":  Offset(paths: "paths"),
        "gaps":    Tolerance(shells: "offset", side: V),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "out/export", formats: "urscript,printpoints", model: "enneper"),
    },
)
"#;

#[test]
fn the_whole_pipeline_writes_stats_json_with_the_table_1_columns() {
    let dir = workspace(PIPELINE);
    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("| variant | dimensions (cm) | #sings |"), "{}", stdout(&out));
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/export/stats.json")).unwrap()).unwrap();
    assert_eq!(stats["format"], "shellflow.stats/1");
    assert_eq!(stats["model"], "enneper");
    assert_eq!(stats["singularities"]["6"], 1);
    assert_eq!(stats["pieces"]["U"], 3);
    assert_eq!(stats["pieces"]["V"], 3);
    for key in [
        "dimensions_mm",
        "geometric_cuts",
        "print_time_h",
        "support_share_pct",
        "max_angle_variation_deg",
        "largest_piece_extent_mm",
    ] {
        assert!(!stats[key].is_null(), "{key} missing in {stats}");
    }
    let partition: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/topo.partition.json")).unwrap()).unwrap();
    assert_eq!(partition["format"], "shellflow.partition/1");
    assert!(dir.path().join("out/export/U00").is_dir(), "one folder per piece");
}

#[test]
fn a_cached_rerun_prints_the_table_from_the_cache_and_verify_reads_the_export_back() {
    let lenient = PIPELINE.replace(r#"model: "enneper")"#, r#"model: "enneper", strict: false)"#);
    assert_ne!(lenient, PIPELINE);
    let dir = workspace(&lenient);
    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("| variant | dimensions (cm) | #sings |"), "{}", stdout(&out));
    let again = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(again.status.success(), "{}", stderr(&again));
    let table = |out: &str| out.lines().filter(|l| l.starts_with('|')).map(str::to_string).collect::<Vec<_>>();
    assert_eq!(table(&stdout(&again)), table(&stdout(&out)), "the same table, from the summary in the cache");
    assert!(stdout(&again).contains("ran: - · cached:"), "{}", stdout(&again));
    let verified = shellflow(dir.path(), &["cache", "verify", "g.ron"]);
    assert_eq!(verified.status.code(), Some(0), "{}{}", stdout(&verified), stderr(&verified));
    let export_line = stdout(&verified).lines().find(|l| l.contains("export:")).map(str::to_string);
    assert!(export_line.is_some_and(|l| !l.contains(": 0 files")), "{}", stdout(&verified));
}

#[test]
fn cache_verify_reads_back_what_runs_trust_and_puts_right_what_changed() {
    let dir = workspace(GRAPH);
    assert!(shellflow(dir.path(), &["run", "g.ron"]).status.success());
    let clean = shellflow(dir.path(), &["cache", "verify", "g.ron"]);
    assert_eq!(clean.status.code(), Some(0), "{}", stderr(&clean));
    let text = stdout(&clean);
    assert!(text.contains("3 entries") && text.contains("1 saved files read back"), "{text}");
    assert!(text.contains("everything verified"), "{text}");

    // Other content of the same size under the old time stamp: a run trusts it, verify does not.
    let saved = dir.path().join("out/r.txt");
    let stamp = std::fs::metadata(&saved).unwrap().modified().unwrap();
    std::fs::write(&saved, "3\n").unwrap();
    std::fs::File::options().write(true).open(&saved).unwrap().set_modified(stamp).unwrap();
    let trusted = report(&shellflow(dir.path(), &["run", "g.ron", "--report", "json"]));
    assert!(trusted["nodes"][1]["wrote"].as_array().unwrap().is_empty(), "{trusted}");
    let found = shellflow(dir.path(), &["cache", "verify", "g.ron"]);
    assert_eq!(found.status.code(), Some(1), "{}", stdout(&found));
    assert!(stdout(&found).contains("forgot the writes record"), "{}", stdout(&found));
    let rerun = report(&shellflow(dir.path(), &["run", "g.ron", "--report", "json"]));
    assert_eq!(rerun["nodes"][1]["wrote"].as_array().unwrap().len(), 1, "{rerun}");
    assert_eq!(std::fs::read_to_string(&saved).unwrap(), "2\n");
    assert!(statuses(&rerun).iter().all(|(_, s)| s == "cached"), "nothing recomputed, only rewritten");

    // A garbled entry is deleted and its node runs again.
    let entries = dir.path().join(".shellflow-cache/entries");
    let entry = std::fs::read_dir(&entries).unwrap().next().unwrap().unwrap().path();
    let mut bytes = std::fs::read(&entry).unwrap();
    *bytes.last_mut().unwrap() ^= 0x55;
    std::fs::write(&entry, bytes).unwrap();
    let found = shellflow(dir.path(), &["cache", "verify", "g.ron"]);
    assert_eq!(found.status.code(), Some(1));
    assert!(
        stdout(&found).contains("deleted the entry") && stdout(&found).contains("does not hash"),
        "{}",
        stdout(&found)
    );
    let after = report(&shellflow(dir.path(), &["run", "g.ron", "--report", "json"]));
    assert_eq!(statuses(&after).iter().filter(|(_, s)| s == "ran").count(), 1, "{after}");
}

#[test]
fn the_help_says_the_cache_bounds_are_soft() {
    let help = stdout(&shellflow(Path::new("."), &["run", "--help"]));
    assert!(help.contains("The bound is soft"), "{help}");
    assert!(help.contains("never evicted"), "{help}");
}

#[test]
fn compare_sweeps_a_late_parameter_reusing_the_cached_upstream() {
    let dir = workspace(PIPELINE);
    let out = shellflow(dir.path(), &["compare", "g.ron", "--set", "angle.gamma_deg=45,60,90", "--csv"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = stdout(&out);
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 4, "a header and one row per variant:\n{csv}");
    assert!(rows[1].starts_with("g angle.gamma_deg=45,") && rows[3].starts_with("g angle.gamma_deg=90,"), "{csv}");
    let err = stderr(&out);
    // The first variant runs everything; the others reuse surface, topo and size from the cache.
    let reused: Vec<&str> = err.lines().filter(|l| l.contains("from the cache")).collect();
    assert_eq!(reused.len(), 3, "{err}");
    assert!(reused[1].contains("ran ") && !reused[1].contains(", 0 from the cache"), "{err}");
    let pieces_at = |row: &str| row.split(',').nth(4).unwrap().parse::<u32>().unwrap();
    assert!(pieces_at(rows[1]) >= pieces_at(rows[3]), "a smaller γ never gives fewer pieces here:\n{csv}");
}

#[test]
fn compare_takes_several_graph_files_and_branches_by_node_id() {
    let dir = workspace(PIPELINE);
    let two_branches = PIPELINE.replace(
        r#""robot":"#,
        r#""angle2":  AngleCut(partition: "size", gamma_deg: 45.0),
        "paths2":  Paths(partition: "angle2"),
        "offset2": Offset(paths: "paths2"),
        "orient2": Orient(shells: "offset2"),
        "support2": Support(pieces: "orient2"),
        "ribs2":   Ribs(pieces: "support2"),
        "robot":"#,
    );
    std::fs::write(dir.path().join("h.ron"), &two_branches).unwrap();
    let out = shellflow(dir.path(), &["compare", "h.ron", "--node", "ribs", "--node", "ribs2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let table = stdout(&out);
    assert!(table.contains("| h / ribs |") && table.contains("| h / ribs2 |"), "{table}");
    let files = shellflow(dir.path(), &["compare", "g.ron", "h.ron", "--node", "ribs"]);
    assert!(files.status.success(), "{}", stderr(&files));
    assert_eq!(stdout(&files).lines().filter(|l| l.starts_with("| g") || l.starts_with("| h")).count(), 2);
}
