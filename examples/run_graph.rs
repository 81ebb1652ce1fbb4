//! Running a graph from Rust instead of the command line: load `graphs/enneper.ron` against the
//! shipped node kinds, run it with an in-memory cache, print which nodes ran and the Table 1 row,
//! then run it again to show that nothing reruns.
//!
//! `cargo run --release --example run_graph`

use std::path::Path;

use shellflow_engine::{load_file, Cache, Engine, RunOptions};

fn main() {
    let registry = shellflow_nodes::registry();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("graphs/enneper.ron");
    let graph = load_file(&path, &registry, &[]).unwrap_or_else(|d| panic!("{d}"));
    let engine = Engine::new(Cache::in_memory(1 << 30));
    let ribs = graph.index_of("ribs").expect("the graph has a ribs node");
    let (report, outputs) = engine.run_with_outputs(&graph, &RunOptions::default(), &[ribs]);
    println!("first run:  {}", report.summary());
    if let Some(stats) = outputs[0].as_ref().and_then(|v| shellflow_nodes::stats::of_value(v, "enneper")) {
        print!("{}", shellflow_nodes::stats::markdown_table(&[("enneper".to_string(), stats)]));
    }
    let again = engine.run(&graph, &RunOptions::default());
    println!("second run: {}", again.summary());
}
