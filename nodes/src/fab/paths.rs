//! Print paths (the paper's Section 3.1): each strip of a piece subdivided into N paths.
//!
//! **Subdivision.** Strip `k`'s rung `i` runs from `a_i` (on the side the strip rests on: the
//! previous strip, or for the first strip the support) to `b_i` (the side the next strip rests
//! on). Path `j = 1..=N` passes through `a_i + (j/N)(b_i − a_i)` on every rung, so the last path
//! of a strip lies on its far side, which is where the next strip's paths start from. Per point:
//!
//! - **T** = `(b_i − a_i)/|b_i − a_i|`, the rung direction from the previous strip towards the
//!   next: unit, and continuous along a path as the rungs are;
//! - **h** = `|b_i − a_i| / N`, exactly the distance along T to the path below (the previous
//!   path of the strip, or, for the strip's first path, the previous strip's last path, which
//!   runs through `a_i`). The first path of a piece rests on the support: its `h` is its
//!   distance to the strip's base side `a_0 a_1 …`, which is where the support platform's top
//!   layer is printed (see `support`), so it is an ordinary layer height;
//! - **w** the layer width (constant), **speed** the piece speed, **flow** = h · w · speed;
//! - **normal**: the vertex normals of `a_i` and `b_i` interpolated (see `offset`).
//!
//! **N per strip** is chosen from the rung lengths `L_i` so that `h_i = L_i / N` lies in
//! `[min_layer_height, max_layer_height]` on every rung, as close as possible to the target
//! (`round(mean L / target)`, clamped into the feasible range). When no N does it (the strip's
//! rungs differ by more than the ratio of the bounds, or a rung is shorter than the minimum),
//! N is the smallest that keeps every layer at most `max_layer_height` (a too-thick layer
//! would not bond; a thin one is merely slow), and the rungs left below the minimum are counted
//! in [`StripGeom::out_of_bounds_rungs`] and in the layer check. `h` is never zero: a rung of
//! zero length is an error.
//!
//! **Beads across T.** A bead is laid across its T, never along it: where a layer would run
//! within 45° of T between two rungs (a sheared face next to a singularity or a cut, its rungs
//! offset along themselves), no layer of the strip from its second on crosses that face (the
//! piece's first layer, the base its support carries, does): the runs end at the face's rungs,
//! the layers above bridge it, and the strip counts it in [`StripGeom::faces_not_crossed`]. A
//! partial layer's taper stops before such a move. Otherwise the nozzle would plunge through
//! the bead it has just laid. Support ribbons, vertical with their layers following a sloping
//! top, are laid without this rule.
//!
//! **One uninterrupted sequence.** The paths of a piece are printed strip by strip, first to
//! last. Open strips are printed back and forth (path `j + 1` starts where path `j` ended), and
//! a strip's first path starts at the end of the strip nearest to where the previous path ended.
//! A closed strip's paths are closed loops (first point repeated at the end) starting at the
//! rung nearest to that point. Consecutive paths are joined by a straight **transition** move
//! without extrusion at the piece's speed (tagged [`SegmentType::Transition`] on the first point
//! of the next path): within a strip it is the step of one layer height along T at the strip's
//! end or seam; between strips it goes from the end of one strip's last path to the start of
//! the next one's first.
//!
//! This module works on any surface given by vertex positions (the mid surface here; the
//! offset walls in `offset`). It does not offset, orient, or add support or ribs.

use glam::DVec3;
use rayon::prelude::*;

use super::checks;
use super::layout::{strip_geoms, Layout, SideIndex, StripSpec};
use super::model::{PathKind, Piece, PieceChecks, PrintPath, PrintPoint, SegmentType, StripGeom, Transform};
use super::options::OffsetOptions;
use super::options::{in_bounds, BOUND_SLACK};
pub use super::options::{PathMode, PathOptions};
use super::{summary, FabError, FabParams, PathSet};
use crate::mesh::normals::{vertex_normals, VertexNormals};
use crate::mesh::{Family, SdqMesh};

/// The surface paths are traced on: mesh vertices moved by `offset` along their offset
/// directions (see `offset`).
pub(crate) struct Surface<'a> {
    pub mesh: &'a SdqMesh,
    pub normals: &'a VertexNormals,
    /// Signed distance along the normals (0: the mid surface).
    pub offset: f64,
}

impl Surface<'_> {
    #[inline]
    pub fn pos(&self, v: u32) -> DVec3 {
        self.mesh.positions[v as usize] + self.normals.offset[v as usize] * self.offset
    }
}

/// The number of paths for a strip whose rungs have `lengths`, and how many rungs it leaves
/// outside the bounds (see the module docs).
pub fn choose_n(lengths: &[f64], opts: &PathOptions) -> (u32, u32) {
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, 0.0f64, 0.0);
    for &l in lengths {
        lo = lo.min(l);
        hi = hi.max(l);
        sum += l;
    }
    let mean = sum / lengths.len().max(1) as f64;
    let n_lo = ((hi / opts.max_h()) * (1.0 - BOUND_SLACK)).ceil().max(1.0);
    let n_hi = ((lo / opts.min_h()) * (1.0 + BOUND_SLACK)).floor();
    let target = (mean / opts.layer_height_mm).round().max(1.0);
    let n = if n_lo <= n_hi { target.clamp(n_lo, n_hi) } else { n_lo };
    let n = n.min(u32::MAX as f64) as u32;
    let out = lengths.iter().filter(|&&l| !in_bounds(l / n as f64, opts)).count() as u32;
    (n, out)
}

