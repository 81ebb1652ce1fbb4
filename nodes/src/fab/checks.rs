//! Checks of fabrication data, independent of how it was made: library functions the stages
//! run (and store on every piece), the tests run on every mesh, and node wrappers may call.
//!
//! - [`check_layers`]: every wall point but the first path's rests on the path below (`p − h·T`
//!   is that path's point), `h` within the layer-height bounds and never ≤ 0, T unit and
//!   continuous along a path;
//! - [`check_walls`]: where both sides have a wall, the walls are `t − n` apart, U on its side;
//! - [`check_tolerance`]: faces removed only on the chosen side and only at patch boundaries, no
//!   face left without a wall on either side;
//! - [`check_support`]: the support reaches `z = 0` and the first wall path rests on its top;
//! - [`check_seams`]: no bead printed by two pieces of one side.
//!
//! The orientation and the ribs are checked by their stages ([`super::check_orient`],
//! [`super::check_ribs`]). A check never fails: it returns a verdict ([`super::verdicts`],
//! re-exported here) with its numbers and `ok()`. This module uses no stage and does not repair.

use std::collections::HashMap;

use glam::DVec3;

use super::beads::SegmentGrid;
use super::model::{PathKind, Piece, SegmentType};
use super::options::{in_bounds, OffsetOptions, PathOptions};
use super::{PieceStage, Shells};
use crate::mesh::{Family, SdqMesh};

pub use super::verdicts::*;

/// The distance from `q` to the nearest of the layer polylines: the paths with each rib
/// excursion put back as the wall point it replaced (halfway between where it leaves the wall
/// and where it returns), since the layer above stands on the wall path through the rung.
fn distance_to_paths<'a>(q: DVec3, polylines: impl Iterator<Item = &'a [super::PrintPoint]>) -> f64 {
    polylines.map(|pts| distance_to_polyline(q, &without_excursions(pts))).fold(f64::INFINITY, f64::min)
}

/// A path's points with every rib excursion (a wall point off its rung followed by rib points)
/// replaced by the wall point halfway between where it leaves and where it returns.
pub(crate) fn without_excursions(pts: &[super::PrintPoint]) -> Vec<super::PrintPoint> {
    let mut out = Vec::with_capacity(pts.len());
    let mut i = 0;
    while i < pts.len() {
        let p = pts[i];
        if p.segment != SegmentType::Rib && pts.get(i + 1).is_some_and(|q| q.segment == SegmentType::Rib) {
            let mut k = i + 1;
            while k + 1 < pts.len() && pts[k + 1].segment == SegmentType::Rib {
                k += 1;
            }
            out.push(super::PrintPoint { position: 0.5 * (p.position + pts[k].position), ..p });
            i = k + 1;
            continue;
        }
        out.push(p);
        i += 1;
    }
    out
}

