//! Sacrificial support (the paper's Section 4.3, Fig. 7b): a platform wall under the first path,
//! braced by a scaffolding of linear hatch on the build plate — built so that it stands, and so
//! that every bead of it rests on the one below.
//!
//! **Base curve.** The first wall path rests on its strip's base side: the points `B_i = p − h·T`
//! of the first path, with the wall normals there. The platform's top is printed exactly there.
//!
//! **Where the plate goes.** Low enough that no wall pose brings the tool below it: every wall
//! point `p` with print direction T must be at least [`ToolModel::reach_below_tip`] (plus the
//! tool's clearance) above the plate; and at least `min_scaffold_height_mm` below the
//! platform's bottom. [`plate_height`] is that rule; `Orient` places pieces with it. Then the
//! moves between those points are sampled too (the hand-off from the support's last point to
//! the first wall point, every move between wall points, and out along each wall point's inward
//! normal by the rib depth, where `Ribs` may later take the tool; the axis turning evenly):
//! where the tool would dip below, the plate goes lower.
//!
//! **Platform.** A wall standing along the base curve, from the plate up to it: its top carries
//! the first path, its bottom stands on the plate beside the scaffold. The first layer's rib
//! excursions (after `Ribs`) reach past it into the hollow between the walls; `Ribs` stands a
//! pad under each ([`add_pads`]: a small wall from the plate, laid and ordered like the rest).
//!
//! **Scaffolding.** A zig-zag wall on the plate under the platform: its corners alternate a
//! half-width either side of the platform's middle at stations every `hatch_spacing_mm` along
//! the base curve, and each corner rises from the plate to the platform's bottom there. Its
//! width is at least `hatch_width_mm`, the platform's width plus a bead either side, and a
//! quarter of its height, so no support is more than four times as tall as its narrowest
//! footprint. The platform's walls cross its top at least every half spacing.
//!
//! **Layers.** Every support wall is a vertical ribbon laid like a strip (see `paths`) in planar
//! layers: layer `j` at `j·layer_height_mm` above the plate on every wall and at every corner or
//! point, the last one or two adapted so the wall ends exactly at its top (within the layer
//! bounds; `paths::PlanarLayers`); where the height changes, layers start and end on the way.
//! So the platform and the scaffold that crosses it lie level layer by layer. Each layer's beads
//! stand on the same wall's layer below (the same plan, lower by `h` along `+z`), the first
//! layers of both on the plate. Support is printed at its own speed (default 23 mm/s, the
//! paper's) with flow `h·w·v`; each wall's layers in their order, the walls interleaved by the
//! highest bead of their next layer, lowest first, so the nozzle never reaches below a
//! neighbour's top. The moves between support paths are [`SegmentType::SupportTransition`], the
//! move to the first wall path a [`SegmentType::Transition`]. This module does not check the
//! support against the piece beyond the plate clearance.

use std::collections::VecDeque;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::checks::check_support;
use super::model::{PathKind, Piece, PrintPath, SegmentType, Transform};
pub(crate) use super::options::plate_height;
pub use super::options::SupportOptions;
use super::orient::{base_curve, check_orient, tilt_bound, transform_piece, OrientOptions};
use super::paths::{lay_ribbon, link, PlanarLayers, Ribbon};
pub use super::verdicts::MAX_HEIGHT_TO_WIDTH;
use super::{summary, FabError, OrientedPieces, SupportedPieces};

/// Most support points of one piece: beyond it the support is refused (a hatch spacing far
/// below the bead width on a large piece would otherwise take minutes and gigabytes).
pub const MAX_SUPPORT_POINTS: usize = 2_000_000;

