//! Refining a blocked partition: one step of quad midpoint subdivision of the whole mesh
//! ([`crate::generate::refine`], which keeps the U family), with every cut edge mapped to its two
//! child edges.
//!
//! Mapping the partition, rather than rerunning the topological cut on the finer mesh, is what
//! keeps the result correct and simple: every child of a patch's face lies in the same patch,
//! every strip becomes two strips stacked in the same order, a closed strip stays closed, a
//! separatrix stays a straight line of child edges, so the mapped partition is exactly as
//! feasible as the original and every geometric cut made so far stays valid. The only change
//! is in units: a D2 overlap of `d_q` edges becomes `2 d_q` child edges (the same length in
//! millimetres). Rerunning the topological cut instead would move the D2 cuts C_U/C_V to `d_q`
//! finer edges and throw away the cuts already made.
//!
//! Vertices the refinement adds have no file index; they are numbered after the file's
//! (`source_vertices`, `source_vertices + 1`, …) so `partition.json` can still name them. This
//! module does not decide when to refine.

use std::sync::Arc;

use super::work::Work;
use super::MeshArc;
use crate::mesh::{BuildOptions, RawMesh, SdqMesh};
use crate::partition::{Partition, PartitionError};

/// Old edge → its two child edges in `fine`, the refinement of `old` by `generate::refine`
/// (sub-face `4f + k` starts at corner `k` of face `f` and runs along its edge `k`, so the first
/// half of half-edge `4f + k` is half-edge 0 of sub-face `4f + k`, and its second half is
/// half-edge 3 of sub-face `4f + (k + 1) % 4`).
fn child_edges(old: &SdqMesh, fine: &SdqMesh) -> Result<Vec<[u32; 2]>, String> {
    let mut map = Vec::with_capacity(old.num_edges());
    for e in 0..old.num_edges() as u32 {
        let (h, _) = old.edge_half_edges(e);
        let (f, k) = (h / 4, h % 4);
        let first = 4 * (4 * f + k);
        let second = 4 * (4 * f + (k + 1) % 4) + 3;
        let (a, b) = (old.origin(h), old.target(h));
        if fine.origin(first) != a || fine.target(second) != b || fine.target(first) != fine.origin(second) {
            return Err(format!("edge {e}: the refined mesh does not follow the subdivision numbering"));
        }
        let children = [fine.edge(first), fine.edge(second)];
        let family = old.edge_family[e as usize];
        if children.iter().any(|&c| fine.edge_family[c as usize] != family) {
            return Err(format!("edge {e}: the refined mesh swapped the colours (U choice not kept)"));
        }
        map.push(children);
    }
    Ok(map)
}

impl Work {
    /// Refines the whole mesh once and maps both sides' cuts and this stage's added edges.
    pub fn refine(&mut self) -> Result<(), String> {
        let old = self.mesh.clone();
        let raw = RawMesh { positions: old.positions.clone(), faces: old.faces.iter().map(|f| f.to_vec()).collect() };
        let fine = crate::generate::refine(&raw).map_err(|e| e.to_string())?;
        let mut fine = SdqMesh::build(fine, &BuildOptions { u: old.u }).map_err(|e| e.to_string())?;
        let (nv_old, nv) = (old.num_vertices(), fine.num_vertices());
        fine.vertex_source = (0..nv)
            .map(|v| if v < nv_old { old.vertex_source[v] } else { (old.source_vertices + v - nv_old) as u32 })
            .collect();
        fine.source_vertices = old.source_vertices + (nv - nv_old);
        let map = child_edges(&old, &fine)?;
        let mut cut = [vec![false; fine.num_edges()], vec![false; fine.num_edges()]];
        for (new, old) in cut.iter_mut().zip(&self.cut) {
            for (e, &c) in old.iter().enumerate() {
                if c {
                    for x in map[e] {
                        new[x as usize] = true;
                    }
                }
            }
        }
        for added in self.added.iter_mut() {
            *added = added.iter().flat_map(|&e| map[e as usize]).collect();
        }
        self.edge_maps.push(map);
        self.reset_mesh(Arc::new(fine), cut);
        Ok(())
    }
}

/// `edges` of the input mesh mapped through every refinement, sorted.
fn map_edges(maps: &[Vec<[u32; 2]>], edges: &[u32]) -> Vec<u32> {
    let mut cur = edges.to_vec();
    for map in maps {
        cur = cur.iter().flat_map(|&e| map[e as usize]).collect();
    }
    cur.sort_unstable();
    cur
}

/// The input partition on the refined `mesh`: its cuts mapped, patches re-derived, seams, D2
/// overlaps and shared-edge reports mapped (vertex numbers are kept by refinement).
pub(crate) fn map_partition(
    input: &Partition,
    mesh: &MeshArc,
    maps: &[Vec<[u32; 2]>],
) -> Result<Partition, PartitionError> {
    let cuts = [0, 1].map(|k| map_edges(maps, &input.sides[k].cut));
    let mut p = Partition::from_cuts(mesh, cuts)?;
    let factor = 1u32 << maps.len();
    for k in 0..2 {
        p.sides[k].seams = input.sides[k]
            .seams
            .iter()
            .map(|s| crate::partition::Seam { edges: map_edges(maps, &s.edges), reason: s.reason })
            .collect();
    }
    p.d2_overlaps = input
        .d2_overlaps
        .iter()
        .map(|o| crate::partition::D2Overlap {
            vertex: o.vertex,
            shared_edges: map_edges(maps, &o.shared_edges),
            per_separatrix: o.per_separatrix.map(|n| n * factor),
        })
        .collect();
    p.shared_edges_report = input
        .shared_edges_report
        .iter()
        .flat_map(|s| {
            map_edges(maps, &[s.edge]).into_iter().map(|edge| crate::partition::SharedEdge { edge, origins: s.origins })
        })
        .collect();
    p.shared_edges_report.sort_by_key(|s| s.edge);
    Ok(p)
}