/// Checks a piece's wall paths (module docs) against the layer-height bounds of `opts`. Works in
/// any frame (it only compares points of the piece with each other).
pub fn check_layers(piece: &Piece, opts: &PathOptions) -> LayerCheck {
    let mut c = LayerCheck {
        min_h: f64::INFINITY,
        max_h: 0.0,
        min_allowed_h: opts.min_h(),
        max_allowed_h: opts.max_h(),
        ..Default::default()
    };
    // Per strip, per (layer, rung), where the layer crosses the rung: its point there, or the
    // centre of its rib excursion there (halfway between where it leaves the wall and where it
    // returns); and per strip, per layer, its paths.
    let n_strips = piece.strips.len();
    let mut at: Vec<HashMap<(u32, u32), DVec3>> = vec![HashMap::new(); n_strips];
    let mut layer_paths: Vec<HashMap<u32, Vec<usize>>> = vec![HashMap::new(); n_strips];
    for (i, path) in piece.paths.iter().enumerate() {
        let (PathKind::Wall, Some(s)) = (path.kind, path.strip) else { continue };
        let Some(map) = at.get_mut(s as usize) else { continue };
        layer_paths[s as usize].entry(path.layer).or_default().push(i);
        let pts = &path.points;
        for (k, p) in pts.iter().enumerate() {
            let Some(r) = p.rung else { continue };
            let key = (path.layer, r);
            if map.contains_key(&key) {
                continue;
            }
            if p.segment != SegmentType::Rib {
                map.insert(key, p.position);
            } else if k >= 3 && pts.get(k + 1).is_none_or(|q| q.segment != SegmentType::Rib) {
                map.insert(key, 0.5 * (p.position + pts[k - 3].position));
            }
        }
    }
    // The top of each strip at each of its rungs' far vertices, for the strip above.
    let top_at: Vec<HashMap<u32, DVec3>> = piece
        .strips
        .iter()
        .enumerate()
        .map(|(k, strip)| {
            strip
                .rungs
                .iter()
                .enumerate()
                .filter_map(|(r, rung)| {
                    let n = strip.layers.get(r).copied().unwrap_or(strip.n_paths);
                    at[k].get(&(n, r as u32)).map(|&p| (rung.b, p))
                })
                .collect()
        })
        .collect();
    let mut prev_pos: Option<DVec3> = None;
    for path in &piece.paths {
        let (PathKind::Wall, Some(k)) = (path.kind, path.strip) else {
            prev_pos = path.points.last().map(|p| p.position);
            continue;
        };
        let k = k as usize;
        let Some(strip) = piece.strips.get(k) else { continue };
        let j = path.layer;
        let mut prev_t: Option<(DVec3, bool)> = None;
        for (idx, p) in path.points.iter().enumerate() {
            let from = prev_pos.replace(p.position);
            if p.segment == SegmentType::Wall {
                if let Some(q) = from {
                    let len = q.distance(p.position);
                    c.bead_length_mm += len;
                    if !in_bounds(p.h, opts) {
                        c.out_of_bounds_length_mm += len;
                    }
                }
            }
            // Rib excursions (the point leaving the wall and the rib points) are not layer points.
            let leaves = p.rung.is_none() && path.points.get(idx + 1).is_some_and(|q| q.segment == SegmentType::Rib);
            if p.segment == SegmentType::Rib || leaves {
                continue;
            }
            c.points += 1;
            if !(p.h.is_finite() && p.h > 0.0) {
                c.nonpositive_h += 1;
            } else {
                c.min_h = c.min_h.min(p.h);
                c.max_h = c.max_h.max(p.h);
            }
            if !in_bounds(p.h, opts) {
                c.out_of_bounds += 1;
            }
            if (p.t.length() - 1.0).abs() > 1e-9 {
                c.t_not_unit += 1;
            }
            let singular = p.rung.and_then(|r| strip.rungs.get(r as usize)).is_some_and(|x| x.singular);
            if let Some((q, q_singular)) = prev_t {
                let d: f64 = DVec3::dot(q, p.t);
                let turn = d.clamp(-1.0, 1.0).acos().to_degrees();
                if singular || q_singular {
                    c.t_reversals_at_singularities += (d <= 0.0) as u64;
                    c.max_t_turn_at_singularities_deg = c.max_t_turn_at_singularities_deg.max(turn);
                } else {
                    c.t_reversals += (d <= 0.0) as u64;
                    c.max_t_turn_deg = c.max_t_turn_deg.max(turn);
                }
            }
            prev_t = Some((p.t, singular));
            if k == 0 && j == 1 {
                c.first_path_points += 1;
                continue;
            }
            let rest = p.position - p.t * p.h;
            match p.rung {
                Some(r) => {
                    let under = if j > 1 {
                        at[k].get(&(j - 1, r)).copied()
                    } else if strip.rungs.get(r as usize).is_some_and(|x| x.supported) {
                        top_at[k - 1].get(&strip.rungs[r as usize].a).copied()
                    } else {
                        None
                    };
                    match under {
                        Some(u) => c.max_rest_error_mm = c.max_rest_error_mm.max(rest.distance(u)),
                        None => c.unsupported += 1,
                    }
                }
                None => {
                    // Between rungs: the nearest point of the layer below's paths (for a first
                    // layer, the paths of the strip below).
                    let below: Vec<&[super::PrintPoint]> = if j > 1 {
                        layer_paths[k]
                            .get(&(j - 1))
                            .into_iter()
                            .flatten()
                            .map(|&i| &piece.paths[i].points[..])
                            .collect()
                    } else {
                        layer_paths[k - 1].values().flatten().map(|&i| &piece.paths[i].points[..]).collect()
                    };
                    let d = distance_to_paths(rest, below.into_iter());
                    // A first layer over a stretch the strip below does not reach (where
                    // the strip's base is not the strip below's top) is printed on air, as
                    // its unsupported rungs are.
                    let on_air = !d.is_finite() || (j == 1 && d > MAX_REST_ERROR_BETWEEN_RUNGS * p.h);
                    if on_air {
                        c.unsupported += 1;
                    } else {
                        c.max_rest_error_between_rungs_mm = c.max_rest_error_between_rungs_mm.max(d);
                    }
                }
            }
        }
    }
    c.out_of_bounds_rungs = piece.strips.iter().map(|s| s.out_of_bounds_rungs as u64).sum();
    c.faces_not_crossed = piece.strips.iter().map(|s| s.faces_not_crossed as u64).sum();
    if c.min_h == f64::INFINITY {
        c.min_h = 0.0;
    }
    c
}