/// Per rung of a strip, how many layers it is divided into (module docs), and how many rungs
/// no count keeps within the bounds.
pub fn layer_counts(lengths: &[f64], opts: &PathOptions) -> (Vec<u32>, u32) {
    let out_of_bounds =
        |n: &[u32]| lengths.iter().zip(n).filter(|(&l, &n)| !in_bounds(l / n as f64, opts)).count() as u32;
    if opts.mode == PathMode::Uniform || lengths.is_empty() {
        let (n, out) = choose_n(lengths, opts);
        return (vec![n; lengths.len()], out);
    }
    let (lo, hi, target) = (opts.min_h(), opts.max_h(), opts.layer_height_mm);
    // The count nearest the target that keeps h in the bounds (or, on a rung narrower than the
    // smallest layer, one layer).
    let best = |l: f64| -> u32 {
        let n_lo = ((l / hi) * (1.0 - BOUND_SLACK)).ceil().max(1.0);
        let n_hi = ((l / lo) * (1.0 + BOUND_SLACK)).floor().max(1.0);
        let t = (l / target).round().max(1.0);
        (if n_lo <= n_hi { t.clamp(n_lo, n_hi) } else { n_lo }).min(u32::MAX as f64) as u32
    };
    // Keep the previous rung's count while its layers stay within halfway between the target
    // and the bounds: fewer changes, fewer partial paths.
    let (keep_lo, keep_hi) = (0.5 * (lo + target), 0.5 * (target + hi));
    let feasible = |l: f64, k: u32| in_bounds(l / k as f64, opts);
    let mut n: Vec<u32> = Vec::with_capacity(lengths.len());
    for (i, &l) in lengths.iter().enumerate() {
        let goal = best(l);
        let next = match i.checked_sub(1).map(|k| n[k]) {
            // One count at a time towards the target, until h is back in the band.
            Some(prev) => {
                let mut k = prev;
                while k < goal && l / k as f64 > keep_hi {
                    k += 1;
                }
                while k > goal && l / (k as f64) < keep_lo {
                    k -= 1;
                }
                if feasible(l, k) {
                    k
                } else {
                    goal
                }
            }
            None => goal,
        };
        n.push(next);
    }
    let out = out_of_bounds(&n);
    (n, out)
}

/// A ribbon to lay layers on: per rung, its two ends (the side the layers start from, then the
/// far side), the unit normals there, and whether it closes on itself. A strip of a wall on its
/// surface is one; a support wall standing on the plate is another (see `support`).
pub(crate) struct Ribbon {
    pub ends: Vec<(DVec3, DVec3)>,
    pub normals: Vec<(DVec3, DVec3)>,
    pub closed: bool,
}

/// A ribbon with its rungs' lengths and layer counts.
struct Frame<'a> {
    ribbon: &'a Ribbon,
    lengths: Vec<f64>,
    layers: Vec<u32>,
    /// Whether tapers stop before a move along T (wall ribbons; see [`taper`]).
    across_t: bool,
    /// Planar layers of this height (support ribbons; see [`planar_counts`]), else every rung
    /// divided evenly.
    planar: Option<PlanarLayers>,
}

/// Layers at fixed heights from a ribbon's start side (support walls stand on the plate: every
/// wall's layer `j` at the same height `j·h` wherever it is, so walls that cross lie level),
/// the last ones adapted to end on the far side: a remainder `r` of at least `min` is a layer
/// of its own; a smaller one is shared by the last two layers (each `h + r/2`, or, where that
/// is above `max`, one layer more and each `(h + r)/2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PlanarLayers {
    pub h: f64,
    pub min: f64,
    pub max: f64,
}

impl PlanarLayers {
    /// For a rung of length `l`: the full layers of height `h`, and the height of each of the
    /// (0, 1 or 2) adapted layers above them and how many there are.
    fn split(&self, l: f64) -> (u32, f64, u32) {
        let q = (l / self.h + 1e-9).floor().min(u32::MAX as f64 / 2.0);
        let r = (l - q * self.h).max(0.0);
        if r <= 1e-9 * self.h.max(1.0) {
            (q as u32, 0.0, 0)
        } else if r >= self.min || q < 1.0 {
            (q as u32, r, 1)
        } else if q >= 2.0 && self.h + 0.5 * r <= self.max {
            // The last two of `q` share the last 2h + r.
            (q as u32 - 2, self.h + 0.5 * r, 2)
        } else {
            // The last two of `q + 1` share the last h + r.
            (q as u32 - 1, 0.5 * (self.h + r), 2)
        }
    }

    /// The layer count of a rung of length `l`.
    fn count(&self, l: f64) -> u32 {
        let (full, _, adapted) = self.split(l);
        (full + adapted).max(1)
    }

    /// Height of layer `j`'s top above the start side on a rung of length `l` (beyond `l` for
    /// `j` past its count, a layer height apart).
    fn top(&self, l: f64, j: u32) -> f64 {
        let (full, last, adapted) = self.split(l);
        if j <= full {
            j as f64 * self.h
        } else if j <= full + adapted {
            full as f64 * self.h + (j - full) as f64 * last
        } else {
            l + (j - full - adapted) as f64 * self.h
        }
    }
}

