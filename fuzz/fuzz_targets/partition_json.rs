//! A `partition.json` file's bytes read for a fixed mesh (a generated Enneper surface with one
//! D6) and, when it reads, checked for feasibility, as the `ImportPartition` node does: a
//! partition or an error, never a panic, and within 16 bytes of memory per byte of input (plus
//! the fixed allowance and what the mesh's size needs).
#![no_main]

use std::sync::{Arc, LazyLock};

use libfuzzer_sys::fuzz_target;
use shellflow_nodes::generate::enneper;
use shellflow_nodes::mesh::{BuildOptions, SdqMesh};
use shellflow_nodes::partition::{check_feasibility, read_partition_json};

static MESH: LazyLock<Arc<SdqMesh>> = LazyLock::new(|| {
    let raw = enneper(2, 300.0, 4).expect("the generator");
    Arc::new(SdqMesh::build(raw, &BuildOptions::default()).expect("an SDQ mesh"))
});

fuzz_target!(|data: &[u8]| {
    let mesh = &*MESH;
    shellflow_fuzz::bounded(data.len(), 16, || match read_partition_json(mesh, data, 3) {
        Ok(p) => drop(check_feasibility(&p, 3)),
        Err(e) => drop(e.to_string()),
    });
});
