//! Sacrificial support (the paper's Section 4.3, Fig. 7b): a platform of layered offsets of the
//! first path, standing on a scaffolding of planar linear hatch layers on the build plate.
//!
//! **Base curve.** The first wall path rests on its strip's base side: the points `p − h·T` of
//! the first path, `B_0 … B_m` in its print order. The platform's top layer is printed exactly
//! there, so the first wall path rests on it.
//!
//! **Platform.** `K` layers between the plate-parallel plane `z = z_b` and the base curve: layer
//! `k = 1..=K` passes through `(B_i.x, B_i.y, z_b + (k/K)(B_i.z − z_b))`, so its layer height at
//! point `i` is `(B_i.z − z_b)/K` (the layers are the base curve's vertical offsets, flattening
//! towards the plane), T is `+z`, and layer `K` is the base curve itself. `K` and `z_b` are the
//! smallest that keep every platform layer height within the support's layer-height bounds
//! (`K ≥ ΔB_z / (max − min)`, at least `min_platform_layers`), with the mean as close to the
//! target as those bounds allow. Open base curves are printed back and forth, the top layer
//! ending where the first wall path starts; closed ones as loops.
//!
//! **Scaffolding.** Planar layers from the plate up to `z_b`, the same number of equal layers
//! (at most the maximum layer height each); each layer is a linear hatch across the base
//! curve's footprint: at stations every `hatch_spacing_mm` along the curve's plan, a line of
//! `hatch_width_mm` across it, joined into one meander (odd layers run back). The plate is
//! placed `min_scaffold_height_mm` below `z_b`, or lower if the piece dips within
//! `clearance_mm` of it.
//!
//! Support is printed at its own speed (default 23 mm/s, the paper's) with flow `h·w·v`; the
//! moves between support layers are [`SegmentType::SupportTransition`], the move from the
//! platform's top to the first wall path a [`SegmentType::Transition`]. The support's volume is
//! Σ h·w·length over its paths (see `summary`). This module does not check collisions of the
//! platform with the piece beyond the clearance to the plate.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::checks::check_support;
use super::model::{PathKind, Piece, PrintPath, PrintPoint, SegmentType, Transform};
use super::orient::{base_curve, check_orient, tilt_bound, transform_piece, OrientOptions};
use super::paths::link;
use super::{summary, FabError, OrientedPieces, SupportedPieces};

/// Parameters of [`support()`] (and of the support `Orient` plans). Units mm and mm/s.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SupportOptions {
    /// Tool speed on support (default 23 mm/s, the paper's).
    pub speed_mm_s: f64,
    /// Target, smallest and largest support layer height (defaults 2, 1, 3 mm).
    pub layer_height_mm: f64,
    pub min_layer_height_mm: f64,
    pub max_layer_height_mm: f64,
    /// Bead width; `None` is the wall's width.
    pub width_mm: Option<f64>,
    /// Fewest platform layers (default 3).
    pub min_platform_layers: u32,
    /// Least scaffolding height under the platform (default 10 mm).
    pub min_scaffold_height_mm: f64,
    /// Least distance between the plate and any wall point (default 5 mm).
    pub clearance_mm: f64,
    /// Distance between hatch lines along the curve (default 7.5 mm = 3n).
    pub hatch_spacing_mm: f64,
    /// Length of a hatch line across the curve (default 15 mm = 6n).
    pub hatch_width_mm: f64,
}

impl Default for SupportOptions {
    fn default() -> Self {
        SupportOptions {
            speed_mm_s: 23.0,
            layer_height_mm: 2.0,
            min_layer_height_mm: 1.0,
            max_layer_height_mm: 3.0,
            width_mm: None,
            min_platform_layers: 3,
            min_scaffold_height_mm: 10.0,
            clearance_mm: 5.0,
            hatch_spacing_mm: 7.5,
            hatch_width_mm: 15.0,
        }
    }
}

