//! Regular grids over a square, lifted to `z = f(x, y)` by one of a few named shapes.
//!
//! The grid is axis-aligned, `nx × ny` quads over `[−size/2, size/2]²`, faces counter-clockwise
//! seen from `+z`, first edge along `x`. Every interior vertex has valence 4 and there is one
//! boundary loop. The grid lines are not the surface's curvature lines (except for `Flat`, and
//! `Saddle` along its axes); this module makes simple test surfaces, not principal nets.

use super::{check_count, check_faces, check_positive, grid, invalid, GenerateError};
use crate::mesh::RawMesh;
use glam::DVec3;
use std::f64::consts::PI;

/// The shape of a [`height_field`], in normalized coordinates `ξ, η ∈ [−1, 1]` and for a height
/// `h` (the difference between the highest and the lowest point of the shape).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum HeightShape {
    /// `z = 0`.
    Flat,
    /// `z = h/2 · (ξ² − η²)`: a hyperbolic paraboloid.
    Saddle,
    /// `z = h · (1 − (ξ² + η²)/2)`: a paraboloid cap, highest in the middle.
    Dome,
    /// `z = h/2 · sin(πξ) · cos(πη)`: one wave each way.
    Wave,
}

impl HeightShape {
    pub const ALL: [HeightShape; 4] = [Self::Flat, Self::Saddle, Self::Dome, Self::Wave];

    pub fn name(self) -> &'static str {
        match self {
            Self::Flat => "flat",
            Self::Saddle => "saddle",
            Self::Dome => "dome",
            Self::Wave => "wave",
        }
    }

    /// `z / h` at normalized `(ξ, η)`.
    fn unit_height(self, xi: f64, eta: f64) -> f64 {
        match self {
            Self::Flat => 0.0,
            Self::Saddle => 0.5 * (xi * xi - eta * eta),
            Self::Dome => 1.0 - 0.5 * (xi * xi + eta * eta),
            Self::Wave => 0.5 * (PI * xi).sin() * (PI * eta).cos(),
        }
    }
}

impl std::str::FromStr for HeightShape {
    type Err = GenerateError;

    /// Parses a shape by its lower-case name (`flat`, `saddle`, `dome`, `wave`), any case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|shape| shape.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| invalid("height_field", "shape", "one of flat, saddle, dome, wave", s))
    }
}

/// Largest number of quads along x or y.
pub const MAX_QUADS_PER_SIDE: u32 = 1 << 14;

/// What [`height_field`] refuses, without building anything.
pub fn check_height_field(nx: u32, ny: u32, size_mm: f64, height_mm: f64) -> Result<(), GenerateError> {
    const NAME: &str = "height_field";
    check_count(NAME, "nx", nx, 1, MAX_QUADS_PER_SIDE)?;
    check_count(NAME, "ny", ny, 1, MAX_QUADS_PER_SIDE)?;
    check_positive(NAME, "size_mm", size_mm)?;
    if !(height_mm.is_finite() && height_mm >= 0.0) {
        return Err(invalid(NAME, "height_mm", "a finite number >= 0", height_mm));
    }
    check_faces(NAME, nx as u64 * ny as u64)
}

/// A grid of `nx × ny` quads over the square of side `size_mm` centred on the origin, lifted by
/// `shape` with height `height_mm` (≥ 0; ignored for `Flat`).
pub fn height_field(
    shape: HeightShape,
    nx: u32,
    ny: u32,
    size_mm: f64,
    height_mm: f64,
) -> Result<RawMesh, GenerateError> {
    check_height_field(nx, ny, size_mm, height_mm)?;
    Ok(grid(nx, ny, false, false, |i, j| {
        let xi = 2.0 * i as f64 / nx as f64 - 1.0;
        let eta = 2.0 * j as f64 / ny as f64 - 1.0;
        DVec3::new(0.5 * size_mm * xi, 0.5 * size_mm * eta, height_mm * shape.unit_height(xi, eta))
    }))
}
