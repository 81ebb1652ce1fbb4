//! The `RobotExport` node and its robot preflight, through the engine on a graph like the
//! default one (the generated Enneper with a D6): `stats.json` gets a `preflight` key per piece
//! beside the Table 1 keys; a failed preflight fails the node with every failing piece, pose and
//! reason in words and writes nothing; `strict: false` writes everything and lists the failures
//! in `manifest.json`, `stats.json` and the programs' headers; `robot: "UR10e"` is checked with
//! the UR10e's kinematics; an unknown branch is refused at load, naming the eight.

use std::path::Path;

use shellflow_engine::{load_str, Cache, Engine, NodeReport, RunOptions, Status};

/// The chain with `robot` as the RobotExport node's extra parameters.
fn graph(robot: &str) -> String {
    format!(
        r#"Graph(
    version: 1,
    nodes: {{
        "surface": Enneper(order: 2, size_mm: 300.0, resolution: 8),
        "topo":    TopologicalCut(mesh: "surface", d_q: 3),
        "size":    SizeCut(partition: "topo"),
        "angle":   AngleCut(partition: "size", gamma_deg: 90.0),
        "paths":   Paths(partition: "angle", layer_height_mm: 2.0),
        "offset":  Offset(paths: "paths", nozzle_mm: 2.5, thickness_mm: 10.0),
        "gaps":    Tolerance(shells: "offset", side: V),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "out", model: "enneper"{robot}),
    }},
)
"#
    )
}

/// Runs [`graph`] in `dir`; the export node's report.
fn run(engine: &Engine, dir: &Path, robot: &str) -> NodeReport {
    let path = dir.join("g.ron");
    let graph = load_str(&path, &graph(robot), &shellflow_nodes::registry(), &[]).expect("the graph loads");
    let report = engine.run(&graph, &RunOptions::default());
    report.nodes.into_iter().find(|n| n.id == "robot").expect("a robot node")
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// Table 1's keys in `stats.json` before the preflight was added: a contract.
const TABLE_1_KEYS: [&str; 11] = [
    "format",
    "model",
    "dimensions_mm",
    "singularities",
    "geometric_cuts",
    "pieces",
    "print_time_h",
    "support_share_pct",
    "max_angle_variation_deg",
    "largest_piece_extent_mm",
    "refinements",
];

#[test]
fn preflight_in_stats_and_manifest_a_failed_one_stops_the_export_and_strict_false_writes_and_lists_it() {
    let engine = Engine::new(Cache::in_memory(1 << 30));

    // Passing: the preflight per piece in stats.json, the Table 1 keys untouched.
    let dir = tempfile::tempdir().unwrap();
    let node = run(&engine, dir.path(), "");
    assert_eq!(node.status, Status::Ran, "{:?}", node.error);
    let stats = json(&dir.path().join("out/stats.json"));
    let keys: Vec<&str> = stats.as_object().unwrap().keys().map(String::as_str).collect();
    for key in TABLE_1_KEYS.iter().chain(&["preflight"]) {
        assert!(keys.contains(key), "{key} in {keys:?}");
    }
    assert_eq!(stats["check_failures"], serde_json::json!([]));
    let manifest = json(&dir.path().join("out/manifest.json"));
    let pieces = manifest["pieces"].as_array().unwrap();
    assert_eq!(stats["preflight"].as_object().unwrap().len(), pieces.len());
    for p in pieces {
        let name = p["name"].as_str().unwrap();
        let pf = &stats["preflight"][name];
        assert_eq!(pf, &p["preflight"], "{name}: stats.json and manifest.json agree");
        assert_eq!(pf["passed"], true, "{name}: {pf}");
        assert_eq!(pf["robot"], "UR10");
        assert!(pf["max_step_deg"].as_f64().unwrap() <= 60.0);
        assert!(pf["min_wrist_deg"].as_f64().unwrap() >= 5.0);
        assert!(p["farthest_from_base_m"].as_f64().unwrap() < 1.3);
    }
    assert_eq!(manifest["preflight_failed"], serde_json::json!([]));

    // The plate out of reach: the node fails, naming the pieces, a pose and the reason; nothing
    // is written.
    let far = ", plate_origin_m: (1.3, 0.0, 0.0)";
    let dir = tempfile::tempdir().unwrap();
    let node = run(&engine, dir.path(), far);
    assert_eq!(node.status, Status::Failed);
    let error = node.error.unwrap();
    eprintln!("{error}");
    assert!(error.contains("the robot preflight failed for 6 of 6 pieces, so nothing was exported"), "{error}");
    for name in ["U00", "U01", "U02", "V00", "V01", "V02"] {
        assert!(error.contains(&format!("piece {name} (IK branch")), "{name} in {error}");
    }
    assert!(error.contains("point 0 at (") && error.contains(") mm ("), "the pose, its point and position: {error}");
    assert!(error.contains("unreachable: wrist 1 would be"), "{error}");
    assert!(!dir.path().join("out").exists(), "nothing is written");

    // strict: false writes everything and lists the failures.
    let dir = tempfile::tempdir().unwrap();
    let node = run(&engine, dir.path(), &format!("{far}, strict: false"));
    assert_eq!(node.status, Status::Ran, "{:?}", node.error);
    let manifest = json(&dir.path().join("out/manifest.json"));
    let stats = json(&dir.path().join("out/stats.json"));
    assert_eq!(manifest["strict"], false);
    assert_eq!(manifest["preflight_failed"].as_array().unwrap().len(), 6);
    for p in manifest["pieces"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        let pf = &stats["preflight"][name];
        assert_eq!((pf["passed"].as_bool(), pf["reachable"].as_bool()), (Some(false), Some(false)), "{name}");
        let failures = pf["failures"].as_array().unwrap();
        assert!(!failures.is_empty() && pf["failure_count"].as_u64().unwrap() >= failures.len() as u64);
        assert!(failures.iter().any(|f| f["check"] == "unreachable"), "{name}: {failures:?}");
        for f in p["files"].as_array().unwrap() {
            assert!(dir.path().join("out").join(f.as_str().unwrap()).is_file(), "{f} written");
        }
        let script = std::fs::read_to_string(dir.path().join(format!("out/{name}/{name}_part01.script"))).unwrap();
        assert!(script.contains("# PREFLIGHT FAILED ("), "{name}: the program says it failed");
    }

    // The UR10e in the default cell.
    let dir = tempfile::tempdir().unwrap();
    let node = run(&engine, dir.path(), r#", robot: "UR10e""#);
    assert_eq!(node.status, Status::Ran, "{:?}", node.error);
    let manifest = json(&dir.path().join("out/manifest.json"));
    assert_eq!(manifest["robot"]["robot"], "UR10e");
    for p in manifest["pieces"].as_array().unwrap() {
        assert_eq!(p["preflight"]["robot"], "UR10e");
        assert_eq!(p["preflight"]["passed"], true, "{}", p["preflight"]);
    }

    // A branch that is not one of the eight: refused when the graph is loaded.
    let text = graph(r#", branch: "elbow up""#);
    let problems = load_str(&dir.path().join("g.ron"), &text, &shellflow_nodes::registry(), &[]).unwrap_err();
    let error = problems.to_string();
    assert!(
        error.contains("unknown IK branch `elbow up`; expected `auto` or one of shoulder+ elbow+ wrist+"),
        "{error}"
    );
}
