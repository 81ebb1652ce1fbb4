//! Orienting for fabrication (the paper's Section 4.3, Fig. 7a): each piece rotated so that its
//! print axis points up, then placed on the build plate.
//!
//! **The axis.** The paper turns `0.5(h⃗ + m⃗)` up (`h⃗` the mean of all print directions T, `m⃗`
//! that of the first strip). That leaves the largest tilt of a T from the vertical to chance;
//! here the axis is the one that makes it smallest: the centre of the smallest cap around the
//! piece's wall print directions ([`crate::cap`]), which the tilt cut of `AngleCut` computed and
//! recorded per patch together with the bound it cut to ([`crate::partition::PatchOrientation`]).
//! Orient uses that record when the piece is still the recorded patch (same lowest face and
//! face count), pointing it along the piece's print order (a piece `Tolerance` printed the other
//! way round turns the other way up); otherwise, or when the recorded axis leaves a wall T
//! beyond the bound (walls farther from the surface than the cut measured), it computes the
//! same cap from the piece's own wall points. [`up_vector_paper`] is the paper's vector, kept
//! for comparison. The rotation is the shortest one taking the axis to `+z`, followed (with
//! [`OrientOptions::spin_to_principal_axis`], the default) by a turn about `+z` that lays the
//! principal axis of the piece's footprint along `x` — a turn about the vertical changes no print
//! angle and makes the axis-aligned box check meaningful. The first strip is then at the bottom
//! (every T points up, so every layer lies above the one it rests on); whether it is the lowest
//! part of the piece is reported ([`OrientCheck::first_strip_lowest`], and how far the piece dips
//! below its first path), not forced.
//!
//! **Placement.** The support under the piece is planned here with
//! [`OrientOptions::support`] (see `support`), and the piece is translated so that the build
//! plate, the bottom of that support, is `z = 0`, and the footprint is centred on `x = y = 0`.
//! `Support` plans again with its own options and moves the piece if they differ.
//!
//! **Checks.** The piece (walls, and the support as planned: plate to top, footprint widened by
//! the scaffold's hatch) must fit the reachable box (default 500³ mm), and no T of a wall or rib
//! point may tilt more than the bound from the vertical (the tilt cut's bound, or
//! [`crate::cap::DEFAULT_MAX_TILT_DEG`] when no tilt cut ran). Both are hard checks. This
//! module does not cut pieces that fail; the partition's size, angle and tilt cuts are there for
//! that.

use glam::{DMat3, DQuat, DVec3};
use rayon::prelude::*;

use super::model::{PathKind, Piece, Transform};
use super::options::{plate_height, SupportOptions};
use super::verdicts::OrientCheck;
use super::{FabError, OrientedPieces, Shells};
use crate::cap::{angle_deg as cap_angle_deg, smallest_cap};
use crate::partition::CutRecord;

/// Parameters of [`orient()`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct OrientOptions {
    /// The robot's reachable box (default 500 × 500 × 500 mm, the paper's).
    pub box_mm: [f64; 3],
    /// Turn each piece about `+z` so its footprint's principal axis lies along `x`.
    pub spin_to_principal_axis: bool,
    /// The support planned for placing the piece on the plate.
    pub support: SupportOptions,
}

impl Default for OrientOptions {
    fn default() -> Self {
        OrientOptions { box_mm: [500.0; 3], spin_to_principal_axis: true, support: SupportOptions::default() }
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
        self.support.validate()
    }
}

/// Wall points on rungs (not rib excursions).
fn layer_points(piece: &Piece) -> impl Iterator<Item = &super::PrintPoint> {
    piece.wall_paths().flat_map(|p| p.layer_points())
}

/// The paper's up vector `0.5(h⃗ + m⃗)` of a piece in its current frame (for comparison: the
/// stage orients by the smallest cap, see the module docs).
pub fn up_vector_paper(piece: &Piece) -> DVec3 {
    let (mut h, mut nh) = (DVec3::ZERO, 0usize);
    for p in layer_points(piece) {
        h += p.t;
        nh += 1;
    }
    let (mut m, mut nm) = (DVec3::ZERO, 0usize);
    for p in piece.wall_paths().filter(|p| p.strip == Some(0)).flat_map(|p| p.layer_points()) {
        m += p.t;
        nm += 1;
    }
    0.5 * (h / nh.max(1) as f64 + m / nm.max(1) as f64)
}

