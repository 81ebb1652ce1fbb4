//! Scenes of fabrication data for the PNG renderer, to look at what the stages made: a piece in
//! its print frame (wall, paths coloured by layer height, ribs, support, screw points), and all
//! pieces assembled back on the mesh (walls per side, ribs, screws).
//!
//! Only builds [`Scene`]s; rendering is `render`'s job.

use glam::DVec3;

use super::model::{PathKind, Piece, SegmentType};
use super::PieceStage;
use crate::mesh::Family;
use crate::render::{palette, Scene};

/// A blue → green → yellow → red ramp for `x` in `[0, 1]` (clamped), for layer heights.
pub fn ramp(x: f64) -> [u8; 4] {
    let x = if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
    const STOPS: [[f64; 3]; 5] =
        [[0.16, 0.25, 0.75], [0.10, 0.60, 0.80], [0.20, 0.70, 0.30], [0.95, 0.80, 0.15], [0.85, 0.15, 0.10]];
    let f = x * (STOPS.len() - 1) as f64;
    let i = (f.floor() as usize).min(STOPS.len() - 2);
    let t = f - i as f64;
    let c = |k: usize| ((STOPS[i][k] * (1.0 - t) + STOPS[i + 1][k] * t) * 255.0).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// What to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewOptions {
    /// Layer heights mapped onto [`ramp`] from `h_range.0` (blue) to `h_range.1` (red).
    pub h_range: (f64, f64),
    pub walls: bool,
    pub paths: bool,
    /// Draw every `path_stride`-th wall path (1: all).
    pub path_stride: usize,
    pub support: bool,
    pub ribs: bool,
    pub transitions: bool,
    pub line_px: f32,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions {
            h_range: (1.0, 3.0),
            walls: true,
            paths: true,
            path_stride: 1,
            support: true,
            ribs: true,
            transitions: false,
            line_px: 1.2,
        }
    }
}

const RIB: [u8; 4] = [0xC0, 0x10, 0x20, 255];
const SUPPORT: [u8; 4] = [0x70, 0x70, 0x70, 255];
const TRANSITION: [u8; 4] = [0xB0, 0xB0, 0xB0, 255];
const SCREW: [u8; 4] = [0x10, 0x10, 0x10, 255];

/// A light version of a side's colour, for walls under their paths.
fn wall_color(side: Family) -> [u8; 4] {
    let [r, g, b, a] = palette::family_color(side);
    let l = |c: u8| (c as f64 + (255.0 - c as f64) * 0.55) as u8;
    [l(r), l(g), l(b), a]
}

/// Adds one piece as it is stored (its current frame), through `map` (identity, or back to the
/// mesh).
fn add_piece(scene: &mut Scene, piece: &Piece, opts: &ViewOptions, map: &dyn Fn(DVec3) -> DVec3) {
    if opts.walls {
        if let Some(w) = &piece.wall {
            let pos: Vec<DVec3> = w.positions.iter().map(|&p| map(p)).collect();
            let c = wall_color(piece.side);
            scene.add_faces(&pos, &w.faces, |_| c);
        }
    }
    let (lo, hi) = opts.h_range;
    let mut wall_index = 0usize;
    let mut prev_last: Option<DVec3> = None;
    for path in &piece.paths {
        let is_wall = path.kind == PathKind::Wall;
        if is_wall {
            wall_index += 1;
        }
        let show_wall = opts.paths && is_wall && (wall_index - 1).is_multiple_of(opts.path_stride.max(1));
        let show_support = opts.support && !is_wall;
        for w in path.points.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let (pa, pb) = (map(a.position), map(b.position));
            match b.segment {
                SegmentType::Rib if opts.ribs => scene.add_line(pa, pb, RIB, opts.line_px * 1.5),
                SegmentType::Wall if show_wall => scene.add_line(pa, pb, ramp((b.h - lo) / (hi - lo)), opts.line_px),
                SegmentType::Platform | SegmentType::Scaffold if show_support => {
                    scene.add_line(pa, pb, SUPPORT, opts.line_px)
                }
                _ => {}
            }
        }
        if let (true, Some(prev), Some(first)) = (opts.transitions, prev_last, path.points.first()) {
            scene.add_line(map(prev), map(first.position), TRANSITION, opts.line_px * 0.7);
        }
        prev_last = path.points.last().map(|p| p.position).or(prev_last);
    }
}