impl Frame<'_> {
    fn rungs(&self) -> usize {
        self.ribbon.ends.len()
    }

    /// The rung after `i` along the ribbon (closed ribbons wrap).
    fn next(&self, i: usize) -> Option<usize> {
        if i + 1 < self.rungs() {
            Some(i + 1)
        } else if self.ribbon.closed {
            Some(0)
        } else {
            None
        }
    }

    fn prev(&self, i: usize) -> Option<usize> {
        if i > 0 {
            Some(i - 1)
        } else if self.ribbon.closed {
            Some(self.rungs() - 1)
        } else {
            None
        }
    }

    /// The fraction of rung `i`'s length at which layer `j` lies (0 is the side the layers
    /// start from, 1 the far side); beyond 1 where the rung has fewer layers.
    fn fraction(&self, i: usize, j: u32) -> f64 {
        match self.planar {
            Some(p) => p.top(self.lengths[i], j) / self.lengths[i],
            None => j as f64 / self.layers[i] as f64,
        }
    }

    /// Layer `j`'s height on rung `i` (`1 ≤ j ≤ layers[i]`).
    fn layer_height(&self, i: usize, j: u32) -> f64 {
        (self.fraction(i, j) - self.fraction(i, j - 1)) * self.lengths[i]
    }

    /// The point between rungs `i` (σ = 0) and `k` (σ = 1) at fraction `u` across, with the
    /// rung direction, length and normal there.
    fn at(&self, i: usize, k: usize, sigma: f64, u: f64) -> (DVec3, DVec3, f64, DVec3) {
        let (a0, b0) = self.ribbon.ends[i];
        let (a1, b1) = self.ribbon.ends[k];
        let a = a0.lerp(a1, sigma);
        let b = b0.lerp(b1, sigma);
        let l = a.distance(b);
        let t = (b - a) / l;
        let (n0, n1) = (self.ribbon.normals[i], self.ribbon.normals[k]);
        let n = n0.0.lerp(n1.0, sigma).lerp(n0.1.lerp(n1.1, sigma), u);
        (a.lerp(b, u), t, l, n.normalize_or_zero())
    }
}

/// One layer's path laid on a ribbon: its layer index (1 = nearest the side the layers start
/// from), whether it is a closed loop, and its points (segment [`SegmentType::Wall`], the
/// given width and speed, flow `h·w·v`).
pub(crate) struct Laid {
    pub layer: u32,
    pub closed: bool,
    pub points: Vec<PrintPoint>,
}

/// The rule that a wall's beads run across T, not along it (`MIN_ACROSS_T_DEG`): from layer
/// `first_layer` on, a layer does not cross a face where one of the layers would run along T
/// there, and every partial layer's taper stops before such a move. The layers below
/// `first_layer` cross every face (a piece's first layer is the one base its support carries).
/// Support ribbons do without it: their T is vertical and their top layers follow the sloping
/// base, rising and falling with it by design.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AcrossT {
    pub first_layer: u32,
}

/// A ribbon's layers as [`lay_ribbon`] laid them.
pub(crate) struct LaidRibbon {
    /// The layers in print order.
    pub layers: Vec<Laid>,
    /// Per rung, its layer count, and the rungs on which no count kept `h` within the bounds.
    pub counts: Vec<u32>,
    pub out_of_bounds_rungs: u32,
    /// Faces no layer (from [`AcrossT::first_layer`] on) crosses because one would run along T
    /// there (`MIN_ACROSS_T_DEG`).
    pub faces_not_crossed: u32,
}

