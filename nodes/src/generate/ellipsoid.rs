//! A patch of a triaxial ellipsoid around one of its umbilics, meshed along its curvature lines,
//! with the umbilic as a D2 (valence-2) vertex.
//!
//! With semi-axes `A > B > C` and `a, b, c` their squares, the confocal ellipsoidal coordinates
//! `u ∈ [b, a]`, `v ∈ [c, b]` give the point of `x²/a + y²/b + z²/c = 1` with
//! `x² = a(a−u)(a−v)/((a−b)(a−c))`, `y² = b(b−u)(b−v)/((b−a)(b−c))`,
//! `z² = c(c−u)(c−v)/((c−a)(c−b))`; by Dupin's theorem their coordinate lines are the curvature
//! lines. The umbilic `(√(a(a−b)/(a−c)), 0, √(c(b−c)/(a−c)))` is at `u = v = b`. We set
//! `u = b + (a−b) sin²φ`, `v = b − (b−c) sin²ψ`, which makes every coordinate smooth:
//!
//! - `x = √(a/(a−c)) · cos φ · √((a−b) + (b−c) sin²ψ)`
//! - `y = √b · sin φ · sin ψ`
//! - `z = √(c/(a−c)) · cos ψ · √((b−c) + (a−b) sin²φ)`
//!
//! The rectangle `φ ∈ [−Φ, Φ]`, `ψ ∈ [0, Ψ]` covers a neighbourhood of the umbilic once, except
//! that `(φ, 0)` and `(−φ, 0)` are the same point. Gluing grid vertex `(i, 0)` to `(−i, 0)` folds
//! the bottom edge onto itself and turns `(0, 0)` into an interior vertex with two faces: a D2.
//! Near the umbilic the map behaves like `ζ ↦ ζ²`, so the orientation is consistent across the
//! fold (the two copies of each folded edge are traversed in opposite directions).
//!
//! `extent` sets `Φ = Ψ = extent · 90°`; at `extent = 1` the patch is the whole quarter `x ≥ 0,
//! z ≥ 0` of the ellipsoid. This module does not produce the whole ellipsoid (whose four umbilics
//! would need a different gluing) and keeps the ellipsoid's own centre at the origin.

use super::{check_count, check_faces, check_positive, invalid, scale_to_size, GenerateError};
use crate::mesh::RawMesh;
use glam::DVec3;
use std::f64::consts::FRAC_PI_2;

/// Largest number of quads along `ψ`.
pub const MAX_RESOLUTION: u32 = 2048;

/// What [`ellipsoid_umbilic`] refuses, without building anything.
pub fn check_ellipsoid_umbilic(
    semi_axes: [f64; 3],
    extent: f64,
    resolution: u32,
    size_mm: f64,
) -> Result<(), GenerateError> {
    const NAME: &str = "ellipsoid_umbilic";
    let [sa, sb, sc] = semi_axes;
    for (name, v) in [("semi_axes[0]", sa), ("semi_axes[1]", sb), ("semi_axes[2]", sc)] {
        check_positive(NAME, name, v)?;
    }
    // Distinct enough that the umbilic is well separated from the principal planes.
    let distinct = |big: f64, small: f64| small < big * (1.0 - 1e-6);
    if !(distinct(sa, sb) && distinct(sb, sc)) {
        return Err(invalid(
            NAME,
            "semi_axes",
            "strictly decreasing semi-axes A > B > C (a triaxial ellipsoid)",
            format!("[{sa}, {sb}, {sc}]"),
        ));
    }
    if !(extent.is_finite() && extent > 0.0 && extent <= 1.0) {
        return Err(invalid(NAME, "extent", "a number in (0, 1]", extent));
    }
    check_count(NAME, "resolution", resolution, 1, MAX_RESOLUTION)?;
    check_positive(NAME, "size_mm", size_mm)?;
    check_faces(NAME, 2 * resolution as u64 * resolution as u64)
}

/// The patch of the ellipsoid with semi-axes `semi_axes` (any scale, strictly decreasing:
/// `A > B > C > 0`) around its umbilic with `x > 0, z > 0`, of `extent` in `(0, 1]` (fraction of
/// the quarter ellipsoid, see the module docs), with `resolution` quads along `ψ` and
/// `2 · resolution` along `φ`, scaled so its largest bounding-box extent is `size_mm`.
///
/// Vertex 0 is the umbilic, the D2 vertex. The mesh has `(resolution + 1) + resolution ·
/// (2·resolution + 1)` vertices and `2·resolution²` faces, one boundary loop, genus 0. Faces are
/// counter-clockwise seen from outside the ellipsoid.
pub fn ellipsoid_umbilic(
    semi_axes: [f64; 3],
    extent: f64,
    resolution: u32,
    size_mm: f64,
) -> Result<RawMesh, GenerateError> {
    check_ellipsoid_umbilic(semi_axes, extent, resolution, size_mm)?;
    let [sa, sb, sc] = semi_axes;
    let r = resolution;

    let (a, b, c) = (sa * sa, sb * sb, sc * sc);
    let kx = (a / (a - c)).sqrt();
    let ky = b.sqrt();
    let kz = (c / (a - c)).sqrt();
    let point = |phi: f64, psi: f64| -> DVec3 {
        let (sp, cp) = phi.sin_cos();
        let (ss, cs) = psi.sin_cos();
        DVec3::new(
            kx * cp * ((a - b) + (b - c) * ss * ss).sqrt(),
            ky * sp * ss,
            kz * cs * ((b - c) + (a - b) * sp * sp).sqrt(),
        )
    };
    let step = extent * FRAC_PI_2 / r as f64;
    let ri = r as i64;

    // Row j = 0 holds i = 0..=r (i and −i are one vertex); rows j ≥ 1 hold i = −r..=r.
    let id = |i: i64, j: i64| -> u32 {
        if j == 0 {
            i.unsigned_abs() as u32
        } else {
            ((ri + 1) + (j - 1) * (2 * ri + 1) + (i + ri)) as u32
        }
    };
    let mut positions = Vec::with_capacity((r + 1 + r * (2 * r + 1)) as usize);
    // Column i sits at φ = −i·step: X_φ × X_ψ points into the ellipsoid, so running φ
    // backwards makes the faces below counter-clockwise seen from outside, with the φ edge
    // first.
    for i in 0..=ri {
        positions.push(point(-(i as f64) * step, 0.0));
    }
    for j in 1..=ri {
        for i in -ri..=ri {
            positions.push(point(-(i as f64) * step, j as f64 * step));
        }
    }
    let mut faces = Vec::with_capacity(2 * (r * r) as usize);
    for j in 0..ri {
        for i in -ri..ri {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    scale_to_size(&mut positions, size_mm);
    Ok(RawMesh { positions, faces })
}
