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

use glam::DVec3;

use super::urscript::RobotProgram;
use crate::fab::{PathKind, Piece};

fn v3(v: DVec3) -> serde_json::Value {
    serde_json::json!([v.x, v.y, v.z])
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
    let mut out = String::with_capacity(n * 700 + 8);
    out.push_str("{\n");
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
        let value = serde_json::json!({
            "point": v3(p.position),
            "pt": v3(p.position),
            "layer_height": h,
            "mesh_normal": v3(p.normal),
            "up_vector": v3(t),
            "frame": {"point": v3(p.position), "xaxis": v3(frame.x_axis), "yaxis": v3(frame.y_axis)},
            "extruder_toggle": leaving_extrudes,
            "velocity": p.speed,
            "wait_time": 0.0,
            "blend_radius": robot.blend_mm[i],
            "closest_support_pt": v3(p.position - t * p.h),
            "distance_to_support": p.h,
            "is_feasible": true,
            "attributes": {
                "flow": p.flow,
                "flow_fraction": robot.flow_fraction(p),
                "width": p.w,
                "segment_type": p.segment.name(),
                "extrudes": p.segment.extrudes(),
                "path": pi,
                "path_kind": kind_name(path.kind),
                "strip": path.strip,
                "layer": path.layer,
                "piece": name,
                "lean_deg": lean_deg,
            },
        });
        out.push_str(&format!("\"{i}\": "));
        out.push_str(&serde_json::to_string(&value).expect("a print point serializes"));
        out.push_str(if i + 1 < n { ",\n" } else { "\n" });
    }
    out.push_str("}\n");
    out.into_bytes()
}
