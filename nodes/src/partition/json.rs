//! The `shellflow.partition/1` file of the design brief: what outside tools and tests read.
//!
//! All indices are 0-based into the input file as read: faces in file order (the mesh keeps
//! it), vertices by their file index (a welded vertex by its first occurrence, through the
//! mesh's vertex → file-vertex map). Strips are listed in print order, each as its faces in
//! order along the strip; cuts as undirected edges `[v0, v1]` with `v0 < v1`, sorted. Keys beyond
//! the contract: per patch `closed` (per strip) and `unsupported` (faces); per side `seams`
//! (how many); `shared_edges` and `d2_overlaps` (the bounded overlaps of the two sides' cuts).
//!
//! [`read_partition_json`] reads such a file back for a given mesh (the `ImportPartition`
//! node: cuts made by hand or by another tool): the cuts are what is read, and the patches,
//! strips and print order are derived from them again ([`Partition::from_cuts`]), so a file whose
//! listed patches no longer match its cuts still reads as its cuts say. It checks that the file
//! is for this mesh and that every cut is an edge of it, and names the side, the cut and the
//! vertices when not; whether the partition is printable is `check_feasibility`'s business.
//! Reading allocates about as much as the cut lists take in the file (a few bytes per cut),
//! plus what the mesh's own size needs; nested values it does not use are skipped unread.

use std::sync::Arc;

use serde::de::IgnoredAny;
use serde_json::{json, Value};
use shellflow_engine::escape_controls;

use super::topo::d2_overlaps;
use super::{CutRecord, Partition, PartitionError, SidePartition};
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

/// Why a `partition.json` file cannot be read as a partition of a mesh.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PartitionFileError {
    #[error("line {line}, column {column}: {message}")]
    Json { line: usize, column: usize, message: String },
    #[error("the file's format is `{found}`, but a partition file is `{PARTITION_FORMAT}`")]
    Format { found: String },
    #[error(
        "the file partitions a mesh of {file_vertices} vertices and {file_faces} faces, but this mesh has \
         {vertices} vertices and {faces} faces (as read from its file)"
    )]
    OtherMesh { file_vertices: usize, file_faces: usize, vertices: usize, faces: usize },
    #[error(
        "side {side}, cut {index} ([{a}, {b}]): vertex {vertex} {}",
        if *vertex as usize >= *vertices { format!("does not exist (the mesh has {vertices} vertices, 0..{})", vertices.saturating_sub(1)) }
        else { "is not a vertex of the mesh (it is unused, or welded into an earlier one, which names it)".to_string() }
    )]
    NoSuchVertex { side: &'static str, index: usize, a: u32, b: u32, vertex: u32, vertices: usize },
    #[error("side {side}, cut {index} ([{a}, {b}]): vertices {a} and {b} are not joined by an edge of the mesh")]
    NotAnEdge { side: &'static str, index: usize, a: u32, b: u32 },
    #[error(transparent)]
    Partition(#[from] PartitionError),
}

/// What is read of the file: the format, the mesh's counts and each side's cuts; everything
/// else (patches, strips, singularities, …) is skipped.
#[derive(serde::Deserialize)]
struct FileDoc {
    format: String,
    mesh: MeshCounts,
    sides: FileSides,
}

#[derive(serde::Deserialize)]
struct MeshCounts {
    vertices: usize,
    faces: usize,
}

#[derive(serde::Deserialize)]
struct FileSides {
    #[serde(rename = "U")]
    u: FileSide,
    #[serde(rename = "V")]
    v: FileSide,
}

#[derive(serde::Deserialize)]
struct FileSide {
    cuts: Vec<[u32; 2]>,
    #[serde(default, rename = "patches")]
    _patches: IgnoredAny,
}

/// Reads a `shellflow.partition/1` file (its bytes) as a partition of `mesh`, with the D2
/// overlaps within `d_q` edges of each D2 vertex (the file does not say which bound it was
/// made with). See the module docs.
pub fn read_partition_json(mesh: &Arc<SdqMesh>, bytes: &[u8], d_q: u32) -> Result<Partition, PartitionFileError> {
    let doc: FileDoc = serde_json::from_slice(bytes).map_err(|e| {
        let (line, column) = (e.line(), e.column());
        let text = e.to_string();
        let message = text.strip_suffix(&format!(" at line {line} column {column}")).unwrap_or(&text);
        PartitionFileError::Json { line, column, message: escape_controls(message).into_owned() }
    })?;
    if doc.format != PARTITION_FORMAT {
        return Err(PartitionFileError::Format { found: escape_controls(&doc.format).into_owned() });
    }
    if doc.mesh.vertices != mesh.source_vertices || doc.mesh.faces != mesh.num_faces() {
        return Err(PartitionFileError::OtherMesh {
            file_vertices: doc.mesh.vertices,
            file_faces: doc.mesh.faces,
            vertices: mesh.source_vertices,
            faces: mesh.num_faces(),
        });
    }
    // File vertex → mesh vertex, for the vertices that name one (a welded vertex's first
    // occurrence).
    let mut compact = vec![u32::MAX; mesh.source_vertices];
    for (v, &file) in mesh.vertex_source.iter().enumerate() {
        if let Some(slot) = compact.get_mut(file as usize) {
            *slot = v as u32;
        }
    }
    let edges_of = |side: &'static str, cuts: &[[u32; 2]]| -> Result<Vec<u32>, PartitionFileError> {
        cuts.iter()
            .enumerate()
            .map(|(index, &[a, b])| {
                let vertex_of = |vertex: u32| {
                    compact.get(vertex as usize).copied().filter(|&v| v != u32::MAX).ok_or(
                        PartitionFileError::NoSuchVertex { side, index, a, b, vertex, vertices: mesh.source_vertices },
                    )
                };
                let (va, vb) = (vertex_of(a)?, vertex_of(b)?);
                mesh.edge_between(va, vb).ok_or(PartitionFileError::NotAnEdge { side, index, a, b })
            })
            .collect()
    };
    let cuts = [edges_of(Family::U.name(), &doc.sides.u.cuts)?, edges_of(Family::V.name(), &doc.sides.v.cuts)?];
    drop(doc);
    let mut p = Partition::from_cuts(mesh, cuts)?;
    p.d2_overlaps = d2_overlaps(mesh, &p.shared_edges, d_q);
    p.record = CutRecord { d_q, ..CutRecord::default() };
    Ok(p)
}