/// The support walls of a piece (module docs), in its current frame with the plate at `z_plate`:
/// (kind, ribbon) in the order they are listed.
fn support_ribbons(
    base: &[(DVec3, DVec3)],
    closed: bool,
    z_plate: f64,
    w: f64,
    inward: f64,
    opts: &SupportOptions,
) -> Vec<(PathKind, Ribbon)> {
    // Plan directions of the base curve: tangent and the inward side.
    let pts: Vec<DVec3> = base.iter().map(|b| b.0).collect();
    let platform = opts.platform_mm();
    let inward_at = |i: usize| -> DVec3 { base[i].1 * inward };
    let mut out = Vec::new();
    // The platform: a wall from the plate up to the base curve.
    let ends = pts.iter().map(|&top| (DVec3::new(top.x, top.y, z_plate), top)).collect();
    let normals = (0..pts.len()).map(|i| (inward_at(i), inward_at(i))).collect();
    out.push((PathKind::Platform, Ribbon { ends, normals, closed }));
    // The scaffold: a zig-zag under the platform.
    let plan: Vec<DVec2> = pts.iter().map(|p| p.truncate()).collect();
    let mut cum = vec![0.0];
    for w2 in plan.windows(2) {
        cum.push(cum.last().unwrap() + w2[0].distance(w2[1]));
    }
    if closed && plan.len() > 1 {
        cum.push(cum.last().unwrap() + plan[plan.len() - 1].distance(plan[0]));
    }
    let total = *cum.last().unwrap_or(&0.0);
    let plan_closed: Vec<DVec2> =
        if closed { plan.iter().copied().chain(plan.first().copied()).collect() } else { plan.clone() };
    let z_closed: Vec<f64> = if closed {
        pts.iter().map(|p| p.z).chain(pts.first().map(|p| p.z)).collect()
    } else {
        pts.iter().map(|p| p.z).collect()
    };
    let at = |s: f64| -> (DVec2, f64) {
        let s = if closed && total > 0.0 { s.rem_euclid(total) } else { s.clamp(0.0, total) };
        let i = cum.partition_point(|&c| c <= s).clamp(1, cum.len().max(2) - 1);
        let seg = cum[i] - cum[i - 1];
        let f = if seg > 0.0 { (s - cum[i - 1]) / seg } else { 0.0 };
        (plan_closed[i - 1].lerp(plan_closed[i], f), z_closed[i - 1] + (z_closed[i] - z_closed[i - 1]) * f)
    };
    let height = pts.iter().map(|p| p.z - z_plate).fold(0.0, f64::max);
    if height <= MAX_HEIGHT_TO_WIDTH * w {
        return out;
    }
    let width = opts.hatch_width_mm.max(height / MAX_HEIGHT_TO_WIDTH);
    let spacing = opts.hatch_spacing_mm.max(width * opts.hatch_spacing_mm / opts.hatch_width_mm);
    let stations: Vec<f64> = if total < 1e-9 {
        vec![0.0]
    } else if closed {
        let mut n = ((total / spacing).ceil() as usize).max(4);
        n += n % 2;
        (0..n).map(|i| total * i as f64 / n as f64).collect()
    } else {
        let n = ((total / spacing).ceil() as usize).max(1) + 1;
        (0..n).map(|i| total * i as f64 / (n - 1) as f64).collect()
    };
    let mut last_normal = DVec2::Y;
    let mut ends = Vec::with_capacity(stations.len());
    let mut normals = Vec::with_capacity(stations.len());
    for (k, &s) in stations.iter().enumerate() {
        let (c, z) = at(s);
        let delta = 0.5 * spacing.min(total.max(1e-9));
        let tangent = at(s + delta).0 - at(s - delta).0;
        let normal = if tangent.length() > 1e-9 { tangent.normalize().perp() } else { last_normal };
        last_normal = normal;
        let side = if k % 2 == 0 { 0.5 } else { -0.5 };
        let corner = c + normal * (side * width);
        ends.push((corner.extend(z_plate), corner.extend(z - platform)));
        normals.push((normal.extend(0.0), normal.extend(0.0)));
    }
    if stations.len() == 1 {
        // A base curve with no extent in plan: a small cross.
        let (c, z) = at(0.0);
        ends = [DVec2::X, DVec2::Y, -DVec2::X, -DVec2::Y]
            .iter()
            .map(|d| {
                let p = c + *d * (0.5 * width);
                (p.extend(z_plate), p.extend(z - platform))
            })
            .collect();
        normals = vec![(DVec3::X, DVec3::X); 4];
    }
    out.push((PathKind::Scaffold, Ribbon { ends, normals, closed: closed || stations.len() == 1 }));
    out
}