/// Lays a ribbon's layers (module docs): per-rung layer counts from `opts`, partial layers that
/// taper along the far side where the count drops, and every run printed from its end nearest
/// `cursor` (moved along). Points on a rung `i` with `off_rung(i)` (a strip's end on a cut, its
/// rung moved half a bead inward) are taken off their rung. With `across`, beads are laid across
/// T ([`AcrossT`]). With `planar`, layers lie at fixed heights from the start side
/// ([`PlanarLayers`]) instead of dividing every rung evenly. Fails with the index of a rung of
/// zero length.
pub(crate) fn lay_ribbon(
    ribbon: &Ribbon,
    opts: &PathOptions,
    cursor: &mut Option<DVec3>,
    off_rung: &dyn Fn(usize) -> bool,
    across: Option<AcrossT>,
    planar: Option<PlanarLayers>,
) -> Result<LaidRibbon, usize> {
    let mut lengths = Vec::with_capacity(ribbon.ends.len());
    for (i, (pa, pb)) in ribbon.ends.iter().enumerate() {
        let l = pa.distance(*pb);
        if !(l > 0.0 && l.is_finite()) {
            return Err(i);
        }
        lengths.push(l);
    }
    let (layers, out) = match planar {
        Some(p) => {
            let n: Vec<u32> = lengths.iter().map(|&l| p.count(l)).collect();
            let out = lengths.iter().zip(&n).filter(|(&l, &k)| k == 1 && !in_bounds(l, opts)).count() as u32;
            (n, out)
        }
        None => layer_counts(&lengths, opts),
    };
    let frame = Frame { ribbon, lengths, layers, across_t: across.is_some(), planar };
    let first_skipping_layer = across.map_or(u32::MAX, |a| a.first_layer);
    let (w, v) = (opts.width_mm, opts.speed_mm_s);
    let m = frame.rungs();
    let point = |position: DVec3, t: DVec3, h: f64, normal: DVec3, rung: Option<u32>| PrintPoint {
        position,
        t,
        normal,
        h,
        w,
        speed: v,
        flow: h * w * v,
        segment: SegmentType::Wall,
        rung,
    };
    let rung_point = |i: usize, j: u32| -> PrintPoint {
        let (pa, pb) = ribbon.ends[i];
        let l = frame.lengths[i];
        let u = frame.fraction(i, j);
        let n = ribbon.normals[i].0.lerp(ribbon.normals[i].1, u).normalize_or_zero();
        point(pa.lerp(pb, u), (pb - pa) / l, frame.layer_height(i, j), n, Some(i as u32))
    };
    // The faces no layer crosses (see `MIN_ACROSS_T_DEG`), by the rung before them: one rule for
    // every layer, so a layer never rests where the one below stopped.
    let across_t = MIN_ACROSS_T_DEG.to_radians().cos();
    let crossable = |i: usize, k: usize, j: u32| -> bool {
        let (a, b) = (rung_point(i, j), rung_point(k, j));
        let d = b.position - a.position;
        let l = d.length();
        l <= 1e-9 || (d.dot(a.t).abs() <= across_t * l && d.dot(b.t).abs() <= across_t * l)
    };
    let faces = if ribbon.closed { m } else { m.saturating_sub(1) };
    let blocked: Vec<bool> = (0..faces)
        .map(|i| {
            let k = (i + 1) % m;
            (first_skipping_layer..=frame.layers[i].min(frame.layers[k])).any(|j| !crossable(i, k, j))
        })
        .collect();
    let faces_not_crossed = blocked.iter().filter(|&&b| b).count() as u32;
    // The face between two neighbouring rungs, by the one before it.
    let face = |i: usize, k: usize| -> usize {
        if (i + 1) % m == k {
            i
        } else {
            k
        }
    };
    let open_face = |i: usize, k: usize, j: u32| j < first_skipping_layer || !blocked[face(i, k)];
    let mut laid = Vec::new();
    let most = frame.layers.iter().copied().max().unwrap_or(0);
    for j in 1..=most {
        let joined = |i: usize, k: usize| -> bool { open_face(i, k, j) };
        match runs(&frame, j, &joined) {
            None => {
                // A closed layer all round: a loop from the rung nearest the cursor.
                let seam = cursor
                    .and_then(|c| {
                        (0..m).min_by(|&x, &y| {
                            c.distance_squared(ribbon.ends[x].0).total_cmp(&c.distance_squared(ribbon.ends[y].0))
                        })
                    })
                    .unwrap_or(0);
                let points: Vec<PrintPoint> = (0..=m).map(|s| rung_point((seam + s) % m, j)).collect();
                *cursor = points.last().map(|p| p.position);
                laid.push(Laid { layer: j, closed: true, points });
            }
            Some(list) => {
                let mut pending: Vec<Vec<PrintPoint>> = list
                    .iter()
                    .map(|run| {
                        let (s, e) = (run[0], *run.last().expect("a run has rungs"));
                        let mut pts: Vec<PrintPoint> = Vec::with_capacity(run.len() + 8);
                        if let Some(before) = frame.prev(s).filter(|&b| frame.layers[b] < j && open_face(b, s, j)) {
                            let t = taper(&frame, s, before, j, opts);
                            pts.extend(t.into_iter().rev().map(|(p, t, h, n)| point(p, t, h, n, None)));
                        }
                        pts.extend(run.iter().map(|&i| rung_point(i, j)));
                        if let Some(after) = frame.next(e).filter(|&a| frame.layers[a] < j && open_face(e, a, j)) {
                            pts.extend(
                                taper(&frame, e, after, j, opts)
                                    .into_iter()
                                    .map(|(p, t, h, n)| point(p, t, h, n, None)),
                            );
                        }
                        for end in [pts.len() - 1, 0] {
                            if pts[end].rung.is_some_and(|r| off_rung(r as usize)) {
                                pts[end].rung = None;
                                // An end on a degenerate rung (an umbilic on the cut) can have
                                // its T turned round from its neighbour's, a few mm away: the
                                // tool could not follow, the bead stops at the neighbour.
                                let neighbour = if end == 0 { 1 } else { end - 1 };
                                if pts.len() > 2 && pts[end].t.dot(pts[neighbour].t) <= 0.0 {
                                    pts.remove(end);
                                }
                            }
                        }
                        pts
                    })
                    // A lone rung between faces the layer does not cross is no bead.
                    .filter(|pts| pts.len() > 1)
                    .collect();
                // Print the runs nearest first, each from its end nearest the cursor.
                while !pending.is_empty() {
                    let c = cursor.unwrap_or(pending[0][0].position);
                    let dist = |pts: &Vec<PrintPoint>| {
                        c.distance_squared(pts[0].position).min(c.distance_squared(pts[pts.len() - 1].position))
                    };
                    let next = (0..pending.len())
                        .min_by(|&x, &y| dist(&pending[x]).total_cmp(&dist(&pending[y])))
                        .unwrap_or(0);
                    let mut pts = pending.swap_remove(next);
                    if c.distance_squared(pts[pts.len() - 1].position) < c.distance_squared(pts[0].position) {
                        pts.reverse();
                    }
                    *cursor = pts.last().map(|p| p.position);
                    laid.push(Laid { layer: j, closed: false, points: pts });
                }
            }
        }
    }
    Ok(LaidRibbon { layers: laid, counts: frame.layers, out_of_bounds_rungs: out, faces_not_crossed })
}

