//! Partitions of an SDQ mesh into printable patches, one partition per side (U, then V).
//!
//! A side's partition is fully determined by its set of cut edges: a **patch** is a set of faces
//! connected across edges that are not cut; a patch's **strips** are the maximal chains of its
//! faces through rungs (edges of the other family's colour) that are not cut; two strips are
//! **adjacent** when faces of them share a side edge (an edge of the side's own colour) that is
//! not cut. A patch is printable when its strips, in print order, form a simple path: strip `k`
//! adjacent to `k − 1` and `k + 1` only, no strip adjacent to itself. A face of strip `k ≥ 1`
//! with no neighbour in strip `k − 1` is **unsupported** (its path would be printed on air); the
//! first strip rests on the support and is not counted.
//!
//! - [`Partition::from_cuts`] derives patches, strips and print order from the cut sets. It is
//!   the common mechanism of every partitioning stage: the topological cut here, and the size
//!   and angle cuts that add cuts to a [`Partition`] ([`Partition::with_added_cuts`]).
//! - [`topological_cut`] cuts along the separatrices of the singularities (with the bounded
//!   overlap at D2 vertices of the paper's Section 4.1 and Fig. 4) and adds seams parallel to the
//!   strips until every patch is a simple stack.
//! - [`check_feasibility`] checks a partition independently of how it was made.
//! - [`to_partition_json`] writes the `shellflow.partition/1` contract of the design brief.
//! - [`side_scene`] draws a side's patches and cuts for looking at them.
//!
//! This module does not do geometric partitioning (size, angle), paths, or anything about
//! fabrication geometry; it never edits the mesh.

mod check;
mod derive;
mod json;
mod render;
mod topo;
mod trace;

use std::sync::Arc;

use crate::mesh::{Family, SdqMesh};

pub use check::{check_feasibility, FeasibilityReport, Problem, ProblemKind, UnsupportedFaces};
pub use json::{to_partition_json, write_partition_json, PARTITION_FORMAT};
pub use render::side_scene;
pub use topo::{topological_cut, TopoError, TopoOptions};

/// Both sides' partitions of one mesh.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Partition {
    /// The mesh partitioned.
    #[serde(with = "arc_mesh")]
    pub mesh: Arc<SdqMesh>,
    /// Side U (printed along U strips), then side V.
    pub sides: [SidePartition; 2],
    /// Edges cut on both sides, sorted.
    pub shared_edges: Vec<u32>,
    /// Per D2 vertex (sorted by vertex), the shared edges of its bounded overlap.
    pub d2_overlaps: Vec<D2Overlap>,
    /// The shared edges outside every D2 overlap, each with what cut it on each side: places
    /// where the mesh left no other choice. Empty on every mesh tried so far.
    pub shared_edges_report: Vec<SharedEdge>,
    /// What the partitioning stages did so far (set by the node kinds): the `d_q` the overlaps
    /// are bounded by, and the geometric cuts, for `stats.json`.
    #[serde(default)]
    pub record: CutRecord,
}

/// The history of a partition across the stages that made it, as the paper's Table 1 counts it.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CutRecord {
    /// D2 overlap bound in edges of this partition's mesh (0: not recorded).
    pub d_q: u32,
    /// Size cuts per side (U, V).
    pub size_cuts: [u32; 2],
    /// Angle cuts per side (U, V).
    pub angle_cuts: [u32; 2],
    /// Global refinements made because a bound could not be met otherwise.
    pub refinements: u32,
    /// Largest angle variation A_max over the patches of each side, degrees (after the angle cut).
    pub max_angle_variation_deg: Option<[f64; 2]>,
    /// Largest PCA extent of any patch, mm (after a size or angle cut).
    pub largest_extent_mm: Option<f64>,
    /// Tilt cuts per side (U, V): cuts made so that every piece's print directions fit the tilt
    /// bound (counted apart from the paper's geometric cuts).
    #[serde(default)]
    pub tilt_cuts: [u32; 2],
    /// The tilt bound the patches were cut to, degrees (`None` when no tilt cut ran).
    #[serde(default)]
    pub max_tilt_deg: Option<f64>,
    /// Per side, per patch (the partition's patch order): the axis to print it with and its
    /// largest tilt from that axis, as the tilt cut left it.
    #[serde(default)]
    pub orientations: [Vec<PatchOrientation>; 2],
}

