//! The bodies of the fuzz targets: what each reader of user files does with a file's bytes.
//! Each returns (a value or an error, dropped here) for every input; a panic is a finding.
//!
//! Shared by the libFuzzer targets in `fuzz_targets/` (which add the memory bound of
//! `crate::bounded`) and by the workspace test `tests/fuzz_replay.rs` (which replays the seeds
//! and deterministic mutations of them under `cargo test`, without the memory bound). This
//! file names only the workspace's crates, so both builds can include it.

use std::path::Path;
use std::sync::{Arc, LazyLock};

use shellflow_engine::{load_str, Override, Registry};
use shellflow_nodes::generate::enneper;
use shellflow_nodes::mesh::{import, BuildOptions, ImportOptions, MeshFormat, SdqMesh};
use shellflow_nodes::partition::{check_feasibility, read_partition_json};

/// Bytes as an OBJ file through everything the `Import` node does (read, fit, weld, validate).
pub fn obj_import(data: &[u8]) {
    mesh_import(data, MeshFormat::Obj)
}

/// Bytes as an OFF file through everything the `Import` node does.
pub fn off_import(data: &[u8]) {
    mesh_import(data, MeshFormat::Off)
}

fn mesh_import(data: &[u8], format: MeshFormat) {
    let options = ImportOptions { fit_mm: Some(300.0), ..ImportOptions::default() };
    if let Err(e) = import(data, format, &options) {
        drop(e.to_string());
    }
}

static REGISTRY: LazyLock<Registry> = LazyLock::new(shellflow_nodes::registry);

/// A graph file's text, then `--set` overrides (one after each NUL byte), through `load_str`
/// with every node kind registered.
pub fn graph_load(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let mut parts = text.split('\0');
    let graph = parts.next().unwrap_or("");
    let overrides: Vec<Override> = parts.filter_map(|o| Override::parse(o).ok()).collect();
    match load_str(Path::new("fuzz.ron"), graph, &REGISTRY, &overrides) {
        Ok(graph) => drop(graph),
        Err(diagnostics) => drop(diagnostics.to_string()),
    }
}

static MESH: LazyLock<Arc<SdqMesh>> = LazyLock::new(|| {
    let raw = enneper(2, 300.0, 4).expect("the generator");
    Arc::new(SdqMesh::build(raw, &BuildOptions::default()).expect("an SDQ mesh"))
});

/// Bytes as a `partition.json` for a generated Enneper mesh (96 quads), then the feasibility
/// check when it reads: what the `ImportPartition` node does.
pub fn partition_json(data: &[u8]) {
    match read_partition_json(&MESH, data, 3) {
        Ok(p) => drop(check_feasibility(&p, 3)),
        Err(e) => drop(e.to_string()),
    }
}
