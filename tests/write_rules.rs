//! Where a graph may write, as `shellflow check` (and so every command) enforces it: never onto
//! the graph file or a file the graph reads, one writer per path (a `save:` inside a
//! RobotExport folder included), nothing outside the graph's folder without
//! `allow_outside: true` or `--allow-outside`; and `compare` over `--set` values gives each
//! variant its own output folder.

use std::path::Path;
use std::process::{Command, Output};

fn shellflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shellflow")).current_dir(dir).args(args).output().expect("run shellflow")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn graph(nodes: &str) -> String {
    format!("Graph(\n    version: 1,\n    nodes: {{\n{nodes}\n    }},\n)\n")
}

/// Writes `g.ron` and checks it; returns the exit code and stderr.
fn check(nodes: &str, extra: &[&str]) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    check_in(dir.path(), &graph(nodes), extra)
}

fn check_in(dir: &Path, text: &str, extra: &[&str]) -> (Option<i32>, String) {
    std::fs::write(dir.join("g.ron"), text).unwrap();
    let mut args = vec!["check", "g.ron"];
    args.extend(extra);
    let out = shellflow(dir, &args);
    (out.status.code(), stderr(&out))
}

#[test]
fn a_save_onto_the_graph_file_itself_is_refused() {
    let (code, err) = check(r#"        "a": Constant(value: 1.0, save: "g.ron"),"#, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(
            "g.ron:4:41: error[writes-input] in node \"a\": `save: \"g.ron\"` would write onto the graph file itself"
        ),
        "{err}"
    );
    // Spelled another way, it is the same file.
    let (code, err) = check(r#"        "a": Constant(value: 1.0, save: "./out/../g.ron"),"#, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("error[writes-input]"), "{err}");
}

#[test]
fn a_save_onto_a_file_the_graph_reads_is_refused() {
    let (code, err) = check(
        r#"        "mesh": Import(path: "in/mesh.obj"),
        "fine": Refine(mesh: "mesh", save: "in/mesh.obj"),"#,
        &[],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("g.ron:5:44: error[writes-input] in node \"fine\""), "{err}");
    assert!(err.contains("which node \"mesh\" reads"), "{err}");
}

#[test]
fn two_writers_of_one_path_are_refused_at_the_second_naming_the_first() {
    let (code, err) = check(
        r#"        "a": Constant(value: 1.0, save: "out/n.txt"),
        "b": Constant(value: 2.0, save: "out/n.txt"),"#,
        &[],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("g.ron:5:41: error[two-writers] in node \"b\""), "{err}");
    assert!(err.contains("of node \"a\" (line 4, column 41)"), "{err}");
    assert_eq!(err.matches("error[").count(), 1, "one problem, reported once: {err}");
}

const CHAIN: &str = r#"        "surface": Enneper(order: 2, resolution: 6, SAVE),
        "topo":    TopologicalCut(mesh: "surface"),
        "paths":   Paths(partition: "topo"),
        "offset":  Offset(paths: "paths"),
        "orient":  Orient(shells: "offset"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support"),
        "robot":   RobotExport(pieces: "ribs", dir: "out/export"),"#;

#[test]
fn a_save_inside_a_robot_export_folder_is_a_second_writer() {
    let (code, err) = check(&CHAIN.replace("SAVE", r#"save: "out/export/U00/U00.obj""#), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("error[two-writers] in node \"robot\""), "{err}");
    assert!(
        err.contains("folder `out/export` (dir) overlaps `save: \"out/export/U00/U00.obj\"` of node \"surface\""),
        "{err}"
    );
    // Beside the folder is fine.
    let (code, err) = check(&CHAIN.replace("SAVE", r#"save: "out/surface.obj""#), &[]);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn an_export_folder_holding_the_graph_file_is_refused() {
    let (code, err) = check(&CHAIN.replace("SAVE", "u: First").replace("out/export", "."), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("error[writes-input] in node \"robot\": folder `.` (dir) holds the graph file"), "{err}");
}

#[test]
fn writing_outside_the_graphs_folder_needs_an_explicit_opt_in() {
    let outside = tempfile::tempdir().unwrap();
    let target = outside.path().join("x.txt");
    for save in ["../x.txt".to_string(), target.display().to_string()] {
        let nodes = format!("        \"a\": Constant(value: 1.0, save: {save:?}),");
        let (code, err) = check(&nodes, &[]);
        assert_eq!(code, Some(2), "{save}: {err}");
        assert!(err.contains("g.ron:4:41: error[outside-graph-folder] in node \"a\""), "{err}");
        assert!(err.contains("allow_outside: true"), "the hint names the opt-in: {err}");
        assert_eq!(check(&nodes, &["--allow-outside"]).0, Some(0), "{save} with --allow-outside");
        let dir = tempfile::tempdir().unwrap();
        let opted = graph(&nodes).replace("version: 1,", "version: 1,\n    allow_outside: true,");
        assert_eq!(check_in(dir.path(), &opted, &[]).0, Some(0), "{save} with allow_outside: true");
    }
}

#[test]
fn an_override_that_leads_outside_is_refused_naming_the_set() {
    let outside = tempfile::tempdir().unwrap();
    let set = format!("robot.dir={:?}", outside.path().join("export").display().to_string());
    let (code, err) = check(&CHAIN.replace("SAVE", "u: First"), &["--set", &set]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("g.ron: error[outside-graph-folder] in node \"robot\": --set robot.dir: folder"), "{err}");
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_out_of_the_graphs_folder_counts_as_outside() {
    let dir = tempfile::tempdir().unwrap();
    let elsewhere = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(elsewhere.path(), dir.path().join("out")).unwrap();
    let (code, err) = check_in(dir.path(), &graph(r#"        "a": Constant(value: 1.0, save: "out/n.txt"),"#), &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("error[outside-graph-folder]"), "{err}");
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
        "orient":  Orient(shells: "offset"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "out/export", formats: "urscript"),
    },
)
"#;

#[test]
fn compare_over_set_values_gives_each_variant_its_own_folder_and_lists_them() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("g.ron"), PIPELINE).unwrap();
    let out = shellflow(dir.path(), &["compare", "g.ron", "--set", "angle.gamma_deg=45,90"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let table = String::from_utf8_lossy(&out.stdout);
    for (gamma, name) in [("45", "g-angle.gamma_deg=45"), ("90", "g-angle.gamma_deg=90")] {
        let folder = dir.path().join("out/variants").join(name);
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(folder.join("export/manifest.json")).unwrap()).unwrap();
        assert_eq!(manifest["format"], "shellflow.export/1");
        assert!(folder.join("topo.partition.json").is_file(), "every written path moves, saves too");
        assert!(table.contains(&format!("- g angle.gamma_deg={gamma}: `out/variants/{name}/`")), "{table}");
        assert!(
            stderr(&out)
                .contains(&format!("its outputs are in {}", Path::new(".").join("out/variants").join(name).display())),
            "{}",
            stderr(&out)
        );
    }
    assert!(!dir.path().join("out/export").exists(), "no variant writes the graph's own paths");
    let count =
        |name: &str| std::fs::read_dir(dir.path().join("out/variants").join(name).join("export")).unwrap().count();
    assert_ne!(count("g-angle.gamma_deg=45"), count("g-angle.gamma_deg=90"), "the folders hold different exports");
}