/// How a patch is to be oriented for printing: `up` (unit, mesh coordinates) becomes the
/// vertical, and no print direction of its walls is farther than `tilt_deg` from it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PatchOrientation {
    /// The patch's lowest face and its number of faces, to tell whether a piece is still this
    /// patch (a later cut stage may have changed it).
    pub first_face: u32,
    pub faces: u32,
    pub up: [f64; 3],
    pub tilt_deg: f64,
}

/// One side's partition.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SidePartition {
    /// The strip family this side is printed along.
    pub family: Family,
    /// Cut edge ids, sorted, no repeats.
    pub cut: Vec<u32>,
    /// For each face, the index of its patch in `patches`.
    pub face_patch: Vec<u32>,
    /// Patches, ordered by their lowest face.
    pub patches: Vec<Patch>,
    /// The seams the stage that made this partition added to make patches printable (a record
    /// of why some cuts exist; their edges are in `cut` too).
    pub seams: Vec<Seam>,
}

/// A connected set of faces of one side whose strips stack in one sequence.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Patch {
    /// Its faces, sorted.
    pub faces: Vec<u32>,
    /// Its strips in print order, first printed first.
    pub strips: Vec<PatchStrip>,
    /// Faces of strip `k ≥ 1` with no neighbour (across a side edge that is not cut) in strip
    /// `k − 1`, sorted.
    pub unsupported: Vec<u32>,
}

/// A maximal chain of a patch's faces through rungs that are not cut.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PatchStrip {
    /// Faces in order along the strip (in the direction of the mesh strip it is part of).
    pub faces: Vec<u32>,
    /// Whether the last face joins the first (a ring, printed as a closed path).
    pub closed: bool,
}

/// The edges shared by both sides' cuts around one D2 vertex.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct D2Overlap {
    /// The D2 vertex (compact numbering).
    pub vertex: u32,
    /// The shared edges within `d_q` edges of the vertex along its two separatrices, sorted.
    pub shared_edges: Vec<u32>,
    /// How many of them lie on its U separatrix and on its V separatrix (each at most `d_q`).
    pub per_separatrix: [u32; 2],
}

/// An edge cut on both sides outside the D2 overlaps, and why each side cut it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SharedEdge {
    pub edge: u32,
    /// What cut it on side U, then on side V.
    pub origins: [CutOrigin; 2],
}

/// What made a cut edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CutOrigin {
    /// A separatrix of the side's colour from this singular vertex.
    Separatrix { vertex: u32 },
    /// The first `d_q` edges of the transversal separatrix of this D2 vertex.
    D2Transversal { vertex: u32 },
    /// The cut C_U / C_V perpendicular to this D2's transversal separatrix at distance `d_q`.
    D2Perpendicular { vertex: u32 },
    /// A seam parallel to the strips, added to make a patch a simple stack.
    Seam,
    /// A rung cut opening a closed strip (`TopoOptions::cut_closed_strips`).
    ClosedStrip,
    /// Given to [`Partition::from_cuts`] by the caller.
    Given,
}

/// A cut parallel to the strips, added between two adjacent strips (or along a strip adjacent to
/// itself) to make a patch printable.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Seam {
    /// Its edges (side edges shared by the two strips), sorted.
    pub edges: Vec<u32>,
    pub reason: SeamReason,
}

/// Why a seam was added.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SeamReason {
    /// The strips' adjacency closed a cycle (a cyclic stack: tubes, annuli, handles).
    Cycle,
    /// A strip had more than two neighbours (a branching stack).
    Branch,
    /// A strip was adjacent to itself.
    SelfAdjacent,
    /// A closed strip was opened by a rung cut (`TopoOptions::cut_closed_strips`).
    ClosedStrip,
}

/// Why cut sets could not be turned into a partition.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PartitionError {
    #[error("side {side:?}: cut edge {edge} does not exist (the mesh has {edges} edges)")]
    EdgeOutOfRange { side: Family, edge: u32, edges: usize },
}

impl Partition {
    /// Derives both sides' patches, their strips and print order from the cut edge sets (side U,
    /// then side V; any order, repeats allowed). Never fails on an infeasible result (a patch
    /// whose strips do not stack in a path gets a best-effort order; [`check_feasibility`] says
    /// what is wrong); only on edges that do not exist. `d2_overlaps` and
    /// `shared_edges_report` are left empty: the stage that made the cuts knows why edges are
    /// shared, this function does not.
    pub fn from_cuts(mesh: &Arc<SdqMesh>, cuts: [Vec<u32>; 2]) -> Result<Partition, PartitionError> {
        let [cu, cv] = cuts;
        let masks = [cut_mask(mesh, Family::U, &cu)?, cut_mask(mesh, Family::V, &cv)?];
        let analyses = Family::BOTH.map(|family| derive::analyse(mesh, family, &masks[family.index()], None));
        Ok(Partition::assemble(mesh, analyses, &masks, [Vec::new(), Vec::new()]))
    }