impl SupportOptions {
    pub fn validate(&self) -> Result<(), FabError> {
        let positive = |parameter: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FabError::invalid("support", parameter, "a finite number > 0", v))
            }
        };
        positive("speed_mm_s", self.speed_mm_s)?;
        positive("layer_height_mm", self.layer_height_mm)?;
        positive("min_layer_height_mm", self.min_layer_height_mm)?;
        positive("max_layer_height_mm", self.max_layer_height_mm)?;
        positive("hatch_spacing_mm", self.hatch_spacing_mm)?;
        positive("hatch_width_mm", self.hatch_width_mm)?;
        if let Some(w) = self.width_mm {
            positive("width_mm", w)?;
        }
        if self.min_layer_height_mm >= self.max_layer_height_mm {
            return Err(FabError::invalid(
                "support",
                "min_layer_height_mm",
                format!("less than max_layer_height_mm = {}", self.max_layer_height_mm),
                self.min_layer_height_mm,
            ));
        }
        if !(self.min_layer_height_mm..=self.max_layer_height_mm).contains(&self.layer_height_mm) {
            return Err(FabError::invalid(
                "support",
                "layer_height_mm",
                format!("within [{}, {}]", self.min_layer_height_mm, self.max_layer_height_mm),
                self.layer_height_mm,
            ));
        }
        if !(self.min_scaffold_height_mm.is_finite() && self.min_scaffold_height_mm >= self.min_layer_height_mm) {
            return Err(FabError::invalid(
                "support",
                "min_scaffold_height_mm",
                format!("at least min_layer_height_mm = {}", self.min_layer_height_mm),
                self.min_scaffold_height_mm,
            ));
        }
        if !(self.clearance_mm.is_finite() && self.clearance_mm >= 0.0) {
            return Err(FabError::invalid("support", "clearance_mm", "a finite number ≥ 0", self.clearance_mm));
        }
        if self.min_platform_layers == 0 {
            return Err(FabError::invalid("support", "min_platform_layers", "at least 1", 0));
        }
        Ok(())
    }
}

/// Where the support goes, in the piece's current frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Plan {
    /// The build plate.
    pub z_plate: f64,
    /// The platform's flat bottom (the scaffolding's top).
    pub z_base: f64,
    pub platform_layers: u32,
    pub scaffold_layers: u32,
}

/// Plans the support under a base curve (module docs); `piece_min_z` is the lowest bottom of
/// the piece's beads.
pub(crate) fn plan(base: &[DVec3], piece_min_z: f64, opts: &SupportOptions) -> Plan {
    let (lo_h, hi_h, target) = (opts.min_layer_height_mm, opts.max_layer_height_mm, opts.layer_height_mm);
    let zb_min = base.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let zb_max = base.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let (zb_min, zb_max) = if zb_min.is_finite() { (zb_min, zb_max) } else { (0.0, 0.0) };
    let spread = zb_max - zb_min;
    let d_mean = base.iter().map(|p| p.z - zb_min).sum::<f64>() / base.len().max(1) as f64;
    let k = ((spread / (hi_h - lo_h)) * (1.0 - 1e-12)).ceil().max(opts.min_platform_layers as f64);
    // m = z_b_min − z_base, within [k·lo, k·hi − spread], mean layer near the target.
    let m = (k * target - d_mean).clamp(k * lo_h, (k * hi_h - spread).max(k * lo_h));
    let z_base = zb_min - m;
    let piece_min_z = if piece_min_z.is_finite() { piece_min_z } else { z_base };
    let z_plate = (z_base - opts.min_scaffold_height_mm).min(piece_min_z - opts.clearance_mm);
    let height = z_base - z_plate;
    let s = ((height / hi_h) * (1.0 - 1e-12)).ceil().max(1.0);
    Plan { z_plate, z_base, platform_layers: k as u32, scaffold_layers: s as u32 }
}