/// The ribbon with rungs added between any two whose heights differ by more than `step`, so
/// the layer count changes by at most one from rung to rung and no layer ends with a bead taller
/// than the largest layer (a steep top would otherwise end several layers in one face).
fn densified(r: Ribbon, step: f64) -> Ribbon {
    let m = r.ends.len();
    if m < 2 {
        return r;
    }
    let len = |e: &(DVec3, DVec3)| e.0.distance(e.1);
    let pairs = if r.closed { m } else { m - 1 };
    let mut ends = Vec::with_capacity(m);
    let mut normals = Vec::with_capacity(m);
    for i in 0..m {
        ends.push(r.ends[i]);
        normals.push(r.normals[i]);
        if i >= pairs {
            continue;
        }
        let k = (i + 1) % m;
        let extra = ((len(&r.ends[i]) - len(&r.ends[k])).abs() / step).ceil() as usize;
        for q in 1..extra {
            let f = q as f64 / extra as f64;
            ends.push((r.ends[i].0.lerp(r.ends[k].0, f), r.ends[i].1.lerp(r.ends[k].1, f)));
            normals.push((r.normals[i].0.lerp(r.normals[k].0, f), r.normals[i].1.lerp(r.normals[k].1, f)));
        }
    }
    Ribbon { ends, normals, closed: r.closed }
}

/// Adds the support to one oriented piece and places its plate at `z = 0`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn support_piece(
    piece: &mut Piece,
    index: usize,
    opts: &SupportOptions,
    orient: &OrientOptions,
    max_tilt_deg: f64,
    piece_speed: f64,
    rib_depth: f64,
    inward: f64,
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
    let w = opts.width_mm.unwrap_or(piece.paths[first].points[0].w);
    // The plate as the wall points ask, then lower where a move between them (or the hand-off
    // from the support's last point to the first wall point) brings the tool below it.
    let mut z_plate = plate_height(piece, &pts, opts);
    let mut passes = 0;
    let mut paths = loop {
        let paths = support_paths(piece, index, &base, closed, z_plate, w, inward, opts)?;
        let last_support = paths.last().and_then(|p: &PrintPath| p.points.last()).copied();
        // Every wall point, and out and back along its inward normal to where a rib excursion
        // (added later, by `Ribs`) may take the tool.
        let walls = piece.wall_paths().flat_map(|p| p.points.iter()).flat_map(|&p| {
            let out = super::PrintPoint { position: p.position + p.normal * (inward * rib_depth), ..p };
            [p, out, p]
        });
        let dip = tool_dip(last_support.into_iter().chain(walls), &opts.tool, z_plate);
        // What still dips after the last pass is the export's motion check to refuse.
        if dip <= 0.0 || passes == PLATE_PASSES {
            break paths;
        }
        z_plate -= dip + DIP_MARGIN_MM;
        passes += 1;
    };
    paths.append(&mut piece.paths);
    piece.paths = paths;
    link(&mut piece.paths, piece_speed, opts.speed_mm_s);
    transform_piece(piece, &Transform { rotation: glam::DMat3::IDENTITY, translation: DVec3::new(0.0, 0.0, -z_plate) });
    piece.summary = summary::summarize(piece);
    piece.checks.support = Some(check_support(piece, orient.box_mm));
    piece.checks.orient = Some(check_orient(piece, orient, max_tilt_deg));
    Ok(())
}

/// How many times the plate is lowered for the moves between wall points at most (the support
/// is laid again after each).
const PLATE_PASSES: usize = 4;

/// What the plate is lowered by beyond a measured dip, mm.
const DIP_MARGIN_MM: f64 = 0.5;

