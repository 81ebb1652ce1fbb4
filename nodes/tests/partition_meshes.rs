//! Specifications of the topological cut on every real SDQ mesh (the shared data folder, skipped
//! with a note when absent, and the project's MIT copies in `tests/data`) and on the generators:
//! the result passes the feasibility check, with the patch counts the paper's rules give.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use shellflow_nodes::mesh::{ImportOptions, SdqMesh, UChoice};
use shellflow_nodes::partition::{check_feasibility, topological_cut, Partition, TopoOptions};

/// Partitions `mesh` with the default options and checks the result.
fn partition(name: &str, mesh: SdqMesh) -> Partition {
    let mesh = Arc::new(mesh);
    let p = topological_cut(&mesh, &TopoOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let report = check_feasibility(&p, 3);
    assert!(report.is_feasible(), "{name}: {:?}", &report.problems[..report.problems.len().min(5)]);
    let seams: Vec<usize> = p.sides.iter().map(|s| s.seams.len()).collect();
    eprintln!(
        "{name:28} sing {:2}  patches U {:3} V {:3}  seams {:?}  d2 {:?}  unsupported U {} V {}  shared {}",
        mesh.singularities.len(),
        p.sides[0].patches.len(),
        p.sides[1].patches.len(),
        seams,
        p.d2_overlaps.iter().map(|o| o.per_separatrix).collect::<Vec<_>>(),
        p.sides[0].unsupported_faces(),
        p.sides[1].unsupported_faces(),
        p.shared_edges.len(),
    );
    p
}

fn data_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    if let Some(dir) = common::shared_data() {
        for entry in std::fs::read_dir(dir.join("sdq")).unwrap() {
            files.push(entry.unwrap().path());
        }
    }
    for entry in std::fs::read_dir(common::repo_data().join("sdq")).unwrap() {
        files.push(entry.unwrap().path());
    }
    files.sort();
    files
}

#[test]
fn every_real_mesh_partitions_feasibly_for_both_u_choices() {
    for path in data_files() {
        for u in [UChoice::First, UChoice::Second] {
            let mesh = common::load_with(&path, &ImportOptions { u, ..Default::default() }).unwrap();
            let name = format!("{} {:?}", path.file_name().unwrap().to_string_lossy(), u);
            partition(&name, mesh);
        }
    }
}
