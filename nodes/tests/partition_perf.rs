//! Timing of the topological cut, the feasibility check and the JSON on refined Enneper
//! surfaces of ~100k and ~1M quads. Ignored by default (a measurement, not a check of
//! behaviour); run it in release mode:
//! `cargo test --release -p shellflow-nodes --test partition_perf -- --ignored --nocapture`.
//! It asserts only what must hold at any size (3 + 3 patches, feasible) and that the cut grows
//! no worse than linearly between the two sizes (with a generous factor for noise).

mod common;

use std::sync::Arc;

use common::best;

use shellflow_nodes::generate::{enneper, refine, torus};
use shellflow_nodes::mesh::{BuildOptions, SdqMesh};
use shellflow_nodes::partition::{check_feasibility, to_partition_json, topological_cut, TopoOptions};

/// The order-2 Enneper surface (one D6) at `resolution` (6 r² quads), refined `times` times.
fn refined_enneper(resolution: u32, times: u32) -> Arc<SdqMesh> {
    let mut raw = enneper(2, 300.0, resolution).unwrap();
    for _ in 0..times {
        raw = refine(&raw).unwrap();
    }
    Arc::new(SdqMesh::build(raw, &BuildOptions::default()).unwrap())
}

#[test]
#[ignore = "a measurement; run with --release --ignored --nocapture"]
fn the_topological_cut_is_near_linear_up_to_a_million_quads() {
    let mut per_face = Vec::new();
    // 1,536 quads refined 3 times (98,304), and 1,014 refined 5 times (1,038,336).
    for (resolution, times) in [(16, 3), (13, 5)] {
        let mesh = refined_enneper(resolution, times);
        let n = mesh.num_faces();
        let (t_cut, p) = best(3, || topological_cut(&mesh, &TopoOptions::default()).unwrap());
        let (t_check, report) = best(3, || check_feasibility(&p, 3));
        let (t_json, json) = best(3, || serde_json::to_vec(&to_partition_json(&p)).unwrap());
        println!(
            "{n:>8} quads: topological_cut {:>8.1} ms, check_feasibility {:>8.1} ms, partition.json {:>8.1} ms ({:.1} MB)",
            t_cut.as_secs_f64() * 1e3,
            t_check.as_secs_f64() * 1e3,
            t_json.as_secs_f64() * 1e3,
            json.len() as f64 / 1e6
        );
        assert!(report.is_feasible(), "{:?}", report.first_problem());
        assert_eq!(p.patch_counts(), [3, 3]);
        per_face.push(t_cut.as_secs_f64() / n as f64);
    }
    assert!(per_face[1] < 4.0 * per_face[0], "time per quad grew from {:.3e} s to {:.3e} s", per_face[0], per_face[1]);
}

#[test]
#[ignore = "a measurement; run with --release --ignored --nocapture"]
fn a_million_quad_torus_gets_its_two_seams_in_linear_time() {
    let mut per_face = Vec::new();
    for n in [320, 1024] {
        let mesh = Arc::new(SdqMesh::build(torus(100.0, 35.0, n, n).unwrap(), &BuildOptions::default()).unwrap());
        let (t_cut, p) = best(3, || topological_cut(&mesh, &TopoOptions::default()).unwrap());
        let opts = TopoOptions { cut_closed_strips: true, ..Default::default() };
        let (t_open, q) = best(3, || topological_cut(&mesh, &opts).unwrap());
        println!(
            "torus {:>8} quads: topological_cut {:>8.1} ms (one seam per side), with cut_closed_strips {:>8.1} ms",
            mesh.num_faces(),
            t_cut.as_secs_f64() * 1e3,
            t_open.as_secs_f64() * 1e3
        );
        assert_eq!(p.patch_counts(), [1, 1]);
        assert!(check_feasibility(&q, 3).is_feasible());
        per_face.push(t_cut.as_secs_f64() / mesh.num_faces() as f64);
    }
    assert!(per_face[1] < 4.0 * per_face[0], "time per quad grew from {:.3e} s to {:.3e} s", per_face[0], per_face[1]);
}
