//! Fabrication geometry (the paper's Sections 3.1, 3.2, 4.3): from patches to printable pieces.
//!
//! Six stages, each a pure function from the previous stage's serde type to the next one's:
//!
//! | stage | function | from → to |
//! |---|---|---|
//! | Paths | [`paths()`] | [`Layout`] (from a `Partition`) → [`PathSet`] |
//! | Offset | [`offset()`] | [`PathSet`] → [`Shells`] |
//! | Tolerance | [`tolerance()`] | [`Shells`] → [`Shells`] |
//! | Orient | [`orient()`] | [`Shells`] → [`OrientedPieces`] |
//! | Support | [`support()`] | [`OrientedPieces`] → [`SupportedPieces`] |
//! | Ribs | [`ribs()`] | [`SupportedPieces`] → [`FabricatedPieces`] |
//!
//! Every stage type holds the mesh, the parameters of every stage so far ([`FabParams`]) and the
//! [`Piece`]s in one fixed order (side U's patches, then side V's). A piece keeps its side, its
//! patch's faces, its paths in print order (support first), its totals (volumes, print length,
//! time at the paper's speeds: [`PieceSummary`]), its transform and its checks
//! ([`PieceChecks`]). Each point of a path carries position, print direction T, layer height h,
//! width w, speed, flow and the segment type (see [`PrintPoint`]), which is what the robot
//! export after these stages needs. Every number the paper gives is a default: nozzle 2.5 mm,
//! t = 4n, offset t/2 − 0.5n, ribs every 4 strips, 15 mm/s on the piece and 23 mm/s on support,
//! γ = 90°, box 500 mm.
//!
//! [`checks`] are library functions (also stored on every piece by the stage that made it):
//! layers rest on each other, T is unit and continuous, walls are t − n apart, tolerance strips
//! only on one side at patch boundaries, pieces fit the box upright, support reaches the plate
//! and meets the first path, ribs at their spacing and interrupted at crossings. [`view`] turns
//! pieces into scenes for the PNG renderer.
//!
//! This module does not cut (that is `partition` and `geometric`), write robot programs (the
//! export stage), or know about the engine (node wrappers live elsewhere).

use std::sync::Arc;

use crate::mesh::{Family, SdqMesh};

mod beads;
pub mod checks;
mod layout;
mod model;
mod offset;
mod options;
mod orient;
mod paths;
mod ribs;
pub mod summary;
mod support;
mod tolerance;
pub mod verdicts;
pub mod view;

pub use crate::tool::ToolModel;
pub use layout::{Layout, PatchSpec, StripSpec};
pub use model::{
    PathKind, Piece, PieceChecks, PieceSummary, PrintPath, PrintPoint, RibLine, Rung, ScrewPoint, SegmentTotals,
    SegmentType, StripGeom, Transform, WallMesh,
};
pub use offset::{offset, offset_directions, vertex_normals, OffsetOptions, UWall};
pub use orient::{check_orient, orient, tilt_bound, turn_on_plate, up_vector_paper, OrientOptions};
pub use paths::{choose_n, is_layer_step, layer_counts, paths, PathMode, PathOptions};
pub use ribs::{check_ribs, rib_depth, ribs, RibOptions};
pub use support::{support, SupportOptions, MAX_SUPPORT_POINTS};
pub use tolerance::{tolerance, RemovedStrip, ToleranceOptions, ToleranceReport};

