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
use super::offset::OffsetOptions;
use super::{summary, FabError, FabParams, PathSet};
use crate::mesh::normals::{vertex_normals, VertexNormals};
use crate::mesh::{Family, SdqMesh};

/// Parameters of [`paths()`]. Units mm and mm/s.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct PathOptions {
    /// Target layer height (default 2.0 mm, the example graph's).
    pub layer_height_mm: f64,
    /// Smallest layer height wanted; `None` is half the target (1.0 mm by default).
    pub min_layer_height_mm: Option<f64>,
    /// Largest layer height allowed; `None` is 1.5 × the target (3.0 mm by default).
    pub max_layer_height_mm: Option<f64>,
    /// Layer width before `Offset` sets it to the nozzle diameter (default 2.5 mm).
    pub width_mm: f64,
    /// Tool speed on the piece (default 15 mm/s, the paper's).
    pub speed_mm_s: f64,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            layer_height_mm: 2.0,
            min_layer_height_mm: None,
            max_layer_height_mm: None,
            width_mm: 2.5,
            speed_mm_s: 15.0,
        }
    }
}

impl PathOptions {
    /// The smallest layer height wanted.
    pub fn min_h(&self) -> f64 {
        self.min_layer_height_mm.unwrap_or(0.5 * self.layer_height_mm)
    }

    /// The largest layer height allowed.
    pub fn max_h(&self) -> f64 {
        self.max_layer_height_mm.unwrap_or(1.5 * self.layer_height_mm)
    }

    pub fn validate(&self) -> Result<(), FabError> {
        let positive = |parameter: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FabError::invalid("paths", parameter, "a finite number > 0", v))
            }
        };
        positive("layer_height_mm", self.layer_height_mm)?;
        positive("min_layer_height_mm", self.min_h())?;
        positive("max_layer_height_mm", self.max_h())?;
        positive("width_mm", self.width_mm)?;
        positive("speed_mm_s", self.speed_mm_s)?;
        if self.min_h() > self.max_h() {
            return Err(FabError::invalid(
                "paths",
                "min_layer_height_mm",
                format!("at most max_layer_height_mm = {}", self.max_h()),
                self.min_h(),
            ));
        }
        if !(self.min_h()..=self.max_h()).contains(&self.layer_height_mm) {
            return Err(FabError::invalid(
                "paths",
                "layer_height_mm",
                format!("within [{}, {}]", self.min_h(), self.max_h()),
                self.layer_height_mm,
            ));
        }
        Ok(())
    }
}

/// Slack on the layer-height bounds (relative), so that a rung exactly at a bound counts as in.
pub(crate) const BOUND_SLACK: f64 = 1e-9;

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

pub(crate) fn in_bounds(h: f64, opts: &PathOptions) -> bool {
    h >= opts.min_h() * (1.0 - BOUND_SLACK) && h <= opts.max_h() * (1.0 + BOUND_SLACK)
}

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

/// Traces the wall paths of a piece's strips on `surface` (module docs), setting each strip's
/// `n_paths` and `out_of_bounds_rungs`.
pub(crate) fn trace_walls(
    strips: &mut [StripGeom],
    surface: &Surface<'_>,
    opts: &PathOptions,
) -> Result<Vec<PrintPath>, FabError> {
    let w = opts.width_mm;
    let v = opts.speed_mm_s;
    let mut paths: Vec<PrintPath> = Vec::new();
    let mut cursor: Option<DVec3> = None;
    let mut lengths: Vec<f64> = Vec::new();
    let mut ends: Vec<(DVec3, DVec3)> = Vec::new();
    for (k, strip) in strips.iter_mut().enumerate() {
        lengths.clear();
        ends.clear();
        for r in &strip.rungs {
            let (pa, pb) = (surface.pos(r.a), surface.pos(r.b));
            let l = pa.distance(pb);
            if !(l > 0.0 && l.is_finite()) {
                return Err(FabError::DegenerateRung { edge: r.edge, length: l });
            }
            lengths.push(l);
            ends.push((pa, pb));
        }
        let (n, out) = choose_n(&lengths, opts);
        strip.n_paths = n;
        strip.out_of_bounds_rungs = out;
        let m = strip.rungs.len();
        let normal_at = |i: usize, f: f64| -> DVec3 {
            let r = &strip.rungs[i];
            let (na, nb) = (surface.normals.unit[r.a as usize], surface.normals.unit[r.b as usize]);
            na.lerp(nb, f).normalize_or_zero()
        };
        let point_at = |i: usize, f: f64| -> PrintPoint {
            let (pa, pb) = ends[i];
            let l = lengths[i];
            let h = l / n as f64;
            PrintPoint {
                position: pa.lerp(pb, f),
                t: (pb - pa) / l,
                normal: normal_at(i, f),
                h,
                w,
                speed: v,
                flow: h * w * v,
                segment: SegmentType::Wall,
                rung: Some(i as u32),
            }
        };
        // Where the strip's first path starts.
        let (mut forward, seam) = if strip.closed {
            let seam = match cursor {
                Some(c) => {
                    (0..m).min_by(|&x, &y| c.distance_squared(ends[x].0).total_cmp(&c.distance_squared(ends[y].0)))
                }
                None => Some(0),
            };
            (true, seam.unwrap_or(0))
        } else {
            let fwd = match cursor {
                Some(c) => c.distance_squared(ends[0].0) <= c.distance_squared(ends[m - 1].0),
                None => true,
            };
            (fwd, 0)
        };
        for j in 1..=n {
            let f = j as f64 / n as f64;
            let mut points = Vec::with_capacity(m + 1);
            if strip.closed {
                for s in 0..=m {
                    points.push(point_at((seam + s) % m, f));
                }
            } else if forward {
                points.extend((0..m).map(|i| point_at(i, f)));
            } else {
                points.extend((0..m).rev().map(|i| point_at(i, f)));
            }
            cursor = points.last().map(|p| p.position);
            paths.push(PrintPath {
                kind: PathKind::Wall,
                strip: Some(k as u32),
                layer: j,
                closed: strip.closed,
                points,
            });
            if !strip.closed {
                forward = !forward;
            }
        }
    }
    link(&mut paths, opts.speed_mm_s, opts.speed_mm_s);
    Ok(paths)
}

/// Marks the first point of every path as the move from the previous path (a transition
/// without extrusion; [`SegmentType::Start`] for the very first point), at `piece_speed` into
/// wall paths and `support_speed` into support paths.
pub(crate) fn link(paths: &mut [PrintPath], piece_speed: f64, support_speed: f64) {
    for (k, path) in paths.iter_mut().enumerate() {
        let support = path.kind != PathKind::Wall;
        if let Some(p) = path.points.first_mut() {
            p.flow = 0.0;
            if k == 0 {
                p.segment = SegmentType::Start;
                p.speed = if support { support_speed } else { piece_speed };
            } else if support {
                p.segment = SegmentType::SupportTransition;
                p.speed = support_speed;
            } else {
                p.segment = SegmentType::Transition;
                p.speed = piece_speed;
            }
        }
    }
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
