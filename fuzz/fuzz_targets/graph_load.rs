//! A graph file and `--set` overrides through the loader with every node kind registered: the
//! input is the graph's text, then, after each NUL byte, one override `NODE.PARAM=VALUE`. It
//! gives a graph or diagnostics, never panics, and stays within 64 bytes of memory per byte of
//! input (plus the fixed allowance). Loading reads no files, so paths in the graph are inert.
#![no_main]

use std::path::Path;
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use shellflow_engine::{load_str, Override, Registry};

static REGISTRY: LazyLock<Registry> = LazyLock::new(shellflow_nodes::registry);

fuzz_target!(|data: &[u8]| {
    let registry = &*REGISTRY;
    let text = String::from_utf8_lossy(data);
    shellflow_fuzz::bounded(data.len(), 64, || {
        let mut parts = text.split('\0');
        let graph = parts.next().unwrap_or("");
        let overrides: Vec<Override> = parts.filter_map(|o| Override::parse(o).ok()).collect();
        match load_str(Path::new("fuzz.ron"), graph, registry, &overrides) {
            Ok(graph) => drop(graph),
            Err(diagnostics) => drop(diagnostics.to_string()),
        }
    });
});
