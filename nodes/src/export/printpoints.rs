//! Print points as compas_slicer writes them (`out_printpoints.json`): a flat JSON object
//! `"0".."N"` → point, in print order, one point per line, so that
//! `compas_slicer.geometry.PrintPoint.from_data` reads every value and its Grasshopper
//! components (csLoadPrintpoints, csLightPathViz) show the paths.
//!
//! **Keys** of every point (millimetres, mm/s, s; the piece's print frame, build plate at z = 0):
//!
//! - `point` (the pre-0.7 key, which the PyPI release 0.7.0 and the GH loader read) and `pt`
//!   (the newer key): the position;
//! - `layer_height`: h (always > 0: compas_slicer asserts it);
//! - `mesh_normal`: the wall's normal; `up_vector`: T;
//! - `frame {point, xaxis, yaxis}`: the tool frame of the URScript export (x carried along the
//!   sequence, z = x × y = −T by default: compas_slicer's z = −up; where the tool leans away
//!   from the print, `export::clearance`, z is the leaned axis, at most `max_lean_deg` from −T,
//!   and `attributes.lean_deg` says by how much);
//! - `extruder_toggle`: compas_slicer's meaning, whether the move **leaving** this point
//!   extrudes (false at a path's last point before a travel, and at the last point);
//! - `velocity`: the speed of the move ending here (15 or 23 mm/s), as compas_slicer's G-code
//!   writer uses a destination's velocity; `wait_time` 0; `blend_radius`: the URScript blend
//!   radius at this point (mm);
//! - `closest_support_pt`: the point of the layer below that carries this one, `pt − h·T` (the
//!   paths module makes h exactly that distance), and `distance_to_support` = h, as
//!   compas_slicer's curved print organiser fills them; `is_feasible` true;
//! - `attributes`: `flow` (mm³/s), `flow_fraction` (the analog value, Q/Q_max), `width` (mm),
//!   `segment_type` (of the move ending here: `start`, `wall`, `rib`, `transition`, `platform`,
//!   `scaffold`, `support_transition`), `extrudes` (that move extrudes), `path` (index in the
//!   piece), `path_kind`, `strip` (or null), `layer`, `piece`, `lean_deg` (the angle between the
//!   frame's z and the convention's, 0 unless the tool leans).
//!
//! This module writes JSON only; it does not read it back.

use std::io::Write;

use super::urscript::RobotProgram;
use crate::fab::{PathKind, Piece};

/// One print point as written: the fields in the order serde_json's maps sort them, which is
/// how these files have always listed them.
#[derive(serde::Serialize)]
struct Row<'a> {
    attributes: Attributes<'a>,
    blend_radius: f64,
    closest_support_pt: [f64; 3],
    distance_to_support: f64,
    extruder_toggle: bool,
    frame: Frame,
    is_feasible: bool,
    layer_height: f64,
    mesh_normal: [f64; 3],
    point: [f64; 3],
    pt: [f64; 3],
    up_vector: [f64; 3],
    velocity: f64,
    wait_time: f64,
}

#[derive(serde::Serialize)]
struct Frame {
    point: [f64; 3],
    xaxis: [f64; 3],
    yaxis: [f64; 3],
}

#[derive(serde::Serialize)]
struct Attributes<'a> {
    extrudes: bool,
    flow: f64,
    flow_fraction: f64,
    layer: u32,
    lean_deg: f64,
    path: usize,
    path_kind: &'static str,
    piece: &'a str,
    segment_type: &'static str,
    strip: Option<u32>,
    width: f64,
}

fn kind_name(k: PathKind) -> &'static str {
    match k {
        PathKind::Wall => "wall",
        PathKind::Platform => "platform",
        PathKind::Scaffold => "scaffold",
    }
}

/// Smallest layer height written (compas_slicer rejects 0).
const MIN_LAYER_HEIGHT: f64 = 1e-6;

/// `<piece>_printpoints.json` (module docs).
pub fn printpoints_json(piece: &Piece, name: &str, robot: &RobotProgram) -> Vec<u8> {
    let mut rows: Vec<(usize, &crate::fab::PrintPath, &crate::fab::PrintPoint)> = Vec::new();
    for (pi, path) in piece.paths.iter().enumerate() {
        for p in &path.points {
            rows.push((pi, path, p));
        }
    }
    let n = rows.len();
    let mut out: Vec<u8> = Vec::with_capacity(n * 700 + 8);
    out.extend_from_slice(b"{\n");
    for (i, &(pi, path, p)) in rows.iter().enumerate() {
        let frame = robot.tool_frames[i];
        let leaving_extrudes = rows.get(i + 1).is_some_and(|(_, _, q)| q.segment.extrudes());
        let h = p.h.max(MIN_LAYER_HEIGHT);
        let t = p.t.normalize_or_zero();
        // −T (or +T with `ToolAxis::AlongT`): the side of T the frame's z is on.
        let convention = if frame.z_axis.dot(t) < 0.0 { -t } else { t };
        let lean_deg = match frame.z_axis.angle_between(convention).to_degrees() {
            d if d.is_finite() && d >= 1e-6 => d,
            _ => 0.0,
        };
        let at = p.position.to_array();
        let row = Row {
            attributes: Attributes {
                extrudes: p.segment.extrudes(),
                flow: p.flow,
                flow_fraction: robot.flow_fraction(p),
                layer: path.layer,
                lean_deg,
                path: pi,
                path_kind: kind_name(path.kind),
                piece: name,
                segment_type: p.segment.name(),
                strip: path.strip,
                width: p.w,
            },
            blend_radius: robot.blend_mm[i],
            closest_support_pt: (p.position - t * p.h).to_array(),
            distance_to_support: p.h,
            extruder_toggle: leaving_extrudes,
            frame: Frame { point: at, xaxis: frame.x_axis.to_array(), yaxis: frame.y_axis.to_array() },
            is_feasible: true,
            layer_height: h,
            mesh_normal: p.normal.to_array(),
            point: at,
            pt: at,
            up_vector: t.to_array(),
            velocity: p.speed,
            wait_time: 0.0,
        };
        write!(out, "\"{i}\": ").expect("writing to memory");
        serde_json::to_writer(&mut out, &row).expect("a print point serializes");
        out.extend_from_slice(if i + 1 < n { b",\n" } else { b"\n" });
    }
    out.extend_from_slice(b"}\n");
    out
}