/// How far (mm) the tool would reach below `z_plate` plus its clearance on the moves between
/// consecutive `points` (the tip moving straight, its axis turning evenly from one point's T to
/// the next's; sampled every 2 mm and 2°); 0 or less when it stays clear.
fn tool_dip(points: impl Iterator<Item = super::PrintPoint>, tool: &crate::tool::ToolModel, z_plate: f64) -> f64 {
    let reach = tool.reach();
    let mut worst = f64::NEG_INFINITY;
    let mut prev: Option<super::PrintPoint> = None;
    for p in points {
        if let Some(q) = prev {
            let turn = q.t.angle_between(p.t).to_degrees();
            let n = crate::tool::samples_along(q.position.distance(p.position), turn, 2.0, 2.0);
            for k in 0..=n {
                let f = k as f64 / n as f64;
                let axis = q.t.lerp(p.t, f).normalize_or_zero();
                let tip = q.position.lerp(p.position, f);
                let low = tip.z - reach.below_tip(axis.z.clamp(-1.0, 1.0)) - tool.clearance_mm;
                worst = worst.max(z_plate - low);
            }
        }
        prev = Some(p);
    }
    worst
}

/// The support paths of a piece with the plate at `z_plate`, lowest layers first.
#[allow(clippy::too_many_arguments)]
fn support_paths(
    piece: &Piece,
    index: usize,
    base: &[(DVec3, DVec3)],
    closed: bool,
    z_plate: f64,
    w: f64,
    inward: f64,
    opts: &SupportOptions,
) -> Result<Vec<PrintPath>, FabError> {
    let layer_opts = opts.layers(w);
    let planar = PlanarLayers { h: opts.layer_height_mm, min: opts.min_layer_height_mm, max: opts.max_layer_height_mm };
    // Lay every support wall; print each wall's layers in their order, the walls interleaved by
    // the highest bead of their next layer (lowest first). The walls cross and each is laid with
    // its own layer heights, so their layers drift apart with height; ordering by the lowest
    // bottom let one wall's layer run far ahead of the other's, and the nozzle brush its top.
    // Per wall, its layers in order, each with its highest bead.
    let mut walls: Vec<VecDeque<(f64, PrintPath)>> = Vec::new();
    let mut count = 0usize;
    for (kind, ribbon) in support_ribbons(base, closed, z_plate, w, inward, opts) {
        let ribbon = densified(ribbon, opts.layer_height_mm);
        let mut cursor = None;
        let layers = lay_ribbon(&ribbon, &layer_opts, &mut cursor, &|_| false, None, Some(planar))
            .map_err(|_| FabError::piece("support", index, piece, "has a support wall of zero height"))?
            .layers;
        count += layers.iter().map(|l| l.points.len()).sum::<usize>();
        if count > MAX_SUPPORT_POINTS {
            return Err(FabError::piece(
                "support",
                index,
                piece,
                format!(
                    "would need more than {MAX_SUPPORT_POINTS} support points (raise `hatch_spacing_mm` or `layer_height_mm`)"
                ),
            ));
        }
        walls.push(wall_layers(kind, layers));
    }
    Ok(lowest_first(walls))
}

/// The highest bead of a path.
fn top(path: &PrintPath) -> f64 {
    path.points.iter().map(|p| p.position.z).fold(f64::NEG_INFINITY, f64::max)
}

/// One support wall's layers as support paths of `kind`, in order, each with its highest bead.
fn wall_layers(kind: PathKind, layers: Vec<super::paths::Laid>) -> VecDeque<(f64, PrintPath)> {
    let segment = if kind == PathKind::Platform { SegmentType::Platform } else { SegmentType::Scaffold };
    layers
        .into_iter()
        .map(|l| {
            let points = l.points.into_iter().map(|p| super::PrintPoint { segment, ..p }).collect();
            let path = PrintPath { kind, strip: None, layer: 0, closed: l.closed, points };
            (top(&path), path)
        })
        .collect()
}

/// Every wall's layers in their order, the walls interleaved by the highest bead of their next
/// layer, lowest first (module docs, "Layers"); numbered from 1 per kind (platform, scaffold).
fn lowest_first(mut walls: Vec<VecDeque<(f64, PrintPath)>>) -> Vec<PrintPath> {
    let mut out = Vec::with_capacity(walls.iter().map(|w| w.len()).sum());
    while let Some(next) =
        (0..walls.len()).filter(|&k| !walls[k].is_empty()).min_by(|&a, &b| walls[a][0].0.total_cmp(&walls[b][0].0))
    {
        out.push(walls[next].pop_front().expect("a wall with layers left").1);
    }
    let mut layer_no = [0u32; 2];
    for path in &mut out {
        let k = (path.kind == PathKind::Platform) as usize;
        layer_no[k] += 1;
        path.layer = layer_no[k];
    }
    out
}

