//! The export folder holds exactly what the latest run exported: after a parameter change the
//! files of pieces that no longer exist are gone, and when the export has no current result
//! (a stage before it failed) none of the earlier programs are left looking current.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Command, Output};

fn shellflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shellflow")).current_dir(dir).args(args).output().expect("run shellflow")
}

const PIPELINE: &str = r#"Graph(
    version: 1,
    nodes: {
        "surface": Enneper(order: 2, size_mm: 300.0, resolution: 6),
        "topo":    TopologicalCut(mesh: "surface"),
        "size":    SizeCut(partition: "topo", box_mm: BOX, refine_when_blocked: false),
        "angle":   AngleCut(partition: "size", gamma_deg: GAMMA),
        "paths":   Paths(partition: "angle"),
        "offset":  Offset(paths: "paths"),
        "orient":  Orient(shells: "offset"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "out/export", formats: "urscript,printpoints"),
    },
)
"#;

fn graph(gamma: f64, box_mm: &str) -> String {
    PIPELINE.replace("GAMMA", &format!("{gamma:?}")).replace("BOX", box_mm)
}

/// Every file below `dir` but the engine's record, relative and `/`-separated.
fn files_below(dir: &Path) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.file_name().unwrap() != ".shellflow-written.json" {
                found.insert(path.strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    found
}

/// The files `manifest.json` says the export consists of (itself included).
fn manifest_files(dir: &Path) -> BTreeSet<String> {
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    let mut files: BTreeSet<String> =
        manifest["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap().to_string()).collect();
    files.insert("manifest.json".into());
    files.insert("stats.json".into());
    files
}

#[test]
fn after_a_parameter_change_the_folder_holds_exactly_the_new_export() {
    let dir = tempfile::tempdir().unwrap();
    let export = dir.path().join("out/export");
    let box_mm = "(500.0, 500.0, 500.0)";
    std::fs::write(dir.path().join("g.ron"), graph(45.0, box_mm)).unwrap();
    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let before = files_below(&export);
    assert_eq!(before, manifest_files(&export));

    std::fs::write(dir.path().join("g.ron"), graph(90.0, box_mm)).unwrap();
    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let after = files_below(&export);
    assert_eq!(after, manifest_files(&export), "nothing but the current export is in the folder");
    assert!(after.len() < before.len(), "γ 90 has fewer pieces than γ 45: {} vs {}", after.len(), before.len());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("removed "), "the run says what it removed:\n{stdout}");
}

#[test]
fn when_a_stage_before_the_export_fails_no_earlier_program_is_left_looking_current() {
    let dir = tempfile::tempdir().unwrap();
    let export = dir.path().join("out/export");
    std::fs::write(dir.path().join("g.ron"), graph(90.0, "(500.0, 500.0, 500.0)")).unwrap();
    assert!(shellflow(dir.path(), &["run", "g.ron"]).status.success());
    assert!(files_below(&export).iter().any(|f| f.ends_with(".script")));

    // A box too small for any patch, without refinement: the size cut fails, the export is blocked.
    std::fs::write(dir.path().join("g.ron"), graph(90.0, "(5.0, 5.0, 5.0)")).unwrap();
    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(files_below(&export).is_empty(), "left: {:?}", files_below(&export));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("of an earlier run from"), "the run says why the folder was cleared:\n{stdout}");
}