/// The base of the first wall path (`p − h·T` of its points, in print order).
pub(crate) fn base_curve(piece: &Piece) -> Vec<(DVec3, DVec3)> {
    piece
        .first_wall_path()
        .map(|i| piece.paths[i].layer_points().map(|p| (p.position - p.t * p.h, p.normal)).collect())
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

/// Turns a placed piece on the build plate by `deg` about the plate's normal through the print
/// frame's origin: its tilt, its height and what its tool touches stay as they were, the robot
/// reaches it from another side.
pub fn turn_on_plate(piece: &mut Piece, deg: f64) {
    let turn = Transform { rotation: glam::DMat3::from_rotation_z(deg.to_radians()), translation: DVec3::ZERO };
    transform_piece(piece, &turn);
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

/// The tilt bound of a chain: the tilt cut's, or the default when none ran.
pub fn tilt_bound(record: &CutRecord) -> f64 {
    record.max_tilt_deg.unwrap_or(crate::cap::DEFAULT_MAX_TILT_DEG)
}

/// The largest angle between `axis` and a wall (or rib) point's T.
fn largest_tilt(piece: &Piece, axis: DVec3) -> f64 {
    piece.wall_paths().flat_map(|p| p.points.iter()).map(|p| cap_angle_deg(axis, p.t)).fold(0.0, f64::max)
}

/// The axis a piece is printed along, in its current frame (module docs).
pub(crate) fn print_axis(piece: &Piece, record: &CutRecord) -> Option<DVec3> {
    let mean: DVec3 = piece.wall_paths().flat_map(|p| p.points.iter()).map(|p| p.t).sum();
    let recorded = record.orientations[piece.side.index()]
        .get(piece.patch as usize)
        .filter(|o| o.first_face == piece.faces[0] && o.faces as usize == piece.faces.len())
        .and_then(|o| piece.transform.apply_vector(DVec3::from_array(o.up)).try_normalize())
        .map(|u| if u.dot(mean) < 0.0 { -u } else { u });
    let bound = tilt_bound(record);
    match recorded {
        Some(u) if largest_tilt(piece, u) <= bound + crate::cap::ANGLE_EPS_DEG => Some(u),
        _ => {
            let cap = smallest_cap(piece.wall_paths().flat_map(|p| p.points.iter()).map(|p| p.t))?;
            Some(if cap.axis.dot(mean) < 0.0 { -cap.axis } else { cap.axis })
        }
    }
}

/// Orients and places one piece (module docs); `index` names it in errors.
pub(crate) fn orient_piece(
    piece: &mut Piece,
    index: usize,
    opts: &OrientOptions,
    record: &CutRecord,
) -> Result<(), FabError> {
    let Some(up) = print_axis(piece, record) else {
        return Err(FabError::piece("orient", index, piece, "has no wall print directions to orient by"));
    };
    piece.up = piece.transform.inverse().apply_vector(up);
    let q = DQuat::from_rotation_arc(up, DVec3::Z);
    let mut rotation = DMat3::from_quat(q);
    if opts.spin_to_principal_axis {
        let spin = crate::cap::principal_spin(layer_points(piece).map(|p| rotation * p.position));
        rotation = spin * rotation;
    }
    transform_piece(piece, &Transform { rotation, translation: DVec3::ZERO });
    // Plan the support and place the plate at z = 0, the footprint centred.
    let base: Vec<DVec3> = base_curve(piece).into_iter().map(|(b, _)| b).collect();
    let z_plate = plate_height(piece, &base, &opts.support);
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for p in piece.points().map(|p| p.position).chain(base.iter().copied()) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let centre = 0.5 * (lo + hi);
    transform_piece(
        piece,
        &Transform { rotation: DMat3::IDENTITY, translation: DVec3::new(-centre.x, -centre.y, -z_plate) },
    );
    piece.checks.orient = Some(check_orient(piece, opts, tilt_bound(record)));
    Ok(())
}

/// The orientation check of a piece in its print frame (see [`OrientCheck`]), with the tilt
/// bound `max_tilt_deg`.
pub fn check_orient(piece: &Piece, opts: &OrientOptions, max_tilt_deg_allowed: f64) -> OrientCheck {
    let up = piece.transform.apply_vector(piece.up);
    let up_error_deg = if up.length() > 0.0 { cap_angle_deg(up, DVec3::Z) } else { 180.0 };
    let max_tilt_deg =
        piece.wall_paths().flat_map(|p| p.points.iter()).map(|p| cap_angle_deg(p.t, DVec3::Z)).fold(0.0, f64::max);
    let min_all = layer_points(piece).map(|p| p.position.z).fold(f64::INFINITY, f64::min);
    let min_first = piece
        .wall_paths()
        .filter(|p| p.strip == Some(0))
        .flat_map(|p| p.layer_points())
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
        max_tilt_allowed_deg: max_tilt_deg_allowed,
        first_strip_lowest: min_first <= min_all + 1e-9,
        below_first_path_mm: (first_path_min - min_all).max(0.0),
    }
}

/// The Orient stage: every piece in its print frame (module docs).
pub fn orient(shells: &Shells, opts: &OrientOptions) -> Result<OrientedPieces, FabError> {
    opts.validate()?;
    let mut pieces = shells.pieces.clone();
    let record = &shells.params.partition;
    pieces.par_iter_mut().enumerate().try_for_each(|(i, piece)| orient_piece(piece, i, opts, record))?;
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
