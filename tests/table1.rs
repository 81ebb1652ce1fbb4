//! The paper's Table 1 row for the one-D6 Enneper surface (`enneper_d6.obj`, the SDQ tool
//! authors' own mesh, GPL-3.0: read from the shared data folder, skipped with a note when absent).

use std::process::Command;

#[path = "../nodes/tests/common/shared_data.rs"]
mod shared_data;

fn row(gamma: f64) -> Option<serde_json::Value> {
    let mesh = shared_data::shared_file("sdq/enneper_d6.obj")?.canonicalize().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let graph = format!(
        r#"Graph(
    version: 1,
    nodes: {{
        "mesh":    Import(path: {mesh:?}, fit_mm: 300.0),
        "topo":    TopologicalCut(mesh: "mesh"),
        "size":    SizeCut(partition: "topo"),
        "angle":   AngleCut(partition: "size", gamma_deg: {gamma:?}),
        "paths":   Paths(partition: "angle"),
        "offset":  Offset(paths: "paths"),
        "gaps":    Tolerance(shells: "offset"),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support"),
        "robot":   RobotExport(pieces: "ribs", dir: "out", formats: "assembly", model: "enneper"),
    }},
)
"#,
        mesh = mesh.to_string_lossy()
    );
    std::fs::write(dir.path().join("g.ron"), graph).unwrap();
    let out =
        Command::new(env!("CARGO_BIN_EXE_shellflow")).current_dir(dir.path()).args(["run", "g.ron"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    println!("{}", String::from_utf8_lossy(&out.stdout));
    Some(serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/stats.json")).unwrap()).unwrap())
}

#[test]
fn enneper_d6_at_300_mm_and_gamma_120_is_one_singularity_no_geometric_cut_and_three_pieces_a_side() {
    let Some(stats) = row(120.0) else { return };
    assert_eq!(stats["singularities"]["6"], 1);
    assert_eq!(stats["geometric_cuts"]["size"], 0);
    assert_eq!(stats["geometric_cuts"]["angle"], 0);
    assert_eq!((stats["pieces"]["U"].as_u64(), stats["pieces"]["V"].as_u64()), (Some(3), Some(3)));
    let a_max = &stats["max_angle_variation_deg"];
    for side in ["U", "V"] {
        let a = a_max[side].as_f64().unwrap();
        assert!((90.0..=100.0).contains(&a), "A_max {side} = {a}: the paper's patches turn by about 95–97°");
    }
    assert!(stats["print_time_h"].as_f64().unwrap() > 0.0);
    let support = stats["support_share_pct"].as_f64().unwrap();
    assert!(support > 0.0 && support < 100.0);
}

#[test]
fn enneper_d6_at_gamma_90_is_split_by_the_angle_cut_and_the_row_counts_the_cuts() {
    let Some(stats) = row(90.0) else { return };
    let cuts = stats["geometric_cuts"]["angle"].as_u64().unwrap();
    assert!(cuts > 0, "{stats}");
    let pieces = stats["pieces"]["U"].as_u64().unwrap() + stats["pieces"]["V"].as_u64().unwrap();
    assert!(pieces > 6, "{stats}");
    for side in ["U", "V"] {
        assert!(stats["max_angle_variation_deg"][side].as_f64().unwrap() <= 90.0 + 1e-9);
    }
}
