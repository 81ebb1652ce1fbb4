//! Tubes, tori and bent sheets meshed by meridians and parallels, their curvature lines.
//!
//! [`catenoid`] and [`torus`] are surfaces of revolution about the `z` axis, [`cylinder`] is a
//! cylinder about the `x` axis swept through an angle. In all three the first (`U` by default)
//! edge of every face runs around (along a parallel), so the default U strips are the rings
//! around the tube. No singular vertices; faces wind counter-clockwise seen from outside (away
//! from the axis, or from the torus' core circle). This module does not cap tubes or produce
//! surfaces of revolution of arbitrary profiles.

use super::{check_count, check_faces, check_positive, grid, invalid, GenerateError};
use crate::mesh::RawMesh;
use glam::DVec3;
use std::f64::consts::TAU;

/// Largest number of quads around or along.
pub const MAX_SEGMENTS: u32 = 1 << 14;

/// What [`catenoid`] refuses, without building anything.
pub fn check_catenoid(
    waist_radius_mm: f64,
    height_mm: f64,
    segments_around: u32,
    segments_along: u32,
) -> Result<(), GenerateError> {
    const NAME: &str = "catenoid";
    check_positive(NAME, "waist_radius_mm", waist_radius_mm)?;
    check_positive(NAME, "height_mm", height_mm)?;
    if height_mm / waist_radius_mm > 40.0 {
        return Err(invalid(
            NAME,
            "height_mm",
            format!("at most 40 × waist_radius_mm = {}", 40.0 * waist_radius_mm),
            height_mm,
        ));
    }
    check_count(NAME, "segments_around", segments_around, 3, MAX_SEGMENTS)?;
    check_count(NAME, "segments_along", segments_along, 1, MAX_SEGMENTS)?;
    check_faces(NAME, segments_around as u64 * segments_along as u64)
}

/// A catenoid with waist (neck) radius `waist_radius_mm` and height `height_mm` along `z`
/// (centred on `z = 0`), with `segments_around` (≥ 3) quads around and `segments_along` (≥ 1)
/// along. Two boundary loops, genus 0, all strips around it closed. The profile is
/// `ρ(z) = c·cosh(z / c)`, `c` the waist radius; `height_mm / waist_radius_mm` is at most 40.
pub fn catenoid(
    waist_radius_mm: f64,
    height_mm: f64,
    segments_around: u32,
    segments_along: u32,
) -> Result<RawMesh, GenerateError> {
    check_catenoid(waist_radius_mm, height_mm, segments_around, segments_along)?;
    let c = waist_radius_mm;
    let (na, nl) = (segments_around, segments_along);
    Ok(grid(na, nl, true, false, |i, j| {
        let theta = TAU * i as f64 / na as f64;
        let z = height_mm * (j as f64 / nl as f64 - 0.5);
        let rho = c * (z / c).cosh();
        DVec3::new(rho * theta.cos(), rho * theta.sin(), z)
    }))
}

/// What [`torus`] refuses, without building anything.
pub fn check_torus(
    major_radius_mm: f64,
    minor_radius_mm: f64,
    segments_major: u32,
    segments_minor: u32,
) -> Result<(), GenerateError> {
    const NAME: &str = "torus";
    check_positive(NAME, "major_radius_mm", major_radius_mm)?;
    check_positive(NAME, "minor_radius_mm", minor_radius_mm)?;
    if minor_radius_mm >= major_radius_mm {
        return Err(invalid(
            NAME,
            "minor_radius_mm",
            format!("less than major_radius_mm = {major_radius_mm}"),
            minor_radius_mm,
        ));
    }
    check_count(NAME, "segments_major", segments_major, 3, MAX_SEGMENTS)?;
    check_count(NAME, "segments_minor", segments_minor, 3, MAX_SEGMENTS)?;
    check_faces(NAME, segments_major as u64 * segments_minor as u64)
}

/// A torus about the `z` axis with core radius `major_radius_mm` and tube radius
/// `minor_radius_mm` (smaller than the major one), `segments_major` (≥ 3) quads around the axis
/// and `segments_minor` (≥ 3) around the tube. Closed, genus 1, no boundary.
pub fn torus(
    major_radius_mm: f64,
    minor_radius_mm: f64,
    segments_major: u32,
    segments_minor: u32,
) -> Result<RawMesh, GenerateError> {
    check_torus(major_radius_mm, minor_radius_mm, segments_major, segments_minor)?;
    let (big, small) = (major_radius_mm, minor_radius_mm);
    let (nu, nv) = (segments_major, segments_minor);
    Ok(grid(nu, nv, true, true, |i, j| {
        let theta = TAU * i as f64 / nu as f64;
        let phi = TAU * j as f64 / nv as f64;
        let rho = big + small * phi.cos();
        DVec3::new(rho * theta.cos(), rho * theta.sin(), small * phi.sin())
    }))
}

/// What [`cylinder`] refuses, without building anything.
pub fn check_cylinder(
    radius_mm: f64,
    length_mm: f64,
    sweep_deg: f64,
    segments_around: u32,
    segments_along: u32,
) -> Result<(), GenerateError> {
    const NAME: &str = "cylinder";
    check_positive(NAME, "radius_mm", radius_mm)?;
    check_positive(NAME, "length_mm", length_mm)?;
    if !(sweep_deg.is_finite() && sweep_deg > 0.0 && sweep_deg <= 360.0) {
        return Err(invalid(NAME, "sweep_deg", "a number in (0, 360]", sweep_deg));
    }
    let full = sweep_deg == 360.0;
    let min_around = if full { 3 } else { 1 };
    check_count(NAME, "segments_around", segments_around, min_around, MAX_SEGMENTS)?;
    check_count(NAME, "segments_along", segments_along, 1, MAX_SEGMENTS)?;
    check_faces(NAME, segments_around as u64 * segments_along as u64)
}

/// A cylinder of `radius_mm` about the `x` axis, `length_mm` long (centred on `x = 0`), swept
/// through `sweep_deg` in `(0, 360]` around the axis, centred on the top (`+z`): 180° is a
/// half-cylinder vault standing on the `z = 0` plane. `segments_around` quads around (≥ 1, ≥ 3
/// for a full turn) and `segments_along` (≥ 1) along the axis. A full turn is a tube with two
/// boundary loops and closed strips around it; less is a sheet with one boundary loop.
pub fn cylinder(
    radius_mm: f64,
    length_mm: f64,
    sweep_deg: f64,
    segments_around: u32,
    segments_along: u32,
) -> Result<RawMesh, GenerateError> {
    check_cylinder(radius_mm, length_mm, sweep_deg, segments_around, segments_along)?;
    let full = sweep_deg == 360.0;
    let sweep = sweep_deg.to_radians();
    let (na, nl) = (segments_around, segments_along);
    // The angle runs from +sweep/2 down to −sweep/2 so that (around × along) faces outwards.
    Ok(grid(na, nl, full, false, |i, j| {
        let alpha = sweep * (0.5 - i as f64 / na as f64);
        let x = length_mm * (j as f64 / nl as f64 - 0.5);
        DVec3::new(x, radius_mm * alpha.sin(), radius_mm * alpha.cos())
    }))
}
