//! What a kind would refuse at run time is refused by `check`, at the value's position: each
//! parameter's range is declared once (and shown by `shellflow nodes`), and rules over several
//! parameters are the very checks the generators and stages apply when they run.

use std::path::Path;
use std::process::{Command, Output};

fn shellflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shellflow")).current_dir(dir).args(args).output().expect("run shellflow")
}

/// Checks a graph of the one line `node` (at line 4); returns the exit code and stderr.
fn check(node: &str, extra: &[&str]) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let text = format!("Graph(\n    version: 1,\n    nodes: {{\n{node}\n    }},\n)\n");
    std::fs::write(dir.path().join("g.ron"), text).unwrap();
    let mut args = vec!["check", "g.ron"];
    args.extend(extra);
    let out = shellflow(dir.path(), &args);
    (out.status.code(), String::from_utf8_lossy(&out.stderr).to_string())
}

fn refused_at(node: &str, column: usize, words: &[&str]) {
    let (code, err) = check(node, &[]);
    assert_eq!(code, Some(2), "{node}\n{err}");
    assert!(err.contains(&format!("g.ron:4:{column}: error[")), "position {column}: {err}");
    for word in words {
        assert!(err.contains(word), "`{word}` missing: {err}");
    }
}

const MESH: &str = r#"        "m": Enneper(resolution: 2), "#;

#[test]
fn a_box_with_a_zero_or_negative_side_is_refused_where_it_is_written() {
    refused_at(
        &format!(
            "{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"s\": SizeCut(partition: \"t\", box_mm: (0.0, 500.0, 500.0)),"
        ),
        107,
        &[
            "error[mistyped-param] in node \"s\"",
            "`box_mm` must be a triple (x, y, z) of numbers > 0, found (0.0, 500.0, 500.0)",
        ],
    );
    refused_at(
        &format!(
            "{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"a\": AngleCut(partition: \"t\", box_mm: (400, -1, 400)),"
        ),
        108,
        &["in node \"a\"", "numbers > 0"],
    );
    let (code, err) = check(
        &format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"s\": SizeCut(partition: \"t\"),"),
        &["--set", "s.box_mm=(500, 500, 0)"],
    );
    assert_eq!(code, Some(2));
    assert!(err.contains("error[bad-override] in node \"s\": --set s.box_mm: parameter `box_mm` must be"), "{err}");
}

#[test]
fn an_enneper_resolution_the_generator_refuses_is_refused_at_check() {
    refused_at(
        r#"        "m": Enneper(resolution: 4096),"#,
        34,
        &["`resolution` must be an integer in 1..=2048, found 4096"],
    );
    // Each within its range, together too many faces for the generator: at the resolution.
    refused_at(
        r#"        "m": Enneper(order: 16, resolution: 2048),"#,
        45,
        &["error[invalid-param] in node \"m\"", "Enneper refuses this", "faces requested, at most 33554432 allowed"],
    );
    assert_eq!(check(r#"        "m": Enneper(order: 2, resolution: 2048),"#, &[]).0, Some(0), "within every bound");
    let nodes = String::from_utf8_lossy(&shellflow(Path::new("."), &["nodes"]).stdout).to_string();
    let enneper = nodes.split("\n\n").find(|k| k.starts_with("Enneper(")).unwrap();
    assert!(enneper.contains("an integer in 1..=2048"), "{enneper}");
    assert!(enneper.contains("checked together: at most 2^25 faces in all"), "{enneper}");
}

#[test]
fn other_generator_limits_are_refused_at_check() {
    refused_at(
        r#"        "m": Torus(major_radius_mm: 50.0, minor_radius_mm: 80.0),"#,
        60,
        &["error[invalid-param]", "`minor_radius_mm` must be less than major_radius_mm = 50"],
    );
    refused_at(
        r#"        "m": EllipsoidUmbilic(semi_axes: (1.0, 2.0, 3.0)),"#,
        42,
        &["error[invalid-param]", "strictly decreasing semi-axes"],
    );
    refused_at(
        r#"        "m": EllipsoidUmbilic(semi_axes: (3.0, 2.0, 0.0)),"#,
        42,
        &["error[mistyped-param]", "numbers > 0"],
    );
    refused_at(
        r#"        "m": Catenoid(waist_radius_mm: 10.0, height_mm: 500.0),"#,
        57,
        &["at most 40 × waist_radius_mm"],
    );
    refused_at(
        r#"        "m": Catenoid(segments_around: 2),"#,
        40,
        &["`segments_around` must be an integer in 3..=16384"],
    );
    refused_at(
        r#"        "m": Cylinder(sweep_deg: 360.0, segments_around: 2),"#,
        58,
        &["error[invalid-param]", "segments_around"],
    );
    refused_at(r#"        "m": HeightField(nx: 16384, ny: 16384),"#, 41, &["faces requested"]);
}

#[test]
fn fabrication_options_the_stages_refuse_are_refused_at_check() {
    let chain = |tail: &str| format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\"{tail}),");
    refused_at(
        &chain(", layer_height_mm: 1.0, max_layer_height_mm: 0.8"),
        114,
        &["error[invalid-param] in node \"p\"", "layer_height_mm"],
    );
    let offset = format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\"), \"o\": Offset(paths: \"p\", nozzle_mm: 2.5, thickness_mm: 3.0),");
    let (code, err) = check(&offset, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("error[invalid-param] in node \"o\"") && err.contains("at least 2 × nozzle"), "{err}");
    let tilt =
        format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"a\": AngleCut(partition: \"t\", max_tilt_deg: 90.0),");
    let (code, err) = check(&tilt, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("in node \"a\"") && err.contains("`max_tilt_deg` must be a number in 1..=89"), "{err}");
    let oriented = format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\"), \"o\": Offset(paths: \"p\"), \"r\": Orient(shells: \"o\"),");
    let support = format!("{oriented} \"s\": Support(pieces: \"r\", layer_height_mm: 50.0),");
    let (code, err) = check(&support, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("error[invalid-param] in node \"s\"") && err.contains("layer_height_mm"), "{err}");
}