/// Where the line `p − t·dir` (t ≥ 0) comes closest to the polyline: that `t` (the distance
/// along `dir` down to it) and how far off it passes.
fn down_to_polyline(p: DVec3, dir: DVec3, polyline: &[DVec3]) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for w in polyline.windows(2) {
        let (a, b) = (w[0], w[1]);
        let u = b - a;
        // Closest points of the line p − t·dir and the segment a + s·u.
        let r = p - a;
        let (dd, du, uu) = (dir.dot(dir), dir.dot(u), u.dot(u));
        let (rd, ru) = (r.dot(dir), r.dot(u));
        let det = dd * uu - du * du;
        let mut sgm = if det.abs() > 1e-18 { (dd * ru - du * rd) / det } else { 0.0 };
        sgm = sgm.clamp(0.0, 1.0);
        let q = a + u * sgm;
        let t = (p - q).dot(dir) / dd;
        let off = (p - dir * t).distance(q);
        if t >= 0.0 && best.is_none_or(|(_, o)| off < o) {
            best = Some((t, off));
        }
    }
    best
}

/// The points a partial layer `j` adds past its last rung `e` towards the rung `k` beyond it
/// that has fewer layers (module docs): it crosses to the strip's far side, then follows that
/// side while the layer below it rises, until its height — the distance along T down to the
/// layer below — falls to the smallest layer height. In order away from `e`; each with its
/// layer height.
fn taper(f: &Frame<'_>, e: usize, k: usize, j: u32, opts: &PathOptions) -> Vec<(DVec3, DVec3, f64, DVec3)> {
    let (ue, uk) = (f.fraction(e, j), f.fraction(k, j));
    if uk <= 1.0 || ue > 1.0 {
        return Vec::new();
    }
    let ends = &f.ribbon.ends;
    let crossing = |j: u32| -> f64 {
        let (ue, uk) = (f.fraction(e, j), f.fraction(k, j));
        if uk <= 1.0 {
            1.0
        } else {
            ((1.0 - ue) / (uk - ue)).clamp(0.0, 1.0)
        }
    };
    let cross = crossing(j);
    // The layer below in this face, as printed: from its point on rung e to its point on rung k,
    // or, where it is partial here too, along its own taper (which may stop short of the far
    // side).
    let below: Vec<DVec3> = if j == 1 {
        vec![ends[e].0, ends[k].0]
    } else {
        let start = f.at(e, e, 0.0, f.fraction(e, j - 1)).0;
        if f.fraction(k, j - 1) <= 1.0 {
            vec![start, f.at(k, k, 0.0, f.fraction(k, j - 1)).0]
        } else {
            std::iter::once(start).chain(taper(f, e, k, j - 1, opts).into_iter().map(|x| x.0)).collect()
        }
    };
    let meet = if j == 1 { 1.0 } else { crossing(j - 1) };
    let (min_h, max_h) = (opts.min_h(), opts.max_h());
    // The distance along T from `p` down to the layer below; infinite where the line along T
    // misses it by more than half what the layer check allows (the layer below ended before
    // reaching under `p`).
    let rest_tolerance = 0.5 * super::checks::MAX_REST_ERROR_BETWEEN_RUNGS * max_h;
    let down = |p: DVec3, t: DVec3| -> f64 {
        match down_to_polyline(p, t, &below) {
            Some((h, off)) if off <= rest_tolerance => h,
            Some(_) => f64::INFINITY,
            None => 0.0,
        }
    };
    let h_at = |sigma: f64| -> f64 {
        let (p, t, _, _) = f.at(e, k, sigma, 1.0);
        down(p, t)
    };
    // A bead is laid across T, never along it: the taper stops before a move that would run
    // within `MIN_ACROSS_T_DEG` of its T (a skewed face next to a singularity, whose far
    // side runs nearly along the rungs), so the nozzle never plunges through the bead it has
    // just laid. It also stops before a point whose T turns more than `MAX_TAPER_T_TURN_DEG`
    // from the T before it (the far side of a face at an umbilic, where the rungs' T part by
    // up to 180°: the tool would have to swing round on the spot). The layer above rests on
    // the taper as laid (it is computed the same way).
    let continues = |(from, t_from): (DVec3, DVec3), to: DVec3, t: DVec3| -> bool {
        let d = to - from;
        let across =
            !f.across_t || d.length() <= 1e-9 || d.normalize().dot(t).abs() <= MIN_ACROSS_T_DEG.to_radians().cos();
        across && t_from.dot(t) >= MAX_TAPER_T_TURN_DEG.to_radians().cos()
    };
    let mut out = Vec::new();
    if h_at(cross) < min_h {
        return out;
    }
    if h_at(cross) > max_h * (1.0 + BOUND_SLACK) {
        // The layer would get too tall before it reaches the far side (several layers end in
        // one face): end it on its way there, where its height reaches the largest layer.
        let start = f.at(e, e, 0.0, ue).0;
        let (p_cross, _, _, _) = f.at(e, k, cross, 1.0);
        let h_on = |lambda: f64| -> f64 {
            let (_, t, _, _) = f.at(e, k, lambda * cross, 1.0);
            down(start.lerp(p_cross, lambda), t)
        };
        let (mut a, mut b) = (0.0, 1.0);
        for _ in 0..50 {
            let m = 0.5 * (a + b);
            if h_on(m) <= max_h {
                a = m;
            } else {
                b = m;
            }
        }
        let (_, t, _, n) = f.at(e, k, a * cross, 1.0);
        let p = start.lerp(p_cross, a);
        let h = h_on(a);
        if a > 1e-9 && h >= min_h * (1.0 - BOUND_SLACK) && continues((start, f.at(e, e, 0.0, ue).1), p, t) {
            out.push((p, t, h, n));
        }
        return out;
    }
    // The end: where h falls to the smallest layer height (bisection; h falls from `cross` on).
    let (mut a, mut b) = (cross, meet.max(cross));
    if h_at(b) >= min_h {
        a = b;
    } else {
        for _ in 0..50 {
            let m = 0.5 * (a + b);
            if h_at(m) >= min_h {
                a = m;
            } else {
                b = m;
            }
        }
    }
    let end = a;
    let (start, t_start, _, _) = f.at(e, e, 0.0, ue);
    let mut last = (start, t_start);
    if cross > 0.0 {
        let (p, t, _, n) = f.at(e, k, cross, 1.0);
        if !continues(last, p, t) {
            return out;
        }
        out.push((p, t, h_at(cross), n));
        last = (p, t);
    }
    // Along the far side, at most 2 mm apart, so the flow follows h.
    let (p0, _, _, _) = f.at(e, k, cross, 1.0);
    let (p1, _, _, _) = f.at(e, k, end, 1.0);
    let steps = (p0.distance(p1) / TAPER_STEP_MM).ceil() as usize;
    for s in 1..=steps {
        let sigma = cross + (end - cross) * s as f64 / steps as f64;
        let (p, t, _, n) = f.at(e, k, sigma, 1.0);
        let h = h_at(sigma);
        // h need not fall monotonically on a coarse face: stop where it leaves the bounds.
        if !(h.is_finite() && h >= min_h * (1.0 - BOUND_SLACK) && continues(last, p, t)) {
            break;
        }
        out.push((p, t, h, n));
        last = (p, t);
    }
    out
}

