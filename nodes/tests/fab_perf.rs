//! Timing of the whole fabrication chain (paths → offset → tolerance → orient → support →
//! ribs) on Enneper D6 surfaces of about 10k, 100k and 1M quads, cut by the topological cut
//! (3 + 3 patches at every size) and scaled with the resolution so that every size has the same
//! quad size (about 6 mm, so three layers of 2 mm per strip): the work per quad is the same, and
//! the time should grow linearly. Opt-in, in release:
//!
//! `cargo test --release -p shellflow-nodes --test fab_perf -- --ignored --nocapture`
//!
//! `SHELLFLOW_FAB_PERF_SIZES=41,129` limits the resolutions (per sector side; faces = 6 r²).

mod fab_util;

use std::sync::Arc;
use std::time::Instant;

use fab_util::{perf_mesh, perf_sizes, Options};
use shellflow_nodes::fab::{self, Layout};
use shellflow_nodes::partition::{topological_cut, TopoOptions};

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64())
}

#[test]
#[ignore]
fn fabrication_chain_time_grows_linearly_with_the_quads() {
    let sizes = perf_sizes();
    let o = Options::default();
    println!("| quads | points | paths | offset | tolerance | orient | support | ribs | chain | per quad |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut per_quad = Vec::new();
    for r in sizes {
        let mesh = Arc::new(perf_mesh(r));
        let quads = mesh.num_faces();
        let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
        let layout = Layout::from_partition(&p);
        let (paths, t_paths) = time(|| fab::paths(&layout, &o.paths).unwrap());
        let (shells, t_offset) = time(|| fab::offset(&paths, &o.offset).unwrap());
        drop(paths);
        let (gaps, t_tol) = time(|| fab::tolerance(&shells, &o.tolerance).unwrap());
        drop(shells);
        let (oriented, t_orient) = time(|| fab::orient(&gaps, &o.orient).unwrap());
        drop(gaps);
        let (supported, t_support) = time(|| fab::support(&oriented, &o.support).unwrap());
        drop(oriented);
        let (done, t_ribs) = time(|| fab::ribs(&supported, &o.ribs).unwrap());
        let points: u64 = done.pieces.iter().map(|p| p.summary.points).sum();
        let total = t_paths + t_offset + t_tol + t_orient + t_support + t_ribs;
        per_quad.push(total / quads as f64);
        let ms = |t: f64| format!("{:.0} ms", t * 1e3);
        println!(
            "| {quads} | {points} | {} | {} | {} | {} | {} | {} | {} | {:.2} µs |",
            ms(t_paths),
            ms(t_offset),
            ms(t_tol),
            ms(t_orient),
            ms(t_support),
            ms(t_ribs),
            ms(total),
            total / quads as f64 * 1e6
        );
    }
    if per_quad.len() >= 2 {
        let ratio = per_quad.last().unwrap() / per_quad[0];
        println!("time per quad, largest / smallest: {ratio:.2}");
        assert!(ratio < 3.0, "fabrication time per quad grew {ratio:.1}× from the smallest to the largest mesh");
    }
}