#[test]
fn an_unknown_export_format_is_refused_at_check() {
    let graph = format!(
        "{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\"), \"o\": Offset(paths: \"p\"), \"r\": Orient(shells: \"o\"), \"s\": Support(pieces: \"r\"), \"b\": Ribs(pieces: \"s\"), \"x\": RobotExport(pieces: \"b\", formats: \"urscript,gcode\"),"
    );
    let (code, err) = check(&graph, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("error[invalid-param] in node \"x\"") && err.contains("unknown export format `gcode`"),
        "{err}"
    );
}

#[test]
fn a_bead_width_hatch_spacing_or_layer_height_below_what_a_printer_lays_is_refused_at_check() {
    let oriented = format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\"), \"o\": Offset(paths: \"p\"), \"r\": Orient(shells: \"o\"),");
    for (node, words) in [
        (format!("{oriented} \"s\": Support(pieces: \"r\", hatch_spacing_mm: 0.01),"), "`hatch_spacing_mm` must be a number ≥ 0.2, found 0.01"),
        (format!("{oriented} \"s\": Support(pieces: \"r\", hatch_spacing_mm: 0.001),"), "`hatch_spacing_mm` must be a number ≥ 0.2"),
        (format!("{oriented} \"s\": Support(pieces: \"r\", layer_height_mm: 0.001),"), "`layer_height_mm` must be a number ≥ 0.05"),
        (format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\", layer_height_mm: 0.01),"), "`layer_height_mm` must be a number ≥ 0.05"),
        (format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\", width_mm: 0.1),"), "`width_mm` must be a number ≥ 0.2"),
        (format!("{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\"), \"o\": Offset(paths: \"p\", nozzle_mm: 0.05),"), "`nozzle_mm` must be a number ≥ 0.2"),
    ] {
        let (code, err) = check(&node, &[]);
        assert_eq!(code, Some(2), "{node}\n{err}");
        assert!(err.contains("error[mistyped-param]") && err.contains(words), "`{words}` missing: {err}");
    }
    let nodes = String::from_utf8_lossy(&shellflow(Path::new("."), &["nodes"]).stdout).to_string();
    let support = nodes.split("\n\n").find(|k| k.starts_with("Support(")).unwrap();
    assert!(support.contains("hatch_spacing_mm") && support.contains("a number ≥ 0.2"), "{support}");
}

#[test]
fn shellflow_nodes_states_the_support_points_per_piece_past_which_support_fails() {
    let nodes = String::from_utf8_lossy(&shellflow(Path::new("."), &["nodes"]).stdout).to_string();
    let support = nodes.split("\n\n").find(|k| k.starts_with("Support(")).unwrap();
    let stated = format!("at most {} support points (moves) per piece", "2,000,000");
    assert!(support.contains(&format!("limit when it runs: {stated}")), "{support}");
    assert_eq!(shellflow_nodes::fab::MAX_SUPPORT_POINTS, 2_000_000, "the stated limit is the enforced one");
    let json: serde_json::Value =
        serde_json::from_slice(&shellflow(Path::new("."), &["nodes", "--json"]).stdout).unwrap();
    let kind = json.as_array().unwrap().iter().find(|k| k["kind"] == "Support").unwrap();
    assert!(kind["limits"][0].as_str().unwrap().contains(&stated), "{kind}");
}

#[test]
fn a_hatch_spacing_below_the_pieces_bead_width_fails_when_support_runs_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let graph = format!(
        "Graph(\n    version: 1,\n    nodes: {{\n{MESH}\"t\": TopologicalCut(mesh: \"m\"), \"p\": Paths(partition: \"t\"), \"o\": Offset(paths: \"p\", nozzle_mm: 2.5), \"r\": Orient(shells: \"o\"), \"s\": Support(pieces: \"r\", hatch_spacing_mm: 1.0),\n    }},\n)\n"
    );
    std::fs::write(dir.path().join("g.ron"), graph).unwrap();
    assert_eq!(shellflow(dir.path(), &["check", "g.ron"]).status.code(), Some(0), "legal at check");
    let out = shellflow(dir.path(), &["run", "g.ron", "--no-cache"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`hatch_spacing_mm` = 1 is below the bead width these pieces are printed with, 2.5 mm"),
        "{err}"
    );
}