/// Largest distance between the points of a partial path's taper, mm.
const TAPER_STEP_MM: f64 = 2.0;

/// Largest turn of T between consecutive points of a partial path's taper, degrees.
const MAX_TAPER_T_TURN_DEG: f64 = 30.0;

/// A layer's runs: maximal ranges of consecutive rungs that have the layer and whose faces
/// between them `joined` lets the layer cross, as rung indices in strip order (a closed strip's
/// run may wrap; `None` when the layer goes all round).
fn runs(f: &Frame<'_>, j: u32, joined: &dyn Fn(usize, usize) -> bool) -> Option<Vec<Vec<usize>>> {
    let m = f.rungs();
    let closed = f.ribbon.closed;
    let has = |i: usize| f.layers[i] >= j;
    // Whether the layer continues from rung `i` to the next one.
    let continues = |i: usize| -> bool {
        let k = (i + 1) % m;
        (closed || i + 1 < m) && has(i) && has(k) && joined(i, k)
    };
    if closed && (0..m).all(continues) {
        return None;
    }
    let start = if closed { (0..m).position(|i| !continues(i)).map(|i| (i + 1) % m).unwrap_or(0) } else { 0 };
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for s in 0..m {
        let i = (start + s) % m;
        if has(i) {
            cur.push(i);
        }
        if !continues(i) && !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    Some(out)
}

/// The least angle between a layer's move from rung to rung and T at either end, degrees: a
/// face whose layer would run closer to T than this (a sheared quad next to a singularity or a
/// cut, its rungs offset along themselves) is not crossed — the nozzle would plunge through the
/// bead it has just laid. The run ends at the face's rungs; the layer above bridges it.
const MIN_ACROSS_T_DEG: f64 = 45.0;

/// The move of a rung's end that takes it `across` across the unit `t`: along `side` (the
/// strip's side, from this rung's end to the next rung's) as far as that goes, at most half of
/// `side`, and what is left of `across` straight along `fallback` (unit, across `t`).
fn slide_across(side: DVec3, t: DVec3, across: f64, fallback: DVec3) -> DVec3 {
    let perpendicular = (side - t * side.dot(t)).length();
    let along = if perpendicular > 0.0 { (across / perpendicular).min(0.5) } else { 0.0 };
    side * along + fallback * (across - along * perpendicular).max(0.0)
}

/// Traces the wall paths of a piece's strips on `surface` (module docs), setting each strip's
/// layer counts.
pub(crate) fn trace_walls(
    strips: &mut [StripGeom],
    surface: &Surface<'_>,
    opts: &PathOptions,
) -> Result<Vec<PrintPath>, FabError> {
    let w = opts.width_mm;
    let mesh = surface.mesh;
    let mut paths: Vec<PrintPath> = Vec::new();
    let mut cursor: Option<DVec3> = None;
    for (k, strip) in strips.iter_mut().enumerate() {
        let mut ribbon = Ribbon {
            ends: strip.rungs.iter().map(|r| (surface.pos(r.a), surface.pos(r.b))).collect(),
            normals: strip
                .rungs
                .iter()
                .map(|r| (surface.normals.unit[r.a as usize], surface.normals.unit[r.b as usize]))
                .collect(),
            closed: strip.closed,
        };
        let m = ribbon.ends.len();
        // A strip end on a rung the mesh continues across (a cut): paths stop half a bead short.
        // The rung's base end slides along its side of the strip (towards the next rung) until
        // it lies half a bead across T from where it was, so the moved rung stays inside the
        // strip: on a sheared face a shift straight across T would push the base end over the
        // strip's side, into the neighbour printed from the same cut. A short side takes the end
        // at most halfway along it, and what is left of the half bead goes straight across T
        // (a side shrunk to a point at an umbilic); the far end likewise, then back onto the
        // rung's line along T. Every layer there, partial layers' tapers included, is laid and
        // measured on the moved rung, so they still stack.
        let cut_end =
            |i: usize| !strip.closed && m >= 2 && (i == 0 || i + 1 == m) && !mesh.is_boundary_edge(strip.rungs[i].edge);
        let shifts: Vec<Option<(DVec3, DVec3)>> = (0..m)
            .map(|i| {
                cut_end(i).then(|| {
                    let inner = if i == 0 { 1 } else { m - 2 };
                    let (pa, pb) = ribbon.ends[i];
                    let (qa, qb) = ribbon.ends[inner];
                    let t = (pb - pa).normalize_or_zero();
                    let d = 0.5 * (qa + qb) - 0.5 * (pa + pb);
                    let across = d - t * d.dot(t);
                    let (dir, reach) = (across.normalize_or_zero(), (0.5 * w).min(0.5 * across.length()));
                    (slide_across(qa - pa, t, reach, dir), slide_across(qb - pb, t, reach, dir))
                })
            })
            .collect();
        // The moved rung keeps its direction (T, which the tilt cut bounded): its far end is
        // where the slid one projects on the line from the slid base along T.
        for (end, shift) in ribbon.ends.iter_mut().zip(&shifts) {
            if let Some((sa, sb)) = shift {
                let t = (end.1 - end.0).normalize_or_zero();
                let (a, b) = (end.0 + *sa, end.1 + *sb);
                let length = (b - a).dot(t);
                *end = (a, if length > 0.0 { a + t * length } else { b });
            }
        }
        let moved = |i: usize| shifts[i].is_some();
        let LaidRibbon { layers: laid, counts: layers, out_of_bounds_rungs: out, faces_not_crossed } = lay_ribbon(
            &ribbon,
            opts,
            &mut cursor,
            &moved,
            Some(AcrossT { first_layer: if k == 0 { 2 } else { 1 } }),
            None,
        )
        .map_err(|i| {
            let r = &strip.rungs[i];
            FabError::DegenerateRung { edge: r.edge, length: ribbon.ends[i].0.distance(ribbon.ends[i].1) }
        })?;
        strip.n_paths = layers.iter().copied().max().unwrap_or(0);
        strip.out_of_bounds_rungs = out;
        strip.faces_not_crossed = faces_not_crossed;
        strip.layers = layers;
        paths.extend(laid.into_iter().map(|l| PrintPath {
            kind: PathKind::Wall,
            strip: Some(k as u32),
            layer: l.layer,
            closed: l.closed,
            points: l.points,
        }));
    }
    link(&mut paths, opts.speed_mm_s, opts.speed_mm_s);
    Ok(paths)
}

/// Marks the first point of every path as the move from the previous path: a transition
/// without extrusion ([`SegmentType::Start`] for the very first point), at `piece_speed` into
/// wall paths and `support_speed` into support paths — except the step from one wall layer to
/// the next at a strip's end or a closed strip's seam, which is printed: a short move (at most
/// [`STEP_LAYERS`] layer heights) along the print direction, which keeps the same orientation,
/// so the robot goes on without stopping and the flow with it.
pub(crate) fn link(paths: &mut [PrintPath], piece_speed: f64, support_speed: f64) {
    let mut last: Option<PrintPoint> = None;
    for (k, path) in paths.iter_mut().enumerate() {
        let support = path.kind != PathKind::Wall;
        let end = path.points.last().copied();
        if let Some(p) = path.points.first_mut() {
            if k == 0 {
                p.segment = SegmentType::Start;
                p.flow = 0.0;
                p.speed = if support { support_speed } else { piece_speed };
            } else if support {
                p.segment = SegmentType::SupportTransition;
                p.flow = 0.0;
                p.speed = support_speed;
            } else if last.is_some_and(|q| q.segment.extrudes() && !q.segment.is_support() && is_layer_step(&q, p)) {
                p.segment = SegmentType::Wall;
                p.speed = piece_speed;
                p.flow = p.h * p.w * piece_speed;
            } else {
                p.segment = SegmentType::Transition;
                p.flow = 0.0;
                p.speed = piece_speed;
            }
        }
        last = end;
    }
}

/// The longest move between two wall paths that is printed as a layer step, in layer heights.
pub const STEP_LAYERS: f64 = 1.5;

/// Whether the move from `from` to `to` steps one layer up along the print direction.
pub fn is_layer_step(from: &PrintPoint, to: &PrintPoint) -> bool {
    let d = to.position - from.position;
    let len = d.length();
    len > 0.0
        && len <= STEP_LAYERS * to.h.max(from.h)
        && d.dot(to.t) >= 0.9 * len
        && from.t.dot(to.t) >= (5.0f64).to_radians().cos()
}

/// Builds one piece's strips and wall paths on the surface offset by `offset` (signed; 0 on the
/// mid surface), with layer width `opts.width_mm`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build_piece(
    mesh: &SdqMesh,
    normals: &VertexNormals,
    side: Family,
    patch: u32,
    faces: Vec<u32>,
    removed: Vec<u32>,
    specs: &[StripSpec],
    index: &SideIndex,
    key: u32,
    opts: &PathOptions,
    offset: f64,
) -> Result<Piece, FabError> {
    let mut strips = strip_geoms(mesh, side, patch, specs, index, key)?;
    let surface = Surface { mesh, normals, offset };
    let paths = trace_walls(&mut strips, &surface, opts)?;
    let mut piece = Piece {
        side,
        patch,
        faces,
        removed_faces: removed,
        strips,
        paths,
        wall: None,
        transform: Transform::default(),
        up: glam::DVec3::Z,
        ribs: Vec::new(),
        screws: Vec::new(),
        summary: Default::default(),
        checks: PieceChecks::default(),
    };
    piece.checks.layers = Some(checks::check_layers(&piece, opts));
    piece.summary = summary::summarize(&piece);
    Ok(piece)
}