/// Why a fabrication stage failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FabError {
    #[error("{stage}: parameter `{parameter}` must be {expected}, got {found}")]
    InvalidParameter { stage: &'static str, parameter: &'static str, expected: String, found: String },
    #[error("side {side:?}, patch {patch}, strip {strip}: face {face} (position {position}) is {why}")]
    BrokenStrip { side: Family, patch: u32, strip: usize, position: usize, face: u32, why: String },
    #[error("side {side:?}, patch {patch}: strip {strip} has no faces")]
    EmptyStrip { side: Family, patch: u32, strip: usize },
    #[error("side {side:?}, patch {patch} has no strips")]
    EmptyPatch { side: Family, patch: u32 },
    #[error("face {face} does not exist (the mesh has {faces} faces)")]
    FaceOutOfRange { face: u32, faces: usize },
    #[error("rung edge {edge} has length {length} on the surface traced: a layer height would be zero")]
    DegenerateRung { edge: u32, length: f64 },
    #[error("{stage}: piece {piece} (side {side:?}, patch {patch}) {why}")]
    Piece { stage: &'static str, piece: usize, side: Family, patch: u32, why: String },
    #[error(transparent)]
    Tool(#[from] crate::tool::ToolError),
}

impl FabError {
    pub(crate) fn invalid(
        stage: &'static str,
        parameter: &'static str,
        expected: impl Into<String>,
        found: impl std::fmt::Display,
    ) -> FabError {
        FabError::InvalidParameter { stage, parameter, expected: expected.into(), found: found.to_string() }
    }

    pub(crate) fn piece(stage: &'static str, index: usize, piece: &Piece, why: impl Into<String>) -> FabError {
        FabError::Piece { stage, piece: index, side: piece.side, patch: piece.patch, why: why.into() }
    }
}

/// The parameters of every stage that has run (`None` for those that have not).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FabParams {
    /// What partitioned the mesh (cut counts, angle variation, extents), carried along for the
    /// statistics at the end of the chain.
    #[serde(default)]
    pub partition: crate::partition::CutRecord,
    pub paths: PathOptions,
    pub offset: Option<OffsetOptions>,
    pub tolerance: Option<ToleranceOptions>,
    pub orient: Option<OrientOptions>,
    pub support: Option<SupportOptions>,
    pub ribs: Option<RibOptions>,
}

/// What every stage's output offers.
pub trait PieceStage: Sync {
    fn mesh(&self) -> &SdqMesh;
    fn params(&self) -> &FabParams;
    fn pieces(&self) -> &[Piece];
    /// Screw points (after `Ribs`; empty before).
    fn screws(&self) -> &[ScrewPoint];
}

macro_rules! stage_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        pub struct $name {
            #[serde(with = "arc_mesh")]
            pub mesh: Arc<SdqMesh>,
            pub params: FabParams,
            /// Side U's pieces, then side V's, each side in patch order.
            pub pieces: Vec<Piece>,
            /// Screw points where ribs of the two sides cross (after `Ribs`).
            pub screws: Vec<ScrewPoint>,
            /// What `Tolerance` removed (after it ran).
            pub tolerance: Option<ToleranceReport>,
        }

        impl PieceStage for $name {
            fn mesh(&self) -> &SdqMesh {
                &self.mesh
            }
            fn params(&self) -> &FabParams {
                &self.params
            }
            fn pieces(&self) -> &[Piece] {
                &self.pieces
            }
            fn screws(&self) -> &[ScrewPoint] {
                &self.screws
            }
        }

        impl $name {
            /// The pieces of one side, with their indices in `pieces`.
            pub fn side(&self, side: Family) -> impl Iterator<Item = (usize, &Piece)> {
                self.pieces.iter().enumerate().filter(move |(_, p)| p.side == side)
            }
        }
    };
}

stage_type!(
    /// Output of [`paths()`]: wall paths on the mid surface, width `PathOptions::width_mm`.
    PathSet
);
stage_type!(
    /// Output of [`offset()`] and [`tolerance()`]: each side's paths on its wall, wall meshes.
    Shells
);
stage_type!(
    /// Output of [`orient()`]: every piece in its print frame (first strip down, build plate at
    /// `z = 0` under the support as planned).
    OrientedPieces
);
stage_type!(
    /// Output of [`support()`]: support paths first in every piece.
    SupportedPieces
);
stage_type!(
    /// Output of [`ribs()`]: rib excursions in the wall paths, screw points. The final stage.
    FabricatedPieces
);

/// Serializes a shared mesh by value.
pub(crate) mod arc_mesh {
    use crate::mesh::SdqMesh;
    use std::sync::Arc;

    pub fn serialize<S: serde::Serializer>(mesh: &Arc<SdqMesh>, s: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&**mesh, s)
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Arc<SdqMesh>, D::Error> {
        <SdqMesh as serde::Deserialize>::deserialize(d).map(Arc::new)
    }
}
