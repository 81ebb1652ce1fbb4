//! Analytic SDQ surfaces that need no file.
//!
//! Every generator here is a pure, deterministic function that returns a [`RawMesh`] of quads in
//! millimetres, consistently oriented (counter-clockwise seen from the front: the outside of a
//! closed or tubular surface, the `+z` side of a graph-like one). Parameters are validated and a
//! bad one is refused with a [`GenerateError`] naming the generator, the parameter, what was
//! expected and what was found; nothing here panics on user input.
//!
//! Where the surface has a principal (curvature-line) parameterization the grid is laid along it,
//! so the quads follow the principal directions and the singular vertices sit where the
//! curvature-line net is singular:
//!
//! - [`enneper()`]: generalized Enneper surface of order n; one vertex of valence 2n + 2 (order 2:
//!   a D6, order 3: a D8) from gluing 2n + 2 quarter-planes of the curvature-line coordinate.
//! - [`ellipsoid_umbilic()`]: a patch of a triaxial ellipsoid around an umbilic in confocal
//!   (curvature-line) coordinates, folded so the umbilic becomes a D2 (valence-2) vertex.
//! - [`catenoid()`], [`torus()`], [`cylinder()`]: surfaces of revolution or translation, meshed by
//!   meridians and parallels (their curvature lines).
//! - [`height_field()`]: a regular grid `z = f(x, y)` of a few named shapes (not a curvature-line
//!   net, but every interior vertex has valence 4).
//! - [`refine()`]: one step of quad midpoint subdivision of any quad mesh, keeping it SDQ and
//!   keeping its default U family.
//!
//! [`inspect()`] computes the raw combinatorial facts of a `RawMesh` (Euler characteristic,
//! boundary loops, genus, interior valences, orientation consistency) for tests and diagnostics.
//!
//! This module does not validate meshes into the SDQ model (that is `mesh::SdqMesh::build`), does
//! not read or write files, and knows nothing about nodes or the engine.

mod ellipsoid;
mod enneper;
mod height_field;
mod inspect;
mod refine;
mod revolution;

pub use ellipsoid::{check_ellipsoid_umbilic, ellipsoid_umbilic, MAX_RESOLUTION as ELLIPSOID_MAX_RESOLUTION};
pub use enneper::{
    check_enneper, enneper, enneper_with_radius, ENNEPER_DEFAULT_RADIUS, MAX_ORDER as ENNEPER_MAX_ORDER,
    MAX_RESOLUTION as ENNEPER_MAX_RESOLUTION,
};
pub use height_field::{check_height_field, height_field, HeightShape, MAX_QUADS_PER_SIDE as HEIGHT_FIELD_MAX_QUADS};
pub use inspect::{inspect, RawTopology};
pub use refine::refine;
pub use revolution::{catenoid, check_catenoid, check_cylinder, check_torus, cylinder, torus, MAX_SEGMENTS};

use crate::mesh::RawMesh;
use glam::DVec3;

/// Why a generator refused its parameters or its input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenerateError {
    /// A parameter is outside its allowed range.
    #[error("{generator}: parameter `{parameter}` must be {expected}, got {found}")]
    InvalidParameter { generator: &'static str, parameter: &'static str, expected: String, found: String },
    /// The requested mesh would be larger than a generator is willing to build.
    #[error("{generator}: {faces} faces requested, at most {limit} allowed")]
    TooLarge { generator: &'static str, faces: u64, limit: u64 },
    /// `refine` was given a face that is not a quad.
    #[error("refine: face {face} has {sides} sides, only quads can be refined")]
    NotQuad { face: usize, sides: usize },
    /// `refine` was given a face that names a vertex that does not exist.
    #[error("refine: face {face} uses vertex {vertex}, but the mesh has {vertices} vertices")]
    VertexOutOfRange { face: usize, vertex: u32, vertices: usize },
    /// `refine` was given a face that uses the same vertex twice.
    #[error("refine: face {face} uses vertex {vertex} more than once")]
    RepeatedVertex { face: usize, vertex: u32 },
}

/// The largest number of faces any generator (or one `refine` step) produces.
pub const MAX_FACES: u64 = 1 << 25;

pub(crate) fn invalid(
    generator: &'static str,
    parameter: &'static str,
    expected: impl Into<String>,
    found: impl std::fmt::Display,
) -> GenerateError {
    GenerateError::InvalidParameter { generator, parameter, expected: expected.into(), found: found.to_string() }
}

/// A finite length strictly greater than zero.
pub(crate) fn check_positive(
    generator: &'static str,
    parameter: &'static str,
    value: f64,
) -> Result<(), GenerateError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(generator, parameter, "a finite number > 0", value))
    }
}

/// An integer in `min..=max`.
pub(crate) fn check_count(
    generator: &'static str,
    parameter: &'static str,
    value: u32,
    min: u32,
    max: u32,
) -> Result<(), GenerateError> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(invalid(generator, parameter, format!("an integer in {min}..={max}"), value))
    }
}

pub(crate) fn check_faces(generator: &'static str, faces: u64) -> Result<(), GenerateError> {
    if faces <= MAX_FACES {
        Ok(())
    } else {
        Err(GenerateError::TooLarge { generator, faces, limit: MAX_FACES })
    }
}

/// Scales `positions` about the origin so that the largest extent of their bounding box is
/// `size_mm`. A degenerate (single-point) set is left as it is.
pub(crate) fn scale_to_size(positions: &mut [DVec3], size_mm: f64) {
    let Some(first) = positions.first() else {
        return;
    };
    let (lo, hi) = positions.iter().fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let extent = (hi - lo).max_element();
    if extent > 0.0 {
        let k = size_mm / extent;
        for p in positions.iter_mut() {
            *p *= k;
        }
    }
}

/// A structured grid of `nu × nv` quads over parameters `(i, j)`, optionally periodic in either
/// direction. Vertex `(i, j)` has index `i + j * cols` where `cols` is `nu` when periodic in `u`
/// and `nu + 1` otherwise (likewise rows in `v`). Face `(i, j)` is
/// `[(i, j), (i+1, j), (i+1, j+1), (i, j+1)]`, so its first edge runs along `u` and it is
/// counter-clockwise when `X_u × X_v` points to the front. Faces are numbered `i + j * nu`.
pub(crate) fn grid(nu: u32, nv: u32, wrap_u: bool, wrap_v: bool, mut point: impl FnMut(u32, u32) -> DVec3) -> RawMesh {
    let cols = if wrap_u { nu } else { nu + 1 };
    let rows = if wrap_v { nv } else { nv + 1 };
    let mut positions = Vec::with_capacity(cols as usize * rows as usize);
    for j in 0..rows {
        for i in 0..cols {
            positions.push(point(i, j));
        }
    }
    let id = |i: u32, j: u32| (i % cols) + (j % rows) * cols;
    let mut faces = Vec::with_capacity(nu as usize * nv as usize);
    for j in 0..nv {
        for i in 0..nu {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    RawMesh { positions, faces }
}