/// For every face printed by a U piece and a V piece: the distance between the two walls,
/// measured from the U wall quad's centroid to the V wall quad's centroid along the face normal,
/// and its sign (U must lie on its side, `+` for [`super::UWall::Front`]). One result per piece,
/// in order. Wall meshes are taken back to mesh coordinates with the pieces' transforms.
pub fn check_walls(mesh: &SdqMesh, pieces: &[Piece], opts: &OffsetOptions) -> Vec<WallCheck> {
    let n_f = mesh.num_faces();
    // face → (piece, local face) per side
    let mut at: [Vec<(u32, u32)>; 2] = [vec![(u32::MAX, 0); n_f], vec![(u32::MAX, 0); n_f]];
    for (i, p) in pieces.iter().enumerate() {
        if let Some(w) = &p.wall {
            for (lf, &f) in w.mesh_face.iter().enumerate() {
                at[p.side.index()][f as usize] = (i as u32, lf as u32);
            }
        }
    }
    let expected = opts.wall_distance();
    let sign = opts.signed_offset(Family::U).signum();
    let mut out: Vec<WallCheck> = pieces
        .iter()
        .map(|_| WallCheck {
            expected_mm: expected,
            min_distance_mm: f64::INFINITY,
            max_distance_mm: 0.0,
            ..Default::default()
        })
        .collect();
    let centroid = |piece: &Piece, lf: u32| -> DVec3 {
        let w = piece.wall.as_ref().expect("indexed walls exist");
        let inv = piece.transform.inverse();
        let q = w.faces[lf as usize];
        q.iter().map(|&v| inv.apply(w.positions[v as usize])).sum::<DVec3>() * 0.25
    };
    for (f, (&(pu, lu), &(pv, lv))) in at[0].iter().zip(&at[1]).enumerate() {
        if pu == u32::MAX || pv == u32::MAX {
            continue;
        }
        let n = mesh.face_normal(f as u32);
        let d = (centroid(&pieces[pu as usize], lu) - centroid(&pieces[pv as usize], lv)).dot(n) * sign;
        for pi in [pu, pv] {
            let c = &mut out[pi as usize];
            c.faces_compared += 1;
            if d <= 0.0 {
                c.wrong_side += 1;
            }
            c.min_distance_mm = c.min_distance_mm.min(d.abs());
            c.max_distance_mm = c.max_distance_mm.max(d.abs());
        }
    }
    for c in &mut out {
        if c.faces_compared == 0 {
            c.min_distance_mm = 0.0;
        }
    }
    out
}

/// What [`check_tolerance`] found.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ToleranceCheck {
    pub side: Option<Family>,
    pub removed_faces: u64,
    /// Removed faces on the side that must keep all its faces.
    pub removed_on_other_side: u64,
    /// Removed faces with no edge on a boundary between two patches of their side (apart from
    /// the ones `Tolerance` reports as removed to keep a strip in one piece).
    pub removed_not_at_boundary: u64,
    /// Faces that were in a patch of some side and now have no wall on either side.
    pub holes: u64,
    /// Boundaries between two patches of the chosen side, and those without a removed strip.
    pub boundaries: u64,
    pub boundaries_without_gap: u64,
}