/// Adds support columns (rib pads) to a piece already supported, in its print frame (plate at
/// `z = 0`): one per polyline of `footprints`, the bottoms of beads laid later that would hang
/// over air (the first layer's rib excursions, which reach past the platform into the hollow).
/// Each is a wall standing on the plate under its polyline, laid in the planar support layers
/// like the other support walls, its layers printed among theirs by height (lowest first, each
/// wall's in order); then the support paths are linked and checked again.
pub(crate) fn add_pads(
    piece: &mut Piece,
    index: usize,
    footprints: &[Vec<DVec3>],
    opts: &SupportOptions,
    box_mm: [f64; 3],
    piece_speed: f64,
) -> Result<(), FabError> {
    if footprints.is_empty() {
        return Ok(());
    }
    let split = piece.paths.iter().position(|p| p.kind == PathKind::Wall).unwrap_or(piece.paths.len());
    let Some(w) = piece.paths[split..].iter().flat_map(|p| p.points.first()).map(|p| p.w).next() else {
        return Ok(());
    };
    let w = opts.width_mm.unwrap_or(w);
    let layer_opts = opts.layers(w);
    let planar = PlanarLayers { h: opts.layer_height_mm, min: opts.min_layer_height_mm, max: opts.max_layer_height_mm };
    // The support already laid is one sequence: its order stays, the pads' layers go in by height.
    let mut walls: Vec<VecDeque<(f64, PrintPath)>> =
        vec![piece.paths[..split].iter().map(|p| (top(p), p.clone())).collect()];
    for footprint in footprints {
        if footprint.len() < 2 || footprint.iter().any(|q| q.z <= 0.0) {
            continue;
        }
        let ends = footprint.iter().map(|&q| (DVec3::new(q.x, q.y, 0.0), q)).collect();
        let normal = |i: usize| {
            let a = footprint[i.saturating_sub(1)];
            let b = footprint[(i + 1).min(footprint.len() - 1)];
            let n = (b - a).truncate().perp().normalize_or_zero().extend(0.0);
            (n, n)
        };
        let normals = (0..footprint.len()).map(normal).collect();
        let ribbon = densified(Ribbon { ends, normals, closed: false }, opts.layer_height_mm);
        let layers = lay_ribbon(&ribbon, &layer_opts, &mut None, &|_| false, None, Some(planar))
            .map_err(|_| FabError::piece("support", index, piece, "has a rib pad of zero height"))?
            .layers;
        walls.push(wall_layers(PathKind::Platform, layers));
    }
    let mut support = lowest_first(walls);
    support.extend(piece.paths.drain(split..));
    piece.paths = support;
    link(&mut piece.paths, piece_speed, opts.speed_mm_s);
    piece.checks.support = Some(check_support(piece, box_mm));
    Ok(())
}

/// The Support stage: support paths first in every piece (module docs).
pub fn support(oriented: &OrientedPieces, opts: &SupportOptions) -> Result<SupportedPieces, FabError> {
    opts.validate()?;
    let orient = oriented.params.orient.unwrap_or_default();
    let piece_speed = oriented.params.paths.speed_mm_s;
    let bound = tilt_bound(&oriented.params.partition);
    let offset = oriented.params.offset;
    let mut pieces = oriented.pieces.clone();
    pieces.par_iter_mut().enumerate().try_for_each(|(i, piece)| {
        let inward = offset.map(|o| -o.signed_offset(piece.side).signum()).unwrap_or(1.0);
        let rib_depth = offset.map(|o| super::options::rib_depth(&o)).unwrap_or(0.0);
        support_piece(piece, i, opts, &orient, bound, piece_speed, rib_depth, inward)
    })?;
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