/// One piece in its print frame, with its screw points.
pub fn piece_scene(stage: &impl PieceStage, index: usize, opts: &ViewOptions) -> Scene {
    let mut scene = Scene::new();
    let piece = &stage.pieces()[index];
    add_piece(&mut scene, piece, opts, &|p| p);
    for &s in &piece.screws {
        if let Some(sp) = stage.screws().get(s as usize) {
            scene.add_point(piece.transform.apply(sp.position), SCREW, 3.0);
        }
    }
    scene
}

/// All pieces (of `sides`) back in mesh coordinates: the assembled double shell.
pub fn assembly_scene(stage: &impl PieceStage, sides: &[Family], opts: &ViewOptions) -> Scene {
    let mut scene = Scene::new();
    for piece in stage.pieces().iter().filter(|p| sides.contains(&p.side)) {
        let inv = piece.transform.inverse();
        add_piece(&mut scene, piece, opts, &|p| inv.apply(p));
    }
    for s in stage.screws() {
        scene.add_point(s.position, SCREW, 3.0);
    }
    scene
}

/// A cross-section of the assembled pieces by the plane through `origin` with normal
/// `normal`, in mesh coordinates: each wall's cut (its quads' two triangles intersected with the
/// plane) in its side's colour, the mid surface's cut in grey, and the rib excursion moves
/// within `slab_mm` of the plane in red. Seen along `normal`, it shows which side each wall is
/// on and whether the ribs stand between the walls.
pub fn section_scene(stage: &impl PieceStage, origin: DVec3, normal: DVec3, slab_mm: f64, line_px: f32) -> Scene {
    let n = normal.normalize_or_zero();
    let mut scene = Scene::new();
    let cut_triangle = |scene: &mut Scene, t: [DVec3; 3], color: [u8; 4]| {
        let d = t.map(|p| (p - origin).dot(n));
        let mut pts = Vec::with_capacity(2);
        for k in 0..3 {
            let (a, b) = (k, (k + 1) % 3);
            if (d[a] < 0.0) != (d[b] < 0.0) {
                let s = d[a] / (d[a] - d[b]);
                pts.push(t[a].lerp(t[b], s));
            }
        }
        if pts.len() == 2 {
            scene.add_line(pts[0], pts[1], color, line_px);
        }
    };
    let mesh = stage.mesh();
    for f in &mesh.faces {
        let q = f.map(|v| mesh.positions[v as usize]);
        cut_triangle(&mut scene, [q[0], q[1], q[2]], SUPPORT);
        cut_triangle(&mut scene, [q[0], q[2], q[3]], SUPPORT);
    }
    for piece in stage.pieces() {
        let inv = piece.transform.inverse();
        let color = palette::family_color(piece.side);
        if let Some(w) = &piece.wall {
            for f in &w.faces {
                let q = f.map(|v| inv.apply(w.positions[v as usize]));
                cut_triangle(&mut scene, [q[0], q[1], q[2]], color);
                cut_triangle(&mut scene, [q[0], q[2], q[3]], color);
            }
        }
        for path in piece.wall_paths() {
            for w in path.points.windows(2) {
                if w[1].segment != SegmentType::Rib {
                    continue;
                }
                let (a, b) = (inv.apply(w[0].position), inv.apply(w[1].position));
                if (a - origin).dot(n).abs() <= slab_mm && (b - origin).dot(n).abs() <= slab_mm {
                    scene.add_line(a, b, RIB, line_px * 1.5);
                }
            }
        }
    }
    scene
}
