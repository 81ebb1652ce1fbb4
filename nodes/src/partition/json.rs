//! The `shellflow.partition/1` file of the design brief: what outside tools and tests read.
//!
//! All indices are 0-based into the input file as read: faces in file order (the mesh keeps
//! it), vertices by their file index (a welded vertex by its first occurrence, through the
//! mesh's vertex → file-vertex map). Strips are listed in print order, each as its faces in
//! order along the strip; cuts as undirected edges `[v0, v1]` with `v0 < v1`, sorted. Keys beyond
//! the contract: per patch `closed` (per strip) and `unsupported` (faces); per side `seams`
//! (how many); `shared_edges` and `d2_overlaps` (the bounded overlaps of the two sides' cuts).
//!
//! This module only writes; nothing reads the file back into a [`Partition`] (serde does that
//! for the internal encoding).

use serde_json::{json, Value};

use super::{Partition, SidePartition};
use crate::mesh::{Family, SdqMesh};

/// The value of the file's `format` key.
pub const PARTITION_FORMAT: &str = "shellflow.partition/1";

fn file_edge(mesh: &SdqMesh, e: u32) -> [u32; 2] {
    let [a, b] = mesh.edges[e as usize].map(|v| mesh.file_vertex(v));
    [a.min(b), a.max(b)]
}

fn file_edges(mesh: &SdqMesh, edges: &[u32]) -> Vec<[u32; 2]> {
    let mut out: Vec<[u32; 2]> = edges.iter().map(|&e| file_edge(mesh, e)).collect();
    out.sort_unstable();
    out
}

fn side_json(mesh: &SdqMesh, side: &SidePartition) -> Value {
    let patches: Vec<Value> = side
        .patches
        .iter()
        .map(|p| {
            json!({
                "faces": p.faces,
                "strips": p.strips.iter().map(|s| &s.faces).collect::<Vec<_>>(),
                "closed": p.strips.iter().map(|s| s.closed).collect::<Vec<_>>(),
                "unsupported": p.unsupported,
            })
        })
        .collect();
    json!({
        "cuts": file_edges(mesh, &side.cut),
        "patches": patches,
        "seams": side.seams.len(),
    })
}

/// The partition as a `shellflow.partition/1` JSON value.
pub fn to_partition_json(p: &Partition) -> Value {
    let mesh = &*p.mesh;
    let singularities: Vec<Value> = mesh
        .singularities
        .iter()
        .map(|s| json!({"vertex": mesh.file_vertex(s.vertex), "valence": s.valence}))
        .collect();
    let overlaps: Vec<Value> = p
        .d2_overlaps
        .iter()
        .map(|o| {
            json!({
                "vertex": mesh.file_vertex(o.vertex),
                "edges": file_edges(mesh, &o.shared_edges),
                "per_separatrix": {"U": o.per_separatrix[0], "V": o.per_separatrix[1]},
            })
        })
        .collect();
    json!({
        "format": PARTITION_FORMAT,
        "mesh": {"vertices": mesh.source_vertices, "faces": mesh.num_faces()},
        "singularities": singularities,
        "sides": {
            Family::U.name(): side_json(mesh, p.side(Family::U)),
            Family::V.name(): side_json(mesh, p.side(Family::V)),
        },
        "shared_edges": file_edges(mesh, &p.shared_edges),
        "d2_overlaps": overlaps,
    })
}

/// Writes [`to_partition_json`] to `w` (compact, one line, then a newline).
pub fn write_partition_json(p: &Partition, mut w: impl std::io::Write) -> std::io::Result<()> {
    serde_json::to_writer(&mut w, &to_partition_json(p))?;
    w.write_all(b"\n")
}
