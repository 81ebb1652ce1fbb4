//! Timing of the topological cut, the feasibility check and the JSON on refined Enneper
//! surfaces of ~100k and ~1M quads. Ignored by default (a measurement, not a check of
//! behaviour); run it in release mode:
//! `cargo test --release -p shellflow-nodes --test partition_perf -- --ignored --nocapture`.
//! It asserts only what must hold at any size (3 + 3 patches, feasible) and that the cut grows
//! no worse than linearly between the two sizes (with a generous factor for noise).

use std::sync::Arc;
use std::time::{Duration, Instant};

use shellflow_nodes::generate::{enneper, refine};
use shellflow_nodes::mesh::{BuildOptions, SdqMesh};
use shellflow_nodes::partition::{check_feasibility, to_partition_json, topological_cut, TopoOptions};

fn best<T>(runs: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut best = Duration::MAX;
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed());
        last = Some(r);
    }
    (best, last.unwrap())
}

/// The order-2 Enneper surface (one D6) at resolution 13 (1,014 quads), refined `times` times.
fn refined_enneper(times: u32) -> Arc<SdqMesh> {
    let mut raw = enneper(2, 300.0, 13).unwrap();
    for _ in 0..times {
        raw = refine(&raw).unwrap();
    }
    Arc::new(SdqMesh::build(raw, &BuildOptions::default()).unwrap())
}

#[test]
#[ignore = "a measurement; run with --release --ignored --nocapture"]
fn the_topological_cut_is_near_linear_up_to_a_million_quads() {
    let mut per_face = Vec::new();
    for times in [3, 5] {
        let mesh = refined_enneper(times);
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