impl ToleranceCheck {
    pub fn ok(&self) -> bool {
        self.removed_on_other_side == 0 && self.removed_not_at_boundary == 0 && self.holes == 0
    }
}

/// Checks what `Tolerance` removed (module docs).
pub fn check_tolerance(shells: &Shells) -> ToleranceCheck {
    let mesh = &*shells.mesh;
    let n_f = mesh.num_faces();
    let report = shells.tolerance.as_ref();
    let side = report.map(|r| r.side);
    let mut c = ToleranceCheck { side, ..Default::default() };
    let mut owner: [Vec<u32>; 2] = [vec![u32::MAX; n_f], vec![u32::MAX; n_f]];
    let mut printed = vec![0u8; n_f];
    let mut listed = vec![false; n_f];
    for (i, p) in shells.pieces.iter().enumerate() {
        for &f in &p.faces {
            owner[p.side.index()][f as usize] = i as u32;
            listed[f as usize] = true;
        }
        for f in p.printed_faces() {
            printed[f as usize] += 1;
        }
    }
    let extra: Vec<u32> = {
        let mut v: Vec<u32> =
            report.map(|r| r.removed.iter().flat_map(|s| s.extra_faces.iter().copied()).collect()).unwrap_or_default();
        v.sort_unstable();
        v
    };
    for p in &shells.pieces {
        for &f in &p.removed_faces {
            c.removed_faces += 1;
            if Some(p.side) != side {
                c.removed_on_other_side += 1;
                continue;
            }
            if extra.binary_search(&f).is_ok() {
                continue;
            }
            let own = &owner[p.side.index()];
            let at_boundary = (4 * f..4 * f + 4).any(|h| {
                mesh.twin(h).is_some_and(|t| {
                    let g = own[mesh.face(t) as usize];
                    g != u32::MAX && g != own[f as usize]
                })
            });
            if !at_boundary {
                c.removed_not_at_boundary += 1;
            }
        }
    }
    c.holes = (0..n_f).filter(|&f| listed[f] && printed[f] == 0).count() as u64;
    if let Some(r) = report {
        c.boundaries = r.boundaries as u64;
        c.boundaries_without_gap = r.skipped.len() as u64;
    }
    c
}

/// Segments of bead tops, for "what is under this point" queries.
type Segment = rstar::primitives::Line<[f64; 3]>;

fn segments(path: &super::PrintPath) -> impl Iterator<Item = Segment> + '_ {
    path.points
        .windows(2)
        .filter(|w| w[1].segment.extrudes())
        .map(|w| Segment::new(w[0].position.to_array(), w[1].position.to_array()))
}

/// The distance from `q` to the nearest segment of `tree`, if one is within `r`.
fn nearest_within(tree: &rstar::RTree<Segment>, q: DVec3, r: f64) -> Option<f64> {
    use rstar::PointDistance;
    tree.locate_within_distance(q.to_array(), r * r).map(|s| s.distance_2(&q.to_array()).sqrt()).reduce(f64::min)
}

/// The narrowest width of the convex hull of plan points (rotating the hull's edges).
fn narrowest_width(points: &[glam::DVec2]) -> f64 {
    let mut pts: Vec<glam::DVec2> = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| a.distance(*b) < 1e-9);
    if pts.len() < 3 {
        return 0.0;
    }
    let cross = |o: glam::DVec2, a: glam::DVec2, b: glam::DVec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<glam::DVec2> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &glam::DVec2>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    let n = hull.len();
    (0..n)
        .map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % n]);
            let e = (b - a).normalize_or_zero();
            hull.iter().map(|&p| (p - a).perp_dot(e).abs()).fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Checks a piece's support (module docs): the first support layer stands on `z = 0`, every