/// A point of a planar curve at arc length `s` (closed curves wrap).
fn at_length(pts: &[DVec2], cum: &[f64], s: f64, closed: bool) -> DVec2 {
    let total = *cum.last().unwrap_or(&0.0);
    let s = if closed && total > 0.0 { s.rem_euclid(total) } else { s.clamp(0.0, total) };
    let i = cum.partition_point(|&c| c <= s).clamp(1, cum.len().max(2) - 1);
    let (a, b) = (pts[i - 1], pts[i]);
    let seg = cum[i] - cum[i - 1];
    if seg > 0.0 {
        a.lerp(b, (s - cum[i - 1]) / seg)
    } else {
        a
    }
}

/// The hatch meander of one scaffold layer, in plan (module docs).
fn hatch(base: &[DVec3], closed: bool, opts: &SupportOptions) -> Vec<(DVec2, DVec2)> {
    let mut pts: Vec<DVec2> = base.iter().map(|p| p.truncate()).collect();
    pts.dedup_by(|a, b| a.distance(*b) < 1e-9);
    if closed && pts.len() > 1 && pts[0].distance(pts[pts.len() - 1]) > 1e-9 {
        pts.push(pts[0]);
    }
    let mut cum = vec![0.0];
    for w in pts.windows(2) {
        cum.push(cum.last().unwrap() + w[0].distance(w[1]));
    }
    let total = *cum.last().unwrap();
    let half = 0.5 * opts.hatch_width_mm;
    if pts.len() < 2 || total < 1e-9 {
        // A curve with no extent in plan: one small cross of hatch lines.
        let c = pts.first().copied().unwrap_or(DVec2::ZERO);
        return vec![
            (c - DVec2::X * half, DVec2::Y),
            (c + DVec2::X * half, DVec2::Y),
            (c + DVec2::Y * half, DVec2::X),
            (c - DVec2::Y * half, DVec2::X),
        ];
    }
    let spacing = opts.hatch_spacing_mm;
    let stations: Vec<f64> = if closed {
        let mut n = ((total / spacing).round() as usize).max(4);
        n += n % 2;
        (0..n).map(|i| total * i as f64 / n as f64).collect()
    } else {
        let n = ((total / spacing).round() as usize).max(1) + 1;
        (0..n).map(|i| total * i as f64 / (n - 1) as f64).collect()
    };
    let delta = 0.5 * spacing.min(total);
    let mut out = Vec::with_capacity(2 * stations.len() + 1);
    let mut last_normal = DVec2::Y;
    for (i, &s) in stations.iter().enumerate() {
        let c = at_length(&pts, &cum, s, closed);
        let tangent = at_length(&pts, &cum, s + delta, closed) - at_length(&pts, &cum, s - delta, closed);
        let normal = if tangent.length() > 1e-9 { tangent.normalize().perp() } else { last_normal };
        last_normal = normal;
        let (l, r) = (c - normal * half, c + normal * half);
        if i % 2 == 0 {
            out.push((l, normal));
            out.push((r, normal));
        } else {
            out.push((r, normal));
            out.push((l, normal));
        }
    }
    if closed {
        out.push(out[0]);
    }
    out
}

