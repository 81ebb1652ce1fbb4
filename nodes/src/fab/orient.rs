//! Orienting for fabrication (the paper's Section 4.3, Fig. 7a): each piece rotated so that
//! `0.5(h⃗ + m⃗)` points up, then placed on the build plate.
//!
//! `h⃗` is the mean of the print directions T of all wall points of the piece, `m⃗` the mean of
//! those of its first strip. The rotation is the shortest one taking `0.5(h⃗ + m⃗)` to `+z`,
//! followed (with [`OrientOptions::spin_to_principal_axis`], the default) by a turn about `+z`
//! that lays the principal axis of the piece's footprint along `x` — a turn about the vertical
//! changes no print angle and makes the axis-aligned box check meaningful. The first strip,
//! whose T agree best with the vertical, is then at the bottom; whether it is the lowest part of
//! the piece is reported ([`OrientCheck::first_strip_lowest`], and how far the piece dips below
//! its first path), not forced.
//!
//! **Placement.** The support under the piece is planned here with
//! [`OrientOptions::support`] (see `support`), and the piece is translated so that the build
//! plate, the bottom of that support, is `z = 0`, and the footprint is centred on `x = y = 0`.
//! `Support` plans again with its own options and moves the piece if they differ.
//!
//! **Checks.** The piece (walls, and the support as planned: plate to top, footprint widened by
//! the scaffold's hatch) must fit the reachable box (default 500³ mm), and no T may tilt more
//! than `max_tilt_deg` from the vertical (default γ = 90°: beyond it the tool would point
//! downwards). The largest tilt is reported. This module does not cut pieces that fail; the
//! partition's size and angle cuts are there for that.

use glam::{DMat3, DQuat, DVec3};
use rayon::prelude::*;

use super::checks::OrientCheck;
use super::model::{PathKind, Piece, SegmentType, Transform};
use super::support::{plan, SupportOptions};
use super::{FabError, OrientedPieces, Shells};

/// Parameters of [`orient()`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct OrientOptions {
    /// The robot's reachable box (default 500 × 500 × 500 mm, the paper's).
    pub box_mm: [f64; 3],
    /// Largest angle of T from the vertical (default 90°, the paper's γ).
    pub max_tilt_deg: f64,
    /// Turn each piece about `+z` so its footprint's principal axis lies along `x`.
    pub spin_to_principal_axis: bool,
    /// The support planned for placing the piece on the plate.
    pub support: SupportOptions,
}

impl Default for OrientOptions {
    fn default() -> Self {
        OrientOptions {
            box_mm: [500.0; 3],
            max_tilt_deg: 90.0,
            spin_to_principal_axis: true,
            support: SupportOptions::default(),
        }
    }
}

impl OrientOptions {
    pub fn validate(&self) -> Result<(), FabError> {
        for (k, &b) in self.box_mm.iter().enumerate() {
            if !(b.is_finite() && b > 0.0) {
                return Err(FabError::invalid(
                    "orient",
                    ["box_mm.x", "box_mm.y", "box_mm.z"][k],
                    "a finite number > 0",
                    b,
                ));
            }
        }
        if !(self.max_tilt_deg.is_finite() && self.max_tilt_deg > 0.0 && self.max_tilt_deg <= 180.0) {
            return Err(FabError::invalid("orient", "max_tilt_deg", "a number in (0, 180]", self.max_tilt_deg));
        }
        self.support.validate()
    }
}

/// Wall points on rungs (not rib excursions).
fn layer_points(piece: &Piece) -> impl Iterator<Item = &super::PrintPoint> {
    piece.wall_paths().flat_map(|p| p.points.iter()).filter(|p| p.rung.is_some() && p.segment != SegmentType::Rib)
}

/// `0.5(h⃗ + m⃗)` of a piece in its current frame.
pub(crate) fn up_vector(piece: &Piece) -> DVec3 {
    let (mut h, mut nh) = (DVec3::ZERO, 0usize);
    for p in layer_points(piece) {
        h += p.t;
        nh += 1;
    }
    let (mut m, mut nm) = (DVec3::ZERO, 0usize);
    for p in piece.wall_paths().filter(|p| p.strip == Some(0)).flat_map(|p| p.points.iter()) {
        if p.rung.is_some() && p.segment != SegmentType::Rib {
            m += p.t;
            nm += 1;
        }
    }
    0.5 * (h / nh.max(1) as f64 + m / nm.max(1) as f64)
}

/// The base of the first wall path (`p − h·T` of its points, in print order).
pub(crate) fn base_curve(piece: &Piece) -> Vec<(DVec3, DVec3)> {
    piece
        .first_wall_path()
        .map(|i| {
            piece.paths[i]
                .points
                .iter()
                .filter(|p| p.rung.is_some() && p.segment != SegmentType::Rib)
                .map(|p| (p.position - p.t * p.h, p.normal))
                .collect()
        })
        .unwrap_or_default()
}

/// Applies `t` to everything of a piece that lives in its frame.
pub(crate) fn transform_piece(piece: &mut Piece, t: &Transform) {
    for path in &mut piece.paths {
        for p in &mut path.points {
            p.position = t.apply(p.position);
            p.t = t.apply_vector(p.t);
            p.normal = t.apply_vector(p.normal);
        }
    }
    if let Some(w) = &mut piece.wall {
        for p in &mut w.positions {
            *p = t.apply(*p);
        }
    }
    piece.transform = piece.transform.then(t);
}