/// support point stands within half a bead of a support bead printed before it (`p − h·ẑ`), the
/// first wall path's points minus `h·T` lie on the support's beads, and the support is at most
/// [`super::support::MAX_HEIGHT_TO_WIDTH`] times as tall as its footprint is narrow. `box_mm` is
/// the reachable box.
pub fn check_support(piece: &Piece, box_mm: [f64; 3]) -> SupportCheck {
    let mut c = SupportCheck {
        min_bottom_z_mm: f64::INFINITY,
        min_piece_z_mm: f64::INFINITY,
        min_h: f64::INFINITY,
        ..Default::default()
    };
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    let mut tree: rstar::RTree<Segment> = rstar::RTree::new();
    let mut footprint: Vec<glam::DVec2> = Vec::new();
    let mut support_top = f64::NEG_INFINITY;
    for path in &piece.paths {
        for p in &path.points {
            lo = lo.min(p.position);
            hi = hi.max(p.position);
        }
        match path.kind {
            PathKind::Scaffold | PathKind::Platform => {
                if path.kind == PathKind::Scaffold {
                    c.scaffold_layers += 1;
                } else {
                    c.platform_layers += 1;
                }
                // A bead's footprint spans from where it starts (a path's first point, reached
                // by a travel) to where it ends.
                for (k, p) in path.points.iter().enumerate() {
                    if !p.segment.extrudes() {
                        let starts_bead = path.points.get(k + 1).is_some_and(|q| q.segment.extrudes());
                        if starts_bead && (p.position.z - p.h).abs() <= 1e-6 {
                            footprint.push(p.position.truncate());
                        }
                        continue;
                    }
                    c.width_mm = c.width_mm.max(p.w);
                    c.min_bottom_z_mm = c.min_bottom_z_mm.min(p.position.z - p.h);
                    c.min_h = c.min_h.min(p.h);
                    c.max_h = c.max_h.max(p.h);
                    support_top = support_top.max(p.position.z);
                    let below = p.position - DVec3::Z * p.h;
                    if below.z.abs() <= 1e-6 {
                        footprint.push(below.truncate());
                        continue;
                    }
                    let d = nearest_within(&tree, below, 0.5 * p.w + 1e-6);
                    if d.is_none() {
                        c.unsupported += 1;
                        let far = nearest_within(&tree, below, 10.0 * p.w).unwrap_or(f64::INFINITY);
                        c.max_overhang_mm = c.max_overhang_mm.max(far);
                    }
                }
                for s in segments(path) {
                    tree.insert(s);
                }
            }
            PathKind::Wall => {
                for p in &path.points {
                    c.min_piece_z_mm = c.min_piece_z_mm.min(p.position.z - p.h);
                }
            }
        }
    }
    c.max_gap_to_first_path_mm = match piece.first_wall_path() {
        Some(w) if tree.size() > 0 => piece.paths[w]
            .layer_points()
            .map(|p| nearest_within(&tree, p.position - p.t * p.h, f64::INFINITY).unwrap_or(f64::INFINITY))
            .fold(0.0, f64::max),
        _ => f64::INFINITY,
    };
    c.height_mm = support_top.max(0.0);
    // The beads' own width counts: a single straight bead stands on a strip `w` wide.
    c.footprint_width_mm = if footprint.is_empty() { 0.0 } else { narrowest_width(&footprint) + c.width_mm };
    if lo.is_finite() {
        c.extent_mm = (hi - lo).to_array();
    }
    c.fits_box = (0..3).all(|k| c.extent_mm[k] <= box_mm[k] + 1e-9) && lo.z >= -1e-6;
    for v in [&mut c.min_bottom_z_mm, &mut c.min_piece_z_mm, &mut c.min_h] {
        if *v == f64::INFINITY {
            *v = 0.0;
        }
    }
    c
}

