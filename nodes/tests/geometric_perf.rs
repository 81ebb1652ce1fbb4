//! Timing of the size and angle cuts on Enneper surfaces of about 10k, 100k and 1M quads (the
//! order-2 generator at resolutions 41, 129 and 408: 6 r² quads), both strategies. Ignored by
//! default; run in release:
//!
//! ```text
//! cargo test --release -p shellflow-nodes --test geometric_perf -- --ignored --nocapture
//! ```
//!
//! Size cut at 1,000 mm (a 500 mm box: every topological patch is cut), angle cut at 300 mm with
//! γ = 45° (every patch is cut). `SHELLFLOW_PERF_MAX_R` caps the resolution (default 408).

mod geometric_support;

use std::time::Instant;

use geometric_support as gs;
use shellflow_nodes::generate;
use shellflow_nodes::geometric::{angle_cut, size_cut, AngleOptions, Strategy};

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64())
}

#[test]
#[ignore = "timing; run in release with --ignored --nocapture"]
fn size_and_angle_cut_timings_on_10k_100k_1m_quads() {
    let max_r: u32 = std::env::var("SHELLFLOW_PERF_MAX_R").ok().and_then(|s| s.parse().ok()).unwrap_or(408);
    eprintln!(
        "| quads | build + topo cut s | size paper s | size greedy s | pieces paper / greedy | angle paper s | angle greedy s | pieces paper / greedy |"
    );
    eprintln!("|---:|---:|---:|---:|---|---:|---:|---|");
    for r in [41u32, 129, 408].into_iter().filter(|&r| r <= max_r) {
        let raw = generate::enneper(2, 1.0, r).unwrap();
        let big = gs::topo(gs::build_fit(raw.clone(), 1000.0));
        let small = gs::topo(gs::build_fit(raw, 300.0));
        let ((), t_topo) = time(|| {
            gs::topo(gs::build_fit(generate::enneper(2, 1.0, r).unwrap(), 1000.0));
        });
        let mut cells = Vec::new();
        let mut pieces = Vec::new();
        for strategy in [Strategy::Paper, Strategy::Greedy] {
            let ((_, rep), t) = time(|| size_cut(&big, &gs::size_opts(500.0, strategy)).unwrap());
            cells.push(format!("{t:.3}"));
            pieces.push(format!("{}+{}", rep.pieces[0], rep.pieces[1]));
        }
        let size_pieces = pieces.join(" / ");
        pieces.clear();
        let mut acells = Vec::new();
        for strategy in [Strategy::Paper, Strategy::Greedy] {
            let opts = AngleOptions { gamma_deg: 45.0, strategy, ..Default::default() };
            let ((_, rep), t) = time(|| angle_cut(&small, &opts).unwrap());
            acells.push(format!("{t:.3}"));
            pieces.push(format!("{}+{}", rep.pieces[0], rep.pieces[1]));
        }
        eprintln!(
            "| {} | {t_topo:.3} | {} | {} | {size_pieces} | {} | {} | {} |",
            big.mesh.num_faces(),
            cells[0],
            cells[1],
            acells[0],
            acells[1],
            pieces.join(" / ")
        );
    }
}