/// Builds the support paths of a piece whose base curve is `base` (with normals), per `plan`.
fn support_paths(base: &[(DVec3, DVec3)], closed: bool, plan: &Plan, w: f64, opts: &SupportOptions) -> Vec<PrintPath> {
    let v = opts.speed_mm_s;
    let mut paths = Vec::new();
    let pts: Vec<DVec3> = base.iter().map(|b| b.0).collect();
    let meander = hatch(&pts, closed, opts);
    let s_n = plan.scaffold_layers;
    let h_s = (plan.z_base - plan.z_plate) / s_n as f64;
    for s in 1..=s_n {
        let z = if s == s_n { plan.z_base } else { plan.z_plate + s as f64 * h_s };
        let make = |(p, n): &(DVec2, DVec2)| PrintPoint {
            position: p.extend(z),
            t: DVec3::Z,
            normal: n.extend(0.0),
            h: h_s,
            w,
            speed: v,
            flow: h_s * w * v,
            segment: SegmentType::Scaffold,
            rung: None,
        };
        let points: Vec<PrintPoint> = if s % 2 == 1 || closed {
            meander.iter().map(make).collect()
        } else {
            meander.iter().rev().map(make).collect()
        };
        paths.push(PrintPath { kind: PathKind::Scaffold, strip: None, layer: s, closed, points });
    }
    let k_n = plan.platform_layers;
    for k in 1..=k_n {
        let f = k as f64 / k_n as f64;
        let make = |(b, n): &(DVec3, DVec3)| {
            let h = (b.z - plan.z_base) / k_n as f64;
            let z = if k == k_n { b.z } else { plan.z_base + f * (b.z - plan.z_base) };
            PrintPoint {
                position: DVec3::new(b.x, b.y, z),
                t: DVec3::Z,
                normal: *n,
                h,
                w,
                speed: v,
                flow: h * w * v,
                segment: SegmentType::Platform,
                rung: None,
            }
        };
        // The top layer ends at the first wall path's start (B_0): open curves run backwards on
        // layers K, K − 2, …; closed loops start and end at B_0.
        let points: Vec<PrintPoint> = if closed || (k_n - k) % 2 == 1 {
            base.iter().map(make).collect()
        } else {
            base.iter().rev().map(make).collect()
        };
        paths.push(PrintPath { kind: PathKind::Platform, strip: None, layer: k, closed, points });
    }
    paths
}

/// Adds the support to one oriented piece and places its plate at `z = 0`.
pub(crate) fn support_piece(
    piece: &mut Piece,
    index: usize,
    opts: &SupportOptions,
    orient: &OrientOptions,
    max_tilt_deg: f64,
    piece_speed: f64,
) -> Result<(), FabError> {
    if piece.paths.iter().any(|p| p.kind != PathKind::Wall) {
        return Err(FabError::piece("support", index, piece, "already has support paths"));
    }
    let base = base_curve(piece);
    if base.is_empty() {
        return Err(FabError::piece("support", index, piece, "has no first wall path to support"));
    }
    let first = piece.first_wall_path().expect("a base curve needs a first path");
    let closed = piece.paths[first].closed;
    let pts: Vec<DVec3> = base.iter().map(|b| b.0).collect();
    let min_z =
        piece.wall_paths().flat_map(|p| p.points.iter()).map(|p| p.position.z - p.h).fold(f64::INFINITY, f64::min);
    let plan = plan(&pts, min_z, opts);
    let w = opts.width_mm.unwrap_or(piece.paths[first].points[0].w);
    let mut paths = support_paths(&base, closed, &plan, w, opts);
    paths.append(&mut piece.paths);
    piece.paths = paths;
    link(&mut piece.paths, piece_speed, opts.speed_mm_s);
    transform_piece(
        piece,
        &Transform { rotation: glam::DMat3::IDENTITY, translation: DVec3::new(0.0, 0.0, -plan.z_plate) },
    );
    // Exact plate: the first scaffold layer's bottom is z = 0.
    piece.summary = summary::summarize(piece);
    piece.checks.support = Some(check_support(piece, orient.box_mm));
    piece.checks.orient = Some(check_orient(piece, orient, max_tilt_deg));
    Ok(())
}

/// The Support stage: support paths first in every piece (module docs).
pub fn support(oriented: &OrientedPieces, opts: &SupportOptions) -> Result<SupportedPieces, FabError> {
    opts.validate()?;
    let orient = oriented.params.orient.unwrap_or_default();
    let piece_speed = oriented.params.paths.speed_mm_s;
    let bound = tilt_bound(&oriented.params.partition);
    let mut pieces = oriented.pieces.clone();
    pieces
        .par_iter_mut()
        .enumerate()
        .try_for_each(|(i, piece)| support_piece(piece, i, opts, &orient, bound, piece_speed))?;
    let mut params = oriented.params.clone();
    params.support = Some(*opts);
    Ok(SupportedPieces {
        mesh: oriented.mesh.clone(),
        params,
        pieces,
        screws: oriented.screws.clone(),
        tolerance: oriented.tolerance.clone(),
    })
}