    /// The partition made of both sides' analyses (derived from `masks`), with the seams that
    /// made them; no D2 overlaps or shared-edge reports yet. The one place partitions are built.
    pub(crate) fn assemble(
        mesh: &Arc<SdqMesh>,
        analyses: [derive::Analysis; 2],
        masks: &[Vec<bool>; 2],
        seams: [Vec<Seam>; 2],
    ) -> Partition {
        let [au, av] = analyses;
        let [su, sv] = seams;
        let sides = [au.into_side(&masks[0], su), av.into_side(&masks[1], sv)];
        let shared_edges =
            (0..mesh.num_edges() as u32).filter(|&e| masks[0][e as usize] && masks[1][e as usize]).collect();
        Partition {
            mesh: mesh.clone(),
            sides,
            shared_edges,
            d2_overlaps: Vec::new(),
            shared_edges_report: Vec::new(),
            record: CutRecord::default(),
        }
    }

    /// This partition with more cut edges on each side (side U, then V), re-derived with
    /// [`Partition::from_cuts`]. The seams, D2 overlaps and shared-edge reports are kept for the
    /// edges still shared; an edge that becomes shared through the new cuts is reported with
    /// [`CutOrigin::Given`] for the side(s) that added it.
    pub fn with_added_cuts(&self, added: [&[u32]; 2]) -> Result<Partition, PartitionError> {
        let mut cuts: [Vec<u32>; 2] = [self.sides[0].cut.clone(), self.sides[1].cut.clone()];
        for (k, add) in added.iter().enumerate() {
            cuts[k].extend_from_slice(add);
        }
        let mut p = Partition::from_cuts(&self.mesh, cuts)?;
        for k in 0..2 {
            p.sides[k].seams = self.sides[k].seams.clone();
        }
        p.d2_overlaps = self.d2_overlaps.clone();
        p.record = self.record.clone();
        let in_overlap: Vec<u32> = {
            let mut v: Vec<u32> = self.d2_overlaps.iter().flat_map(|o| o.shared_edges.iter().copied()).collect();
            v.sort_unstable();
            v
        };
        p.shared_edges_report = p
            .shared_edges
            .iter()
            .filter(|e| in_overlap.binary_search(e).is_err())
            .map(|&edge| {
                self.shared_edges_report
                    .iter()
                    .find(|s| s.edge == edge)
                    .cloned()
                    .unwrap_or(SharedEdge { edge, origins: [CutOrigin::Given; 2] })
            })
            .collect();
        Ok(p)
    }

    /// The partition of one side.
    pub fn side(&self, family: Family) -> &SidePartition {
        &self.sides[family.index()]
    }

    /// The number of patches of each side (U, V).
    pub fn patch_counts(&self) -> [usize; 2] {
        [self.sides[0].patches.len(), self.sides[1].patches.len()]
    }
}

impl SidePartition {
    /// Whether edge `e` is cut on this side (binary search in `cut`).
    pub fn is_cut(&self, e: u32) -> bool {
        self.cut.binary_search(&e).is_ok()
    }

    /// The total number of unsupported faces over this side's patches.
    pub fn unsupported_faces(&self) -> usize {
        self.patches.iter().map(|p| p.unsupported.len()).sum()
    }
}

/// A per-edge mask from a list of edge ids, refusing ids out of range.
pub(crate) fn cut_mask(mesh: &SdqMesh, side: Family, list: &[u32]) -> Result<Vec<bool>, PartitionError> {
    let mut mask = vec![false; mesh.num_edges()];
    for &e in list {
        let slot = mask.get_mut(e as usize).ok_or(PartitionError::EdgeOutOfRange {
            side,
            edge: e,
            edges: mesh.num_edges(),
        })?;
        *slot = true;
    }
    Ok(mask)
}

/// Serializes the shared mesh by value (serde's `Arc` support is behind a feature).
mod arc_mesh {
    use super::SdqMesh;
    use std::sync::Arc;

    pub fn serialize<S: serde::Serializer>(mesh: &Arc<SdqMesh>, s: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&**mesh, s)
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Arc<SdqMesh>, D::Error> {
        <SdqMesh as serde::Deserialize>::deserialize(d).map(Arc::new)
    }
}
