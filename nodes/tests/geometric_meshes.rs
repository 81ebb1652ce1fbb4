//! Every real SDQ mesh (the shared folder's when present, else the project's MIT copies) and
//! every generator, fitted to 300, 1,000 and 2,000 mm, through size cut (500 mm box) then angle
//! cut at γ = 45°, 60°, 90°, 120°, with both strategies: every piece inside the box along its
//! principal axes, A_max ≤ γ on every piece, the feasibility check passes, and no edge is cut on
//! both sides beyond the topological cut's bounded D2 overlaps. Prints the table of pieces per
//! side against the naive bounds (run with `--nocapture`). At 300 mm a subset of γ runs unless
//! `SHELLFLOW_FULL_MATRIX=1`.

mod geometric_support;

use geometric_support as gs;
use shellflow_nodes::geometric::{measure_partition, pca, Strategy};
use shellflow_nodes::partition::Partition;

const BOX_MM: f64 = 500.0;
const GAMMAS: [f64; 4] = [45.0, 60.0, 90.0, 120.0];
/// The γ values of the 300 mm run unless `SHELLFLOW_FULL_MATRIX=1`: at 300 mm the tilt cut
/// works hardest, and the whole matrix takes several minutes of CI's two cores.
const GAMMAS_300_SUBSET: [f64; 2] = [60.0, 90.0];

/// The γ values to run at `fit` mm: all of them, or at 300 mm the subset unless the full
/// matrix is asked for (said on the test run's output, past the harness's capture).
fn gammas(fit: f64) -> &'static [f64] {
    use std::io::Write;
    let full = std::env::var_os("SHELLFLOW_FULL_MATRIX").is_some_and(|v| v == "1");
    if fit == 300.0 && !full {
        let _ = writeln!(
            std::io::stderr(),
            "geometric_meshes: at 300 mm only γ = {GAMMAS_300_SUBSET:?} (SHELLFLOW_FULL_MATRIX=1 runs {GAMMAS:?})"
        );
        &GAMMAS_300_SUBSET
    } else {
        &GAMMAS
    }
}

/// Per side Σ over the topological patches of max over axes ⌈extent / box⌉, of ⌈A_max / γ⌉, and
/// of the larger of the two.
fn naive_bounds(topo: &Partition, gamma: f64) -> [[usize; 2]; 3] {
    let m = measure_partition(topo);
    let b = pca::sorted_box([BOX_MM; 3]);
    let ceil = |x: f64, y: f64| if pca::within(x, y) { 1 } else { (x / y).ceil() as usize };
    let mut out = [[0usize; 2]; 3];
    for k in 0..2 {
        for p in &m[k] {
            let s = (0..3).map(|i| ceil(p.extents_mm[i], b[i])).max().unwrap();
            let a = ceil(p.angle_variation_deg, gamma);
            out[0][k] += s;
            out[1][k] += a;
            out[2][k] += s.max(a);
        }
    }
    out
}

/// Per γ: pieces (U + V) of the paper rule and of greedy, and the three naive bounds.
#[derive(Clone, Copy, Default)]
struct Totals {
    paper: usize,
    greedy: usize,
    bound_size: usize,
    bound_angle: usize,
    bound_max: usize,
    greedy_used_paper_size: usize,
    refined: usize,
}