/// Distance from `q` to the polyline through `points` (a single point counts as one).
pub(crate) fn distance_to_polyline(q: DVec3, points: &[super::PrintPoint]) -> f64 {
    if points.len() == 1 {
        return q.distance(points[0].position);
    }
    points
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0].position, w[1].position);
            let ab = b - a;
            let t =
                if ab.length_squared() > 0.0 { ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            q.distance(a + ab * t)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Sampling of the beads in [`check_seams`], as a share of its distance.
const SEAM_SAMPLE_SHARE: f64 = 0.25;

/// Cell of the bead grid of [`check_seams`], mm (a few beads' widths: each bead is listed in
/// few cells, each query looks at few beads).
const SEAM_CELL_MM: f64 = 2.0;

/// The centre of the bead under a print point: half its layer height down its T. Between two
/// points the bead's centre line runs from one's to the other's (the nozzle's height above the
/// layer below varies along the move from the one's layer height to the other's).
fn bead_centre(p: &super::PrintPoint) -> DVec3 {
    p.position - p.t * (0.5 * p.h)
}

/// One owner per seam: on the model assembled with each piece's transform, the wall and rib
/// beads (centre lines, half a layer height down T: [`bead_centre`]) of every piece against those of the other
/// pieces of its side, where their boxes (grown by `within`) meet. One result per piece.
pub fn check_seams(pieces: &[Piece], within: f64) -> Vec<SeamCheck> {
    let step = SEAM_SAMPLE_SHARE * within;
    // Per piece, its beads in the model frame: (from, to) of every wall and rib bead.
    let beads: Vec<Vec<(DVec3, DVec3)>> = pieces
        .iter()
        .map(|piece| {
            let to_model = piece.transform.inverse();
            let mut out = Vec::new();
            for path in piece.wall_paths() {
                for w in path.points.windows(2) {
                    if w[1].segment.extrudes() && matches!(w[1].segment, SegmentType::Wall | SegmentType::Rib) {
                        out.push((to_model.apply(bead_centre(&w[0])), to_model.apply(bead_centre(&w[1]))));
                    }
                }
            }
            out
        })
        .collect();
    let boxes: Vec<(DVec3, DVec3)> = beads
        .iter()
        .map(|b| {
            b.iter()
                .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &(a, c)| (lo.min(a).min(c), hi.max(a).max(c)))
        })
        .collect();
    let in_box = |k: usize, lo: DVec3, hi: DVec3| -> Vec<(DVec3, DVec3)> {
        beads[k].iter().copied().filter(|&(a, b)| !(a.max(b).cmplt(lo).any() || a.min(b).cmpgt(hi).any())).collect()
    };
    let mut out: Vec<SeamCheck> =
        pieces.iter().map(|_| SeamCheck { within_mm: within, ..Default::default() }).collect();
    let grow = DVec3::splat(within);
    for i in 0..pieces.len() {
        for j in i + 1..pieces.len() {
            if pieces[i].side != pieces[j].side || beads[i].is_empty() || beads[j].is_empty() {
                continue;
            }
            let (lo, hi) = (boxes[i].0.max(boxes[j].0) - grow, boxes[i].1.min(boxes[j].1) + grow);
            if lo.cmpgt(hi).any() {
                continue;
            }
            let (a, b) = (in_box(i, lo, hi), in_box(j, lo, hi));
            if a.is_empty() || b.is_empty() {
                continue;
            }
            let grid = |segments: &[(DVec3, DVec3)]| {
                let mut g = SegmentGrid::new(SEAM_CELL_MM.max(within));
                for &(p, q) in segments {
                    g.insert(p, q);
                }
                g
            };
            let overlap = |mine: &[(DVec3, DVec3)], theirs: &SegmentGrid| -> f64 {
                mine.iter().map(|&(p, q)| theirs.length_near(p, q, within, step)).sum()
            };
            let overlap_a = overlap(&a, &grid(&b));
            if overlap_a > 0.0 {
                let overlap_b = overlap(&b, &grid(&a));
                out[i].overlap_mm += overlap_a;
                out[i].with.push(pieces[j].name());
                out[j].overlap_mm += overlap_b;
                out[j].with.push(pieces[i].name());
            }
        }
    }
    out
}

/// [`failures`] with the pieces named.
pub fn named_failures(stage: &impl PieceStage) -> Vec<CheckFailure> {
    failures(stage).into_iter().map(|(i, problem)| CheckFailure { piece: stage.pieces()[i].name(), problem }).collect()
}

/// Every piece's stored checks that failed, as `(piece index, "check: what is wrong")` in plain
/// words, in piece order. Empty when every piece passes.
pub fn failures(stage: &impl PieceStage) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, p) in stage.pieces().iter().enumerate() {
        for (check, problem) in p.checks.problems() {
            out.push((i, format!("{check}: {problem}")));
        }
    }
    out
}