/// The turn about `+z` laying the principal axis of the points' `xy` spread along `x`.
fn principal_spin(points: impl Iterator<Item = DVec3>) -> DMat3 {
    let (mut n, mut mean) = (0.0, glam::DVec2::ZERO);
    let pts: Vec<glam::DVec2> = points.map(|p| p.truncate()).collect();
    for p in &pts {
        mean += *p;
        n += 1.0;
    }
    if n < 2.0 {
        return DMat3::IDENTITY;
    }
    mean /= n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in &pts {
        let d = *p - mean;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    DMat3::from_rotation_z(-theta)
}

/// Box extent of the piece's points, with the support as planned: from the plate `z = 0` (in
/// the placed frame) and the footprint widened by half the hatch width.
fn planned_extent(piece: &Piece, opts: &OrientOptions) -> [f64; 3] {
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for p in piece.points() {
        lo = lo.min(p.position);
        hi = hi.max(p.position);
    }
    let r = 0.5 * opts.support.hatch_width_mm;
    for (b, _) in base_curve(piece) {
        lo = lo.min(b - DVec3::new(r, r, 0.0));
        hi = hi.max(b + DVec3::new(r, r, 0.0));
    }
    lo.z = lo.z.min(0.0);
    if lo.is_finite() {
        (hi - lo).to_array()
    } else {
        [0.0; 3]
    }
}

/// Orients and places one piece (module docs); `index` names it in errors.
pub(crate) fn orient_piece(piece: &mut Piece, index: usize, opts: &OrientOptions) -> Result<(), FabError> {
    let up = up_vector(piece);
    if up.length().is_nan() || up.length() <= 1e-9 {
        return Err(FabError::piece("orient", index, piece, "has print directions that cancel out (0.5(h + m) = 0)"));
    }
    let q = DQuat::from_rotation_arc(up.normalize(), DVec3::Z);
    let mut rotation = DMat3::from_quat(q);
    if opts.spin_to_principal_axis {
        let spin = principal_spin(layer_points(piece).map(|p| rotation * p.position));
        rotation = spin * rotation;
    }
    transform_piece(piece, &Transform { rotation, translation: DVec3::ZERO });
    // Plan the support and place the plate at z = 0, the footprint centred.
    let base: Vec<DVec3> = base_curve(piece).into_iter().map(|(b, _)| b).collect();
    let min_z = layer_points(piece).map(|p| p.position.z - p.h).fold(f64::INFINITY, f64::min);
    let planned = plan(&base, min_z, &opts.support);
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for p in piece.points().map(|p| p.position).chain(base.iter().copied()) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let centre = 0.5 * (lo + hi);
    transform_piece(
        piece,
        &Transform { rotation: DMat3::IDENTITY, translation: DVec3::new(-centre.x, -centre.y, -planned.z_plate) },
    );
    piece.checks.orient = Some(check_orient(piece, opts));
    Ok(())
}

/// The angle between two vectors in degrees (accurate near 0 and 180°).
pub(crate) fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

/// The orientation check of a piece in its print frame (see [`OrientCheck`]).
pub fn check_orient(piece: &Piece, opts: &OrientOptions) -> OrientCheck {
    let up = up_vector(piece);
    let up_error_deg = if up.length() > 0.0 { angle_deg(up, DVec3::Z) } else { 180.0 };
    let max_tilt_deg = layer_points(piece).map(|p| angle_deg(p.t, DVec3::Z)).fold(0.0, f64::max);
    let min_all = layer_points(piece).map(|p| p.position.z).fold(f64::INFINITY, f64::min);
    let min_first = piece
        .wall_paths()
        .filter(|p| p.strip == Some(0))
        .flat_map(|p| p.points.iter())
        .filter(|p| p.rung.is_some())
        .map(|p| p.position.z)
        .fold(f64::INFINITY, f64::min);
    let first_path_min = piece
        .first_wall_path()
        .map(|i| piece.paths[i].points.iter().map(|p| p.position.z).fold(f64::INFINITY, f64::min))
        .unwrap_or(f64::INFINITY);
    let extent_mm = planned_extent(piece, opts);
    let has_support = piece.paths.iter().any(|p| p.kind != PathKind::Wall);
    let extent_mm = if has_support {
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for p in piece.points() {
            lo = lo.min(p.position);
            hi = hi.max(p.position);
        }
        (hi - lo).to_array()
    } else {
        extent_mm
    };
    OrientCheck {
        extent_mm,
        box_mm: opts.box_mm,
        fits_box: (0..3).all(|k| extent_mm[k] <= opts.box_mm[k] + 1e-9),
        up_error_deg,
        max_tilt_deg,
        max_tilt_allowed_deg: opts.max_tilt_deg,
        first_strip_lowest: min_first <= min_all + 1e-9,
        below_first_path_mm: (first_path_min - min_all).max(0.0),
    }
}

/// The Orient stage: every piece in its print frame (module docs).
pub fn orient(shells: &Shells, opts: &OrientOptions) -> Result<OrientedPieces, FabError> {
    opts.validate()?;
    let mut pieces = shells.pieces.clone();
    pieces.par_iter_mut().enumerate().try_for_each(|(i, piece)| orient_piece(piece, i, opts))?;
    let mut params = shells.params.clone();
    params.orient = Some(*opts);
    Ok(OrientedPieces {
        mesh: shells.mesh.clone(),
        params,
        pieces,
        screws: shells.screws.clone(),
        tolerance: shells.tolerance.clone(),
    })
}
