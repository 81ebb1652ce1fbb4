//! Timing of the viewer's scenes (`viewdata`): building the scene of a mesh, of its partition
//! and of its finished pieces, and encoding each as JSON and packed (what the page loads), on the Enneper D6
//! surfaces of the fabrication benchmark (about 10k, 100k and 1M quads, quads of about 6 mm, so
//! the work per quad is the same at every size). Opt-in, in release:
//!
//! `cargo test --release -p shellflow-nodes --test viewdata_perf -- --ignored --nocapture`
//!
//! `SHELLFLOW_FAB_PERF_SIZES=41,129` limits the resolutions (per sector side; faces = 6 r²).

mod fab_util;

use std::sync::Arc;
use std::time::Instant;

use fab_util::{perf_mesh, perf_sizes, run_layout, Options};
use shellflow_engine::Value;
use shellflow_nodes::fab::Layout;
use shellflow_nodes::partition::{topological_cut, TopoOptions};
use shellflow_nodes::viewdata::{encode_json, encode_packed, scene_of};

/// Seconds to build the scene of `value`, to encode it as JSON and packed, and both sizes in MB.
fn measure(value: &Value) -> [f64; 5] {
    let t = Instant::now();
    let scene = scene_of(value).expect("a viewable value");
    let built = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let json = encode_json(&scene).len();
    let t_json = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let packed = encode_packed(&scene).len();
    [built, t_json, t.elapsed().as_secs_f64(), json as f64 / 1e6, packed as f64 / 1e6]
}

#[test]
#[ignore]
fn scene_time_grows_linearly_with_the_quads() {
    let sizes = perf_sizes();
    println!(
        "| quads | print points | output | build | JSON | JSON MB | packed | packed MB | build + packed per quad |"
    );
    println!("|---:|---:|---|---:|---:|---:|---:|---:|---:|");
    for r in sizes {
        let mesh = Arc::new(perf_mesh(r));
        let quads = mesh.num_faces();
        let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
        let chain = run_layout(Layout::from_partition(&p), &Options::default()).unwrap();
        let points: u64 = chain.fab.pieces.iter().map(|p| p.summary.points).sum();
        let values = [
            ("Mesh", Value::new((*mesh).clone()).unwrap()),
            ("Partition", Value::new(p.clone()).unwrap()),
            ("Pieces", Value::new(chain.fab.clone()).unwrap()),
        ];
        drop(chain);
        for (name, value) in values {
            let [built, t_json, t_packed, json_mb, packed_mb] = measure(&value);
            let ms = |t: f64| format!("{:.0} ms", t * 1e3);
            println!(
                "| {quads} | {points} | {name} | {} | {} | {json_mb:.1} | {} | {packed_mb:.1} | {:.2} µs |",
                ms(built),
                ms(t_json),
                ms(t_packed),
                (built + t_packed) / quads as f64 * 1e6
            );
        }
    }
}