/// The Paths stage: every patch of `layout` as a piece with its wall paths on the mid surface.
/// Pieces keep the layout's order (side U's patches, then side V's). Pieces are traced in
/// parallel; the result does not depend on the thread count.
pub fn paths(layout: &Layout, opts: &PathOptions) -> Result<PathSet, FabError> {
    opts.validate()?;
    let mesh = &*layout.mesh;
    let normals = vertex_normals(mesh);
    let mut index = [SideIndex::new(mesh.num_faces()), SideIndex::new(mesh.num_faces())];
    for (key, p) in layout.patches.iter().enumerate() {
        index[p.side.index()].add(key as u32, &p.strips);
    }
    let pieces: Vec<Piece> = layout
        .patches
        .par_iter()
        .enumerate()
        .map(|(key, p)| {
            if p.strips.is_empty() {
                return Err(FabError::EmptyPatch { side: p.side, patch: p.patch });
            }
            let index = &index[p.side.index()];
            build_piece(
                mesh,
                &normals,
                p.side,
                p.patch,
                p.faces.clone(),
                Vec::new(),
                &p.strips,
                index,
                key as u32,
                opts,
                0.0,
            )
        })
        .collect::<Result<_, _>>()?;
    Ok(PathSet {
        mesh: layout.mesh.clone(),
        params: FabParams { paths: *opts, partition: layout.record.clone(), ..Default::default() },
        pieces,
        screws: Vec::new(),
        tolerance: None,
    })
}

