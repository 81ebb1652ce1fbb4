//! The generalized Enneper minimal surface of order n, meshed along its curvature lines.
//!
//! Weierstrass data `f = 1, g = z^n` give
//! `X(z) = Re(z/2 − z^(2n+1) / (2(2n+1))), Im(z/2 + z^(2n+1) / (2(2n+1))), Re(z^(n+1)) / (n+1)`
//! (the classical Enneper surface for n = 1; the sign of `y` is chosen so the front, the side
//! the faces wind counter-clockwise around, is `+z` at the centre). Its Hopf differential is
//! `f g' dz² ∝ z^(n−1) dz²`, so its curvature lines are the coordinate lines of
//! `w = z^((n+1)/2)`. Around `z = 0` the `w` plane is a cone of angle `(n+1)π`: 2n + 2 quarter
//! planes. We lay a square grid of `resolution × resolution` quads on each quarter plane, glue
//! them cyclically along their shared rays, and map the vertices through `z = w^(2/(n+1))` and
//! `X`. The origin becomes one interior vertex of valence 2n + 2 (order 1: regular; order 2: D6;
//! order 3: D8); every other interior vertex has valence 4.
//!
//! The domain is the union of those squares; its far corners lie at `|z| = radius`. For
//! `radius ≤ 1` we have `|g| ≤ 1`: the front normal stays in the upper hemisphere, the projection
//! to the `xy` plane is a local diffeomorphism, and (checked by the tests: its boundary projects
//! to a simple polygon) the surface is a graph over that plane, so it cannot self-intersect.
//!
//! This module does not trim the domain to a disc, and always centres the surface on the
//! singular vertex at the origin.

use super::{check_count, check_faces, check_positive, invalid, scale_to_size, GenerateError};
use crate::mesh::RawMesh;
use glam::DVec3;
use std::f64::consts::FRAC_PI_2;

/// Default `|z|` of the domain's far corners: the largest radius at which the surface is still a
/// graph over the `xy` plane (its normal turns horizontal on `|z| = 1`).
pub const ENNEPER_DEFAULT_RADIUS: f64 = 1.0;

/// Largest order accepted (valence 2·order + 2 at the centre).
pub const MAX_ORDER: u32 = 16;
/// Largest number of quads along a side of one quarter-plane sector.
pub const MAX_RESOLUTION: u32 = 2048;

/// Generalized Enneper surface of `order` (≥ 1) with `resolution` quads along each side of each
/// of its 2·order + 2 sectors, scaled so its largest bounding-box extent is `size_mm`. The
/// domain's corners lie at `|z| = ENNEPER_DEFAULT_RADIUS`.
///
/// Vertex 0 is the centre (the singular vertex for order ≥ 2). The mesh has
/// `1 + (2·order + 2)·resolution·(resolution + 1)` vertices and
/// `(2·order + 2)·resolution²` faces, one boundary loop, genus 0.
pub fn enneper(order: u32, size_mm: f64, resolution: u32) -> Result<RawMesh, GenerateError> {
    enneper_with_radius(order, size_mm, resolution, ENNEPER_DEFAULT_RADIUS)
}

/// What [`enneper_with_radius`] refuses, without building anything.
pub fn check_enneper(order: u32, size_mm: f64, resolution: u32, radius: f64) -> Result<(), GenerateError> {
    const NAME: &str = "enneper";
    check_count(NAME, "order", order, 1, MAX_ORDER)?;
    check_positive(NAME, "size_mm", size_mm)?;
    check_count(NAME, "resolution", resolution, 1, MAX_RESOLUTION)?;
    if !(radius.is_finite() && radius > 0.0 && radius <= 1.0) {
        return Err(invalid(NAME, "radius", "a number in (0, 1]", radius));
    }
    let sectors = 2 * order as u64 + 2;
    check_faces(NAME, sectors * resolution as u64 * resolution as u64)
}

/// [`enneper`] with the `|z|` of the domain's corners given: `radius` in `(0, 1]`.
pub fn enneper_with_radius(order: u32, size_mm: f64, resolution: u32, radius: f64) -> Result<RawMesh, GenerateError> {
    check_enneper(order, size_mm, resolution, radius)?;
    let sectors = 2 * order + 2;
    let r = resolution;

    // m = (n + 1); w = z^(m/2); z = w^(2/m). A sector square has side `side` in w, so its far
    // corner lies at |w| = side·√2, i.e. |z| = (side·√2)^(2/m) = radius.
    let m = (order + 1) as f64;
    let side = radius.powf(m / 2.0) / std::f64::consts::SQRT_2;
    let h = side / r as f64;

    // Sector k owns its vertices (i, j) with i in 1..=r, j in 0..=r (its ray j = 0 included);
    // its ray i = 0 is the next sector's ray j = 0; the centre is vertex 0.
    let per_sector = r * (r + 1);
    let id = |k: u32, i: u32, j: u32| -> u32 {
        if i == 0 && j == 0 {
            0
        } else if i == 0 {
            1 + ((k + 1) % sectors) * per_sector + (j - 1) * (r + 1)
        } else {
            1 + k * per_sector + (i - 1) * (r + 1) + j
        }
    };

    let mut positions = Vec::with_capacity(1 + (sectors * per_sector) as usize);
    positions.push(surface_point(order, 0.0, 0.0));
    for k in 0..sectors {
        for i in 1..=r {
            for j in 0..=r {
                let (a, b) = (i as f64 * h, j as f64 * h);
                // Continuous angle on the cone of angle mπ, then z = w^(2/m).
                let theta = k as f64 * FRAC_PI_2 + b.atan2(a);
                let rho = (a * a + b * b).sqrt().powf(2.0 / m);
                let phi = theta * 2.0 / m;
                positions.push(surface_point(order, rho, phi));
            }
        }
    }
    debug_assert_eq!(positions.len() as u32, 1 + sectors * per_sector);

    let mut faces = Vec::with_capacity((sectors * r * r) as usize);
    for k in 0..sectors {
        for i in 0..r {
            for j in 0..r {
                faces.push(vec![id(k, i, j), id(k, i + 1, j), id(k, i + 1, j + 1), id(k, i, j + 1)]);
            }
        }
    }
    scale_to_size(&mut positions, size_mm);
    Ok(RawMesh { positions, faces })
}

/// `X(z)` for `z = rho·e^(i·phi)`.
fn surface_point(order: u32, rho: f64, phi: f64) -> DVec3 {
    let n = order as f64;
    let p = 2.0 * n + 1.0; // z^(2n+1)
    let q = n + 1.0; // z^(n+1)
    let (zs, zc) = phi.sin_cos();
    let rp = rho.powf(p);
    let (ps, pc) = (p * phi).sin_cos();
    let rq = rho.powf(q);
    let qc = (q * phi).cos();
    DVec3::new(rho * zc / 2.0 - rp * pc / (2.0 * p), rho * zs / 2.0 + rp * ps / (2.0 * p), rq * qc / q)
}