/// One table row per γ in `gammas` for one mesh at one size; checks every result.
fn run(source: &gs::Source, fit: f64, gammas: &[f64], totals: &mut [Totals]) -> Vec<String> {
    let name = source.name();
    let topo = gs::topo(source.mesh(fit));
    let mut rows = Vec::new();
    let mut sized = Vec::new();
    for strategy in [Strategy::Paper, Strategy::Greedy] {
        let (p, r) = shellflow_nodes::geometric::size_cut(&topo, &gs::size_opts(BOX_MM, strategy))
            .unwrap_or_else(|e| panic!("{name} {fit} mm {strategy:?}: {e}"));
        gs::assert_constraints(&format!("{name} {fit} mm size {strategy:?}"), &topo, &p, r.d_q_factor, BOX_MM, None);
        sized.push((p, r));
    }
    for (g, &gamma) in gammas.iter().enumerate() {
        let mut cells = Vec::new();
        let mut pieces = [0usize; 2];
        for (k, strategy) in [Strategy::Paper, Strategy::Greedy].into_iter().enumerate() {
            let (sp, sr) = &sized[k];
            let (p, ar) = shellflow_nodes::geometric::angle_cut(sp, &gs::angle_opts(gamma, BOX_MM, strategy))
                .unwrap_or_else(|e| panic!("{name} {fit} mm γ {gamma} {strategy:?}: {e}"));
            let what = format!("{name} {fit} mm γ {gamma}° {strategy:?}");
            gs::assert_constraints(&what, &topo, &p, sr.d_q_factor * ar.d_q_factor, BOX_MM, Some(gamma));
            let refined = sr.refinements.len() + ar.refinements.len();
            pieces[k] = ar.pieces[0] + ar.pieces[1];
            totals[g].refined += (refined > 0) as usize;
            cells.push(format!(
                "{:>3}+{:<3} {:>3}/{:<3}{}",
                ar.pieces[0],
                ar.pieces[1],
                sr.cuts[0] + sr.cuts[1],
                ar.cuts[0] + ar.cuts[1] + ar.size_recuts[0] + ar.size_recuts[1],
                if refined > 0 { format!(" r{refined}") } else { "   ".into() }
            ));
        }
        let [bs, ba, bb] = naive_bounds(&topo, gamma);
        totals[g].paper += pieces[0];
        totals[g].greedy += pieces[1];
        totals[g].bound_size += bs[0] + bs[1];
        totals[g].bound_angle += ba[0] + ba[1];
        totals[g].bound_max += bb[0] + bb[1];
        totals[g].greedy_used_paper_size += sized[1].1.used_paper_rule as usize;
        rows.push(format!(
            "{name:<20} {fit:>5} {gamma:>4} | {:>3}+{:<3} | {:>3}+{:<3} {:>3}+{:<3} {:>3}+{:<3} | {} | {}",
            topo.patch_counts()[0],
            topo.patch_counts()[1],
            bs[0],
            bs[1],
            ba[0],
            ba[1],
            bb[0],
            bb[1],
            cells[0],
            cells[1]
        ));
    }
    rows
}

fn header() -> String {
    format!(
        "{:<20} {:>5} {:>4} | {:^7} | {:^7} {:^7} {:^7} | {:^18} | {:^18}\n{:<20} {:>5} {:>4} | {:^7} | {:^7} {:^7} {:^7} | {:^18} | {:^18}",
        "mesh", "fit", "γ", "topo", "⌈e/b⌉", "⌈A/γ⌉", "max", "paper", "greedy",
        "", "mm", "°", "U+V", "U+V", "U+V", "U+V", "U+V  cuts size/angle", "U+V  cuts size/angle"
    )
}

fn run_all(fit: f64) {
    let mut rows = vec![header()];
    let gammas = gammas(fit);
    let mut totals = [Totals::default(); 4];
    let sources = gs::sources();
    for source in &sources {
        rows.extend(run(source, fit, gammas, &mut totals));
    }
    eprintln!("\n{}\n", rows.join("\n"));
    eprintln!("totals over {} meshes at {fit} mm (pieces U + V):", sources.len());
    eprintln!("| γ | naive ⌈e/b⌉ | naive ⌈A/γ⌉ | naive max | paper | greedy | greedy / paper | runs refined (of 2 per mesh) |");
    eprintln!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (g, t) in gammas.iter().zip(&totals) {
        eprintln!(
            "| {g} | {} | {} | {} | {} | {} | {:.2} | {} |",
            t.bound_size,
            t.bound_angle,
            t.bound_max,
            t.paper,
            t.greedy,
            t.greedy as f64 / t.paper as f64,
            t.refined
        );
    }
    eprintln!("greedy's size stage kept the paper rule's result on {} meshes", totals[0].greedy_used_paper_size);
}

#[test]
fn every_mesh_at_300_mm_meets_every_constraint_for_every_gamma_with_both_strategies() {
    run_all(300.0);
}

#[test]
fn every_mesh_at_1000_mm_meets_every_constraint_for_every_gamma_with_both_strategies() {
    run_all(1000.0);
}

#[test]
fn every_mesh_at_2000_mm_meets_every_constraint_for_every_gamma_with_both_strategies() {
    run_all(2000.0);
}

/// The small table of BENCHMARKS.md: every mesh at 1,000 mm, γ = 90°.
#[test]
fn the_table_of_pieces_against_the_naive_bounds_at_1000_mm_and_90_degrees() {
    let mut rows = vec![header()];
    let mut totals = [Totals::default(); 1];
    for source in gs::sources() {
        rows.extend(run(&source, 1000.0, &[90.0], &mut totals));
    }
    let t = totals[0];
    rows.push(format!(
        "total: naive ⌈e/b⌉ {}, ⌈A/γ⌉ {}, max {}; paper {}, greedy {}",
        t.bound_size, t.bound_angle, t.bound_max, t.paper, t.greedy
    ));
    eprintln!("\n{}\n", rows.join("\n"));
    assert!(t.greedy <= t.paper, "greedy {} > paper {}", t.greedy, t.paper);
}
