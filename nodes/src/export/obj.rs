//! OBJ of a piece for Rhino and other mesh tools, in its print frame (millimetres, build plate at
//! z = 0, +z up), three objects:
//!
//! - `wall`: the offset wall (the piece's [`WallMesh`](crate::fab::WallMesh): its faces on the
//!   surface the wall paths lie on), as quads;
//! - `support`: the support paths (platform and scaffolding) as bead ribbons: every extruding
//!   move `a → b` a quad `a, b, b − h_b·T_b, a − h_a·T_a` (the path and the layer below it);
//! - `ribs`: the rib excursion moves as ribbons in the same way (stacked, they show each rib).
//!
//! Vertices are shared along a run of consecutive moves. An object with nothing in it is left
//! out. Coordinates have 4 decimals (0.1 µm). This module writes text only.

use std::fmt::Write as _;

use glam::DVec3;

use super::decimal::push_fixed;
use crate::fab::{Piece, PrintPoint, SegmentType};

struct Obj {
    text: String,
    vertices: usize,
}

impl Obj {
    fn vertex(&mut self, p: DVec3) -> usize {
        self.text.push('v');
        for x in [p.x, p.y, p.z] {
            self.text.push(' ');
            push_fixed(&mut self.text, x, 4);
        }
        self.text.push('\n');
        self.vertices += 1;
        self.vertices
    }
}

/// Ribbons of the moves of `piece` whose type `keep` accepts.
fn ribbons(obj: &mut Obj, piece: &Piece, keep: impl Fn(SegmentType) -> bool) -> usize {
    let mut faces = 0;
    for path in &piece.paths {
        // (top, bottom) vertex indices of the previous point if the run goes on.
        let mut prev: Option<(usize, usize)> = None;
        let mut prev_point: Option<&PrintPoint> = None;
        for p in &path.points {
            match prev_point {
                Some(a) if keep(p.segment) => {
                    let (ta, ba) = match prev {
                        Some(v) => v,
                        None => (obj.vertex(a.position), obj.vertex(a.position - a.t * a.h)),
                    };
                    let tb = obj.vertex(p.position);
                    let bb = obj.vertex(p.position - p.t * p.h);
                    let _ = writeln!(obj.text, "f {ta} {tb} {bb} {ba}");
                    faces += 1;
                    prev = Some((tb, bb));
                }
                _ => prev = None,
            }
            prev_point = Some(p);
        }
    }
    faces
}

/// `<piece>.obj` (module docs).
pub fn piece_obj(piece: &Piece, name: &str) -> Vec<u8> {
    let mut obj = Obj { text: String::new(), vertices: 0 };
    let _ = writeln!(
        obj.text,
        "# shellflow robot export: piece {name} (side {}, patch {}), print frame, millimetres, +z up",
        piece.side.name(),
        piece.patch
    );
    let _ = writeln!(
        obj.text,
        "# objects: wall (offset wall quads), support and ribs (bead ribbons: path to the layer below)"
    );
    if let Some(w) = piece.wall.as_ref().filter(|w| !w.faces.is_empty()) {
        let _ = writeln!(obj.text, "o wall");
        let base = obj.vertices;
        for &p in &w.positions {
            obj.vertex(p);
        }
        for f in &w.faces {
            let _ = writeln!(
                obj.text,
                "f {} {} {} {}",
                base + 1 + f[0] as usize,
                base + 1 + f[1] as usize,
                base + 1 + f[2] as usize,
                base + 1 + f[3] as usize
            );
        }
    }
    for (object, keep) in [
        (
            "support",
            (|s: SegmentType| matches!(s, SegmentType::Platform | SegmentType::Scaffold)) as fn(SegmentType) -> bool,
        ),
        ("ribs", |s| s == SegmentType::Rib),
    ] {
        let mark = obj.text.len();
        let _ = writeln!(obj.text, "o {object}");
        let vertices = obj.vertices;
        if ribbons(&mut obj, piece, keep) == 0 {
            obj.text.truncate(mark);
            obj.vertices = vertices;
        }
    }
    obj.text.into_bytes()
}
