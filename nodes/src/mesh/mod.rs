//! SDQ meshes: reading them, checking them, and the half-edge model the rest of the pipeline
//! works on.
//!
//! This module knows nothing about the engine or about partitioning. It turns polygons (from a
//! file, a generator or a refinement) into a validated [`SdqMesh`], or refuses them with a
//! [`MeshError`] that names the place and the defect.
//!
//! - [`read_obj`], [`read_off`]: bytes → [`RawMesh`] (the caller reads and hashes files);
//! - [`RawMesh::scale`], [`RawMesh::fit_mm`], [`RawMesh::weld`]: transforms before validation;
//! - [`SdqMesh::build`]: validation and the model (half-edges, colouring, strips, topology);
//! - [`import`]: all of it in one call, as the `Import` node does;
//! - [`normals`]: vertex normals and the offset directions the walls are built with.

mod build;
pub mod error;
mod import;
pub mod model;
pub mod normals;
pub mod obj;
pub mod off;
pub mod raw;
mod strips;

pub use error::{Location, MeshError, MeshErrorKind, OddHole, RangeHint};
pub use import::{import, read, ImportOptions, MeshFormat};
pub use model::{BuildOptions, Outgoing, SdqMesh, Singularity, Strip, UChoice, NO_TWIN};
pub use obj::read_obj;
pub use off::read_off;
pub use raw::{Weld, DEFAULT_WELD};

/// Polygons as read or generated, before any validation: the common input of
/// `SdqMesh::build`. Indices are 0-based into `positions`; faces keep their source order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    pub positions: Vec<glam::DVec3>,
    /// Each face as a list of vertex indices, counter-clockwise seen from the front.
    pub faces: Vec<Vec<u32>>,
}

/// One of the two strip families (edge colours) of an SDQ mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum Family {
    U,
    V,
}

impl Family {
    pub const BOTH: [Family; 2] = [Family::U, Family::V];

    pub fn other(self) -> Family {
        match self {
            Family::U => Family::V,
            Family::V => Family::U,
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Family::U => "U",
            Family::V => "V",
        }
    }
}