/// The path options with the width the walls are printed with.
pub(crate) fn wall_options(paths: &PathOptions, offset: &OffsetOptions) -> PathOptions {
    PathOptions { width_mm: offset.nozzle_mm, ..*paths }
}

#[cfg(test)]
mod tests {
    use super::{slide_across, PlanarLayers};
    use glam::DVec3;

    #[test]
    fn a_cut_end_slides_along_its_strip_side_half_a_bead_across_t_so_a_sheared_rung_stays_inside_the_strip() {
        let t = DVec3::Y;
        let straight = DVec3::X;
        // A square face: the side runs straight across T, the end moves half a bead along it.
        let square = slide_across(DVec3::new(20.0, 0.0, 0.0), t, 1.25, straight);
        assert!((square - DVec3::new(1.25, 0.0, 0.0)).length() < 1e-12);
        // A face sheared by 45°: the end stays on the side (a multiple of it) and still lands
        // half a bead across T, where a move straight across T would leave the strip.
        let side = DVec3::new(20.0, 20.0, 0.0);
        let moved = slide_across(side, t, 1.25, straight);
        assert!(moved.cross(side).length() < 1e-12 && moved.dot(side) > 0.0);
        assert!(((moved - t * moved.dot(t)).length() - 1.25).abs() < 1e-12);
        // A short side: halfway along it, never past the next rung, and the rest of the half
        // bead straight across T.
        let short = slide_across(DVec3::new(1.0, 2.5, 0.0), t, 1.25, straight);
        assert!((short - DVec3::new(0.5 + 0.75, 1.25, 0.0)).length() < 1e-12);
        // A side shrunk to a point (an umbilic): straight across T.
        assert_eq!(slide_across(DVec3::ZERO, t, 1.25, straight), DVec3::new(1.25, 0.0, 0.0));
    }

    #[test]
    fn planar_layers_lie_at_whole_layer_heights_and_the_last_ones_end_at_the_top_within_the_bounds() {
        let p = PlanarLayers { h: 2.0, min: 1.0, max: 2.5 };
        for l in [0.6, 1.0, 2.0, 2.3, 3.1, 4.05, 9.5, 10.0, 10.4, 10.99, 41.7] {
            let n = p.count(l);
            let tops: Vec<f64> = (0..=n).map(|j| p.top(l, j)).collect();
            assert!((tops[n as usize] - l).abs() < 1e-9, "l = {l}: the last layer ends at the top");
            for j in 1..=n as usize {
                let h = tops[j] - tops[j - 1];
                // Every layer is h, except the one or two adapted at the top; all within the bounds
                // (a rung shorter than the smallest layer is one thin layer).
                assert!(h > 0.0 && h <= p.max + 1e-9, "l = {l}, layer {j}: {h}");
                assert!(h >= p.min - 1e-9 || n == 1, "l = {l}, layer {j}: {h}");
                if j + 2 <= n as usize {
                    assert!((h - p.h).abs() < 1e-9, "l = {l}, layer {j} is a whole layer: {h}");
                }
            }
            assert!(p.top(l, n + 2) > l, "past its count a layer lies beyond the top");
        }
        // Two walls of different heights share their layers' heights up to the shorter one's
        // adapted top.
        for j in 1..=3 {
            assert_eq!(p.top(10.4, j), p.top(17.9, j));
        }
    }
}
