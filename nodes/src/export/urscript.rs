//! URScript for a Universal Robots arm (UR10 by default, or UR10e): one piece's print sequence
//! as one or more self-contained programs, each pose checked with the arm's inverse kinematics.
//!
//! **Cell.** The build plate is placed in the robot's base frame (the frame of every pose):
//! [`RobotOptions::plate_origin_m`] and [`RobotOptions::plate_rotation`] (a rotation vector,
//! rad). By default the robot hangs overhead, as in the paper's setup (a UR10 mounted overhead
//! "to gain better access to all sides of the printed object"): the plate lies 0.9 m from the
//! base along base z, which points down at it, turned upside down relative to the base
//! (`[π, 0, 0]`: plate z, up, is −base z), its centre 0.65 m off the base axis. Off the base
//! axis, the shoulder singularity (the wrist on the base axis) stays out of the reachable box
//! and closed paths do not wind the base joint round; at this height the elbow can stay between
//! the mount and the plate. Every pose in the paper's 500 mm box with the tool within 50° of
//! vertical passes the preflight on one branch, and at 60° all but the box's far lower edge with
//! the tool leaning outwards (`nodes/tests/export_reach.rs` measures it; the README quotes it).
//! A robot standing on a table next to the plate is `plate_rotation: [0, 0, 0]`.
//!
//! **Poses.** Every print point becomes a pose `p[x, y, z, rx, ry, rz]` of the tool centre
//! point in the robot's base frame: the point (mm, print frame) divided by 1000 and carried by
//! the plate's and the base's placements into the base frame; the rotation is the tool frame of
//! [`super::frames`] (tool z = −T by default) as a rotation vector continuous with the previous
//! one. The spin about the tool axis is [`RobotOptions::spin`]: by default x is carried along
//! the sequence (parallel transport), and where the piece's preflight fails with that (wrist 3
//! winding over a torus's closed layers, a flip), the first fixed heading of
//! [`frames::HEADINGS`] with which it passes (else the one with the fewest failed checks); the
//! kept spin is named in the header and the manifest. Positions are written with 7 decimals
//! (0.1 µm), rotation vectors with 8. Points closer than 1e-4 mm to the previous one are skipped (a move of zero
//! length carries no material and only asks for a stop).
//!
//! **Program.** Each part is `def <piece>_partNN(): … end` followed by a call of it (the layout
//! of ur_fabrication_control): `set_tcp(p[0, 0, L, 0, 0, 0])` with the tool length L, the flow
//! output set to 0, a `movej` in joint space to the approach pose (the part's start pose lifted
//! by [`RobotOptions::approach_mm`] along T), as `movej(get_inverse_kin(pose, q), …)` with `q`
//! the preflight's joint values there: the controller's solution nearest `q`, so the arm starts
//! on the branch the whole piece was checked on, and the Cartesian moves after it keep that
//! branch, the controller choosing the solution nearest the current joints (not run on a
//! controller here; unverified), a `movel` down along T to the start pose, the print moves, the flow
//! output set to 0, and a `movel` up along T to the retract pose. The first part starts at the
//! piece's first point; every later part starts at the previous part's last pose.
//!
//! **Moves.** Every move is `movep(pose, a, v, r)`: constant tool speed through blends, `v` the
//! speed of the point the move ends at (15 mm/s on the piece and 23 mm/s on support, from the
//! pieces), `a` [`RobotOptions::acceleration_m_s2`]. The blend radius at a waypoint is
//! `min(max_blend, 0.3·|move in|, 0.3·|move out|)` (so neighbouring blend zones never overlap:
//! 0.3 + 0.3 < 1; at a part's end the move out is the retract), rounded down to the µm. It is 0
//! only where the robot must stand still with the flow off: where extrusion starts (the flow
//! comes on at the path's start), at a part's last move when that move does not extrude, and
//! before the first. The end of an extruding run blends into the move without flow after it
//! (the flow goes off as the robot enters the blend: the bead ends by coasting at most one blend
//! radius), so no move stops with the flow on; a speed change is blended.
//!
//! **Flow.** The extruder's rate is `set_standard_analog_out(n, f)` with `f = Q/Q_max ∈ [0, 1]`,
//! `Q` the point's volume flow (`h·w·v`, mm³/s) and `Q_max` [`RobotOptions::flow_full_scale_mm3_s`]
//! (what the extruder does at 10 V / 20 mA). It is written before a move whenever the move's
//! `f` differs from the last value sent by more than [`RobotOptions::flow_threshold`], and
//! always when extrusion switches on or off (`f = 0` on moves that do not extrude). The
//! output is set when the interpreter reaches the line: inside a blend that is up to one blend
//! radius early (not checked on a controller; unverified).
//!
//! **Parts.** A piece of more than [`RobotOptions::max_moves_per_part`] moves is split; a part
//! ends at the latest place within the limit inside a travel (no flow on the moves before and
//! after), else at the latest layer change (where one path ends and the next starts), else at
//! the limit ([`PartEnd`]); the next part starts at the same pose. Each split is listed
//! ([`RobotProgram::splits`], the manifest's `splits`). Parts are `<piece>_part01.script`, … .
//!
//! **Reach.** Every pose of every part, in order, goes through [`super::preflight`] (inverse
//! kinematics of [`RobotOptions::robot`] on one branch, joint steps, singularities, joint
//! ranges); its report comes with the program, and a failed report is the caller's to act on
//! (the export refuses it unless told otherwise). Collisions are not checked here.

use glam::{DAffine3, DMat3, DVec3};

use super::decimal::push_fixed;
use super::frames::{self, ToolAxis, ToolSpin};
use super::kinematics::RobotModel;
use super::preflight::{self, PoseKind, Preflight, PreflightOptions, ProgramPose};
use super::ExportError;
use crate::fab::{Piece, PrintPoint};

/// Robot, tool, build plate and program settings. Lengths in the unit their name says.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct RobotOptions {
    /// The robot model: its kinematics and joint ranges (default UR10).
    pub robot: RobotModel,
    /// Tool z = −T (default) or +T.
    pub tool_axis: ToolAxis,
    /// Distance from the tool flange to the nozzle tip along the tool axis (default 150 mm):
    /// `set_tcp(p[0, 0, L, 0, 0, 0])`. Measure it on the real tool.
    pub tool_length_mm: f64,
    /// Where the build plate's origin (the print frame's origin, the middle of each piece's
    /// footprint) is in the robot's base frame, m (default `[0.65, 0, 0.9]`: overhead, 0.9 m
    /// below the base and 0.65 m off its axis).
    pub plate_origin_m: [f64; 3],
    /// The build plate frame's rotation in the base frame as a rotation vector, rad (default
    /// `[π, 0, 0]`: upside down relative to an overhead base; `[0, 0, 0]` for a robot on a
    /// table).
    pub plate_rotation: [f64; 3],
    /// Approach and retract distance along T (default 20 mm).
    pub approach_mm: f64,
    /// Tool speed of the approach (after the `movej`) and retract moves (default 50 mm/s).
    pub travel_speed_mm_s: f64,
    /// Joint speed and acceleration of the `movej` to the approach pose (default 0.5 rad/s,
    /// 1.0 rad/s²).
    pub joint_speed_rad_s: f64,
    pub joint_acceleration_rad_s2: f64,
    /// Tool acceleration of every linear and process move (default 0.5 m/s²).
    pub acceleration_m_s2: f64,
    /// Largest blend radius (default 1 mm).
    pub max_blend_mm: f64,
    /// The flow at full analog output (default 200 mm³/s, above 3 mm · 2.5 mm · 23 mm/s).
    pub flow_full_scale_mm3_s: f64,
    /// Least change of the analog value (fraction of full scale) that is sent (default 0.002).
    pub flow_threshold: f64,
    /// The standard analog output driving the extruder (0 or 1, default 0).
    pub analog_output: u8,
    /// Most moves in one program part (default 2000).
    pub max_moves_per_part: usize,
    /// The thresholds of the inverse-kinematics checks.
    pub preflight: PreflightOptions,
    /// The bounds of the tool's motion (turns while extruding; the plate).
    pub motion: super::motion::MotionOptions,
    /// How the tool's spin about its axis is chosen (default [`ToolSpin::Auto`]).
    pub spin: ToolSpin,
    /// Where a piece's preflight fails as Orient placed it, turn it on the plate about the
    /// plate's normal by each of [`PLATE_TURNS_DEG`] and keep the first turn with which it
    /// passes, else the one with the fewest failed checks (default on).
    pub turn_on_plate: bool,
}

/// The turns about the plate's normal tried, in order, when a piece's preflight fails as placed.
pub const PLATE_TURNS_DEG: [f64; 3] = [90.0, 270.0, 180.0];

impl Default for RobotOptions {
    fn default() -> Self {
        RobotOptions {
            robot: RobotModel::UR10,
            tool_axis: ToolAxis::AgainstT,
            tool_length_mm: 150.0,
            plate_origin_m: [0.65, 0.0, 0.9],
            plate_rotation: [std::f64::consts::PI, 0.0, 0.0],
            approach_mm: 20.0,
            travel_speed_mm_s: 50.0,
            joint_speed_rad_s: 0.5,
            joint_acceleration_rad_s2: 1.0,
            acceleration_m_s2: 0.5,
            max_blend_mm: 1.0,
            flow_full_scale_mm3_s: 200.0,
            flow_threshold: 0.002,
            analog_output: 0,
            max_moves_per_part: 2000,
            preflight: PreflightOptions::default(),
            motion: super::motion::MotionOptions::default(),
            spin: ToolSpin::Auto,
            turn_on_plate: true,
        }
    }
}

/// The fraction of a move's length a blend may take at each end.
pub const BLEND_FRACTION: f64 = 0.3;

/// Moves shorter than this (mm) are skipped: a hundredth of a millimetre, so the blend radius of
/// every move kept (a share of its length, written to the micrometre) is not rounded to a stop.
pub const MIN_MOVE_MM: f64 = 1e-2;

impl RobotOptions {
    pub fn validate(&self) -> Result<(), ExportError> {
        let positive = |parameter: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ExportError::invalid(parameter, "a finite number > 0", v))
            }
        };
        let finite = |parameter: &'static str, v: &[f64]| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(ExportError::invalid(parameter, "finite numbers", v))
            }
        };
        if !(self.tool_length_mm.is_finite() && self.tool_length_mm >= 0.0) {
            return Err(ExportError::invalid("robot.tool_length_mm", "a finite number ≥ 0", self.tool_length_mm));
        }
        positive("robot.motion.max_turn_deg", self.motion.max_turn_deg)?;
        positive("robot.motion.max_turn_rate_deg_s", self.motion.max_turn_rate_deg_s)?;
        positive("robot.motion.sample_mm", self.motion.sample_mm)?;
        positive("robot.motion.sample_deg", self.motion.sample_deg)?;
        if !(self.motion.min_speed_share > 0.0 && self.motion.min_speed_share <= 1.0) {
            return Err(ExportError::invalid(
                "robot.motion.min_speed_share",
                "a number in (0, 1]",
                self.motion.min_speed_share,
            ));
        }
        finite("robot.plate_origin_m", &self.plate_origin_m)?;
        finite("robot.plate_rotation", &self.plate_rotation)?;
        positive("robot.approach_mm", self.approach_mm)?;
        positive("robot.travel_speed_mm_s", self.travel_speed_mm_s)?;
        positive("robot.joint_speed_rad_s", self.joint_speed_rad_s)?;
        positive("robot.joint_acceleration_rad_s2", self.joint_acceleration_rad_s2)?;
        positive("robot.acceleration_m_s2", self.acceleration_m_s2)?;
        positive("robot.flow_full_scale_mm3_s", self.flow_full_scale_mm3_s)?;
        if !(self.max_blend_mm.is_finite() && self.max_blend_mm >= 0.0) {
            return Err(ExportError::invalid("robot.max_blend_mm", "a finite number ≥ 0", self.max_blend_mm));
        }
        if !(self.flow_threshold.is_finite() && (0.0..0.5).contains(&self.flow_threshold)) {
            return Err(ExportError::invalid("robot.flow_threshold", "a number in [0, 0.5)", self.flow_threshold));
        }
        if self.analog_output > 1 {
            return Err(ExportError::invalid("robot.analog_output", "0 or 1", self.analog_output));
        }
        if self.max_moves_per_part < 10 {
            return Err(ExportError::invalid("robot.max_moves_per_part", "at least 10", self.max_moves_per_part));
        }
        let pf = &self.preflight;
        let angle = |parameter: &'static str, v: f64, max: f64| {
            if v.is_finite() && v > 0.0 && v < max {
                Ok(())
            } else {
                Err(ExportError::invalid(parameter, format!("an angle in (0°, {max}°)"), v))
            }
        };
        angle("robot.preflight.max_joint_step_deg", pf.max_joint_step_deg, 360.0)?;
        angle("robot.preflight.min_wrist_deg", pf.min_wrist_deg, 90.0)?;
        angle("robot.preflight.min_elbow_deg", pf.min_elbow_deg, 90.0)?;
        angle("robot.preflight.sample_deg", pf.sample_deg, 180.0)?;
        positive("robot.preflight.min_shoulder_mm", pf.min_shoulder_mm)?;
        if !(pf.arm_clearance_mm.is_finite() && pf.arm_clearance_mm >= 0.0) {
            return Err(ExportError::invalid(
                "robot.preflight.arm_clearance_mm",
                "a finite number ≥ 0",
                pf.arm_clearance_mm,
            ));
        }
        positive("robot.preflight.sample_mm", pf.sample_mm)?;
        Ok(())
    }

    /// The build plate's frame (print frame, in metres) in the robot's base frame.
    pub fn plate_in_base(&self) -> DAffine3 {
        DAffine3::from_mat3_translation(
            frames::matrix_of(DVec3::from_array(self.plate_rotation)),
            DVec3::from_array(self.plate_origin_m),
        )
    }

    /// The rotation from the print frame to the base frame.
    pub fn plate_rotation_in_base(&self) -> DMat3 {
        self.plate_in_base().matrix3
    }

    /// A point of the print frame (mm) in the base frame (m).
    pub fn to_base(&self, p_mm: DVec3) -> DVec3 {
        self.plate_in_base().transform_point3(p_mm / 1000.0)
    }
}

/// One program file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptPart {
    /// `<piece>_partNN.script`.
    pub file_name: String,
    pub text: String,
    /// The part's print moves are `first_move .. first_move + moves` of the piece's moves.
    pub first_move: usize,
    pub moves: usize,
}

/// A piece's program, and what the print points JSON shares with it.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotProgram {
    pub parts: Vec<ScriptPart>,
    /// Print moves in all parts (approach and retract moves not counted).
    pub moves: usize,
    /// Σ length / speed of the print moves.
    pub print_time_s: f64,
    pub max_flow_fraction: f64,
    /// The largest distance from the base origin of any pose or flange written.
    pub farthest_m: f64,
    /// The inverse-kinematics checks of every pose of every part.
    pub preflight: Preflight,
    /// Per print point (in `Piece::points` order): its tool frame in the print frame.
    pub tool_frames: Vec<DMat3>,
    /// The spin the frames were made with (under [`ToolSpin::Auto`], the one kept).
    pub spin: ToolSpin,
    /// The print points the program moves to, in order (a point closer than the smallest move
    /// to the last one kept is skipped).
    pub waypoints: Vec<usize>,
    /// Where each part after the first starts, and what kind of place it is.
    pub splits: Vec<PartSplit>,
    /// Per part, the print points of its first and last move: the approach comes down onto the
    /// first from `approach_mm` above it along its T, the retract goes up as far from the last.
    pub part_ends: Vec<(usize, usize)>,
    pub approach_mm: f64,
    /// Per print point: the blend radius at it in mm (0 for skipped points).
    pub blend_mm: Vec<f64>,
    /// [`RobotOptions::flow_full_scale_mm3_s`].
    pub flow_full_scale_mm3_s: f64,
}

impl RobotProgram {
    /// The analog value of a point's move before rounding: `Q / Q_max`, 0 if it does not
    /// extrude.
    pub fn flow_fraction(&self, p: &PrintPoint) -> f64 {
        if p.segment.extrudes() {
            p.flow / self.flow_full_scale_mm3_s
        } else {
            0.0
        }
    }
}

/// Where a program is split: the print point the next part starts at, and whether it is
/// `in_travel` (inside a travel: the flow off before and after), `at_layer_change` (where one
/// path ends and the next starts) or `inside_layer` (no such place within the move limit: the
/// bead is interrupted there).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PartSplit {
    pub at_point: usize,
    pub kind: PartEnd,
}

/// A program's poses and their preflight under one spin of the tool.
struct SpinPlan {
    spin: ToolSpin,
    tool_frames: Vec<DMat3>,
    kept_frames: Vec<DMat3>,
    poses: Vec<ProgramPose>,
    approach_pose: Vec<usize>,
    solved: preflight::Solved,
}

/// A waypoint of the program: a kept print point.
struct Waypoint {
    point: usize,
    pos: DVec3,
    /// The move ending here.
    length_m: f64,
    speed_m_s: f64,
    extrudes: bool,
    flow_fraction: f64,
    blend_m: f64,
}

fn check_point(piece: &str, i: usize, p: &PrintPoint) -> Result<(), ExportError> {
    let bad = |field| Err(ExportError::InvalidPoint { piece: piece.to_string(), point: i, field });
    if !p.position.is_finite() {
        return bad("position");
    }
    if !(p.t.is_finite() && (p.t.length() - 1.0).abs() < 1e-6) {
        return bad("print direction T (not unit)");
    }
    if !(p.speed.is_finite() && p.speed > 0.0) {
        return bad("speed");
    }
    if !(p.flow.is_finite() && p.flow >= 0.0) {
        return bad("flow");
    }
    if !(p.h.is_finite() && p.w.is_finite()) {
        return bad("layer height or width");
    }
    Ok(())
}

fn fmt6(v: [f64; 6]) -> String {
    list("p[", v, [7, 7, 7, 8, 8, 8])
}

/// `open`, the six numbers with their decimals, comma-separated, and `]`.
fn list(open: &str, v: [f64; 6], digits: [usize; 6]) -> String {
    let mut s = String::with_capacity(96);
    s.push_str(open);
    for (k, (x, d)) in v.into_iter().zip(digits).enumerate() {
        if k > 0 {
            s.push(',');
        }
        push_fixed(&mut s, clean(x), d);
    }
    s.push(']');
    s
}

/// No "-0.0000000" in the output.
fn clean(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x
    }
}

/// Joint values as written (radians, 7 decimals: 0.1 µrad).
fn joints(q: [f64; 6]) -> String {
    list("[", q, [7; 6])
}

fn pose(pos: DVec3, rv: DVec3) -> String {
    fmt6([pos.x, pos.y, pos.z, rv.x, rv.y, rv.z])
}

/// A position as written (7 decimals in metres), so that lengths and blend radii are computed
/// from what the controller reads.
fn round_position(p: DVec3) -> DVec3 {
    (p * 1e7).round() / 1e7
}

/// The value written for a flow fraction (5 decimals), as the controller will read it.
fn analog_value(f: f64) -> f64 {
    (f.clamp(0.0, 1.0) * 1e5).round() / 1e5
}

/// Where parts end: indices into the moves (a part is `bounds[k] .. bounds[k + 1]`).
fn split_parts(ends: &[PartEnd], max: usize) -> Vec<usize> {
    let n = ends.len();
    let mut bounds = vec![0];
    let mut start = 0;
    while n - start > max {
        let limit = start + max;
        // The latest place of the best kind within the limit.
        let best = |kind: PartEnd| (start + 1..=limit).rev().find(|&e| e < n && ends[e] == kind);
        let end = best(PartEnd::InTravel).or_else(|| best(PartEnd::AtLayerChange)).unwrap_or(limit);
        bounds.push(end);
        start = end;
    }
    bounds.push(n);
    bounds
}

/// Where a program part may end, at a waypoint: inside a travel (neither the move into it nor
/// the one out of it extrudes), at a layer change (a path ends or starts there: the flow goes
/// off or on, or the path changes while extruding), or inside a path (the bead is interrupted).
/// A part's last move blends into its retract when it extrudes, so no part stops with the flow
/// on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartEnd {
    InTravel,
    AtLayerChange,
    InsideLayer,
}

/// The program of one piece (module docs) with the tool's body along T at every point.
pub fn robot_program(piece: &Piece, name: &str, opts: &RobotOptions) -> Result<RobotProgram, ExportError> {
    let axes: Vec<DVec3> = piece.points().map(|p| p.t.normalize()).collect();
    robot_program_along(piece, name, opts, &axes)
}

/// The program of one piece with the tool's body along `axes` (one unit vector per point, in
/// print order: T, or T leaned away from the print by [`super::clearance::Leaning`]).
pub fn robot_program_along(
    piece: &Piece,
    name: &str,
    opts: &RobotOptions,
    axes: &[DVec3],
) -> Result<RobotProgram, ExportError> {
    let points: Vec<&PrintPoint> = piece.points().collect();
    if points.is_empty() {
        return Err(ExportError::EmptyPiece { piece: name.to_string() });
    }
    assert_eq!(axes.len(), points.len(), "one tool axis per point");
    for (i, p) in points.iter().enumerate() {
        check_point(name, i, p)?;
        if p.segment.extrudes() && p.flow > opts.flow_full_scale_mm3_s * (1.0 + 1e-9) {
            return Err(ExportError::FlowAboveFullScale {
                piece: name.to_string(),
                point: i,
                flow_mm3_s: p.flow,
                full_scale_mm3_s: opts.flow_full_scale_mm3_s,
            });
        }
    }
    // Tool axes and path directions in the print frame.
    let n = points.len();
    let tangent: Vec<DVec3> = (0..n)
        .map(|i| {
            let p = points[i].position;
            let ahead = points[i + 1..].iter().map(|q| q.position - p).find(|d| d.length() > MIN_MOVE_MM);
            ahead
                .or_else(|| points[..i].iter().rev().map(|q| p - q.position).find(|d| d.length() > MIN_MOVE_MM))
                .unwrap_or(DVec3::ZERO)
        })
        .collect();
    let z: Vec<DVec3> = axes.iter().map(|&a| opts.tool_axis.z(a)).collect();
    let plate = opts.plate_rotation_in_base();

    // Waypoints: the points that move.
    let mut kept: Vec<usize> = vec![0];
    for i in 1..n {
        let last = *kept.last().expect("the first point is kept");
        if points[i].position.distance(points[last].position) >= MIN_MOVE_MM {
            kept.push(i);
        }
    }
    let mut wps: Vec<Waypoint> = Vec::with_capacity(kept.len());
    for (k, &i) in kept.iter().enumerate() {
        let p = points[i];
        let pos = round_position(opts.to_base(p.position));
        let length_m = if k == 0 { 0.0 } else { pos.distance(wps[k - 1].pos) };
        let extrudes = p.segment.extrudes();
        wps.push(Waypoint {
            point: i,
            pos,
            length_m,
            speed_m_s: p.speed / 1000.0,
            extrudes,
            flow_fraction: if extrudes { p.flow / opts.flow_full_scale_mm3_s } else { 0.0 },
            blend_m: 0.0,
        });
    }
    // Moves are waypoints 1..; split them into parts.
    // At waypoint e: the move into it (e) and the one out of it (e + 1); e = 0 is never a split.
    let path_of: Vec<usize> =
        piece.paths.iter().enumerate().flat_map(|(k, path)| std::iter::repeat_n(k, path.points.len())).collect();
    let move_ends: Vec<PartEnd> = (0..wps.len() - 1)
        .map(|e| match (wps[e].extrudes, wps[e + 1].extrudes) {
            _ if e == 0 => PartEnd::InsideLayer,
            (false, false) => PartEnd::InTravel,
            (true, true) if path_of[wps[e].point] == path_of[wps[e + 1].point] => PartEnd::InsideLayer,
            _ => PartEnd::AtLayerChange,
        })
        .collect();
    let bounds = split_parts(&move_ends, opts.max_moves_per_part);
    let splits: Vec<PartSplit> =
        bounds[1..bounds.len() - 1].iter().map(|&e| PartSplit { at_point: wps[e].point, kind: move_ends[e] }).collect();
    // The waypoint of each part's last move.
    let part_last: Vec<usize> = bounds[1..].to_vec();
    // Blend radii.
    let max_r = opts.max_blend_mm / 1000.0;
    for k in 1..wps.len() {
        let is_part_end = part_last.contains(&k) || k + 1 == wps.len();
        // What follows: the next move, or at a part's end the retract along T (a `movel`).
        let (next_extrudes, next_length_m) =
            if is_part_end { (false, opts.approach_mm / 1000.0) } else { (wps[k + 1].extrudes, wps[k + 1].length_m) };
        let a = &wps[k];
        // A speed change blends (the controller changes speed within the blend, so a slowed move
        // does not stop the robot with the flow on), and so does the end of an extruding run,
        // into the next move or the retract (the flow goes off as the robot enters the blend, so
        // the bead ends coasting at most one blend radius early and the robot never stops with
        // the flow on); the start of a run stops, so the flow comes on at the path's start, and
        // so does a part's last move without flow.
        if !a.extrudes && (next_extrudes || is_part_end) {
            continue;
        }
        let r = max_r.min(BLEND_FRACTION * a.length_m).min(BLEND_FRACTION * next_length_m);
        wps[k].blend_m = (r * 1e6).floor() / 1e6;
    }

    // Every pose of every part in execution order, for the preflight, under each spin tried
    // (frames::ToolSpin): the first whose preflight passes is kept, else the one with the
    // fewest failed checks.
    let lift = |k: usize| -> DVec3 {
        let t = plate * points[wps[k].point].t.normalize();
        wps[k].pos + t * (opts.approach_mm / 1000.0)
    };
    let tcp = opts.tool_length_mm / 1000.0;
    let n_parts = bounds.len() - 1;
    let plate_in_base = opts.plate_in_base();
    let plan = |spin: ToolSpin| {
        let tool_frames = spin.frames(&z, &tangent);
        let kept_frames: Vec<DMat3> = kept.iter().map(|&i| plate * tool_frames[i]).collect();
        let mut poses: Vec<ProgramPose> = Vec::with_capacity(wps.len() + 3 * n_parts);
        let mut approach_pose = Vec::with_capacity(n_parts);
        for part in 0..n_parts {
            let (m0, m1) = (bounds[part], bounds[part + 1]);
            let at = |pos: DVec3, k: usize, kind: PoseKind| ProgramPose {
                tcp: DAffine3::from_mat3_translation(kept_frames[k], pos),
                kind,
                part,
                point: wps[k].point,
                position_mm: points[wps[k].point].position,
            };
            approach_pose.push(poses.len());
            poses.push(at(lift(m0), m0, PoseKind::Approach));
            for (k, w) in wps.iter().enumerate().take(m1 + 1).skip(m0) {
                poses.push(at(w.pos, k, PoseKind::Print));
            }
            poses.push(at(lift(m1), m1, PoseKind::Retract));
        }
        let solved = preflight::preflight(opts.robot, tcp, &plate_in_base, &poses, &opts.preflight);
        SpinPlan { spin, tool_frames, kept_frames, poses, approach_pose, solved }
    };
    let mut best: Option<SpinPlan> = None;
    for spin in opts.spin.candidates() {
        let tried = plan(spin);
        let passed = tried.solved.report.passed;
        if best.as_ref().is_none_or(|b| tried.solved.report.failure_count < b.solved.report.failure_count) {
            best = Some(tried);
        }
        if passed {
            break;
        }
    }
    let SpinPlan { spin, tool_frames, kept_frames, poses, approach_pose, solved } =
        best.expect("at least one spin is tried");
    let rvs = frames::continuous_rotation_vectors(&kept_frames);
    let farthest = poses
        .iter()
        .map(|p| p.tcp.translation.length().max((p.tcp.translation - p.tcp.matrix3.z_axis * tcp).length()))
        .fold(0.0, f64::max);
    let report = &solved.report;
    let branch_line = if report.passed {
        format!(
            "# preflight passed: IK branch {}, largest joint step {:.1} deg, wrist {:.1} deg from its singularity",
            report.branch,
            report.max_step_deg,
            report.min_wrist_deg.unwrap_or(0.0)
        )
    } else {
        format!(
            "# PREFLIGHT FAILED ({} failed checks on IK branch {}; see manifest.json): do not run unchecked",
            report.failure_count, report.branch
        )
    };

    // Text.
    let total_moves = wps.len() - 1;
    let mut parts = Vec::with_capacity(n_parts);
    let mut print_time = 0.0;
    let mut max_f = 0.0f64;
    let ao = opts.analog_output;
    for part in 0..n_parts {
        let (m0, m1) = (bounds[part], bounds[part + 1]);
        // Moves m0..m1 end at waypoints m0+1 ..= m1 and start from waypoint m0.
        let start = m0;
        let func = format!("{name}_part{:02}", part + 1);
        let time: f64 = wps[m0 + 1..=m1].iter().map(|w| w.length_m / w.speed_m_s).sum();
        print_time += time;
        let mut s = String::with_capacity(96 * (m1 - m0) + 1024);
        use std::fmt::Write as _;
        let _ = writeln!(
            s,
            "# shellflow robot export: piece {name}, part {} of {n_parts}, moves {}-{} of {total_moves}",
            part + 1,
            m0 + 1,
            m1
        );
        let _ = writeln!(
            s,
            "# robot {}; units m, rad, m/s; tool z = {}, spin {}; TCP {} mm along the tool z axis",
            opts.robot.name(),
            match opts.tool_axis {
                ToolAxis::AgainstT => "-T",
                ToolAxis::AlongT => "+T",
            },
            spin.describe(),
            opts.tool_length_mm
        );
        let _ = writeln!(
            s,
            "# build plate in the base frame: origin {:?} m, rotation vector {:?} rad",
            opts.plate_origin_m, opts.plate_rotation
        );
        let _ = writeln!(s, "{branch_line}");
        let _ = writeln!(
            s,
            "# flow on standard analog output {ao}: f = Q / {} mm^3/s; print time {:.1} s",
            opts.flow_full_scale_mm3_s, time
        );
        let _ = writeln!(s, "def {func}():");
        let _ = writeln!(s, "  set_tcp(p[0,0,{:.7},0,0,0])", tcp);
        let _ = writeln!(s, "  set_standard_analog_out({ao}, 0.00000)");
        let a = opts.acceleration_m_s2;
        let travel = opts.travel_speed_mm_s / 1000.0;
        let _ = writeln!(
            s,
            "  # approach along T: a joint move to the solution of the approach pose nearest the checked joints"
        );
        let approach = pose(lift(start), rvs[start]);
        let target = match solved.joints[approach_pose[part]] {
            Some(q) => format!("get_inverse_kin({approach}, {})", joints(q)),
            None => approach,
        };
        let _ =
            writeln!(s, "  movej({target}, a={:.5}, v={:.5})", opts.joint_acceleration_rad_s2, opts.joint_speed_rad_s);
        let _ = writeln!(s, "  movel({}, a={a:.5}, v={travel:.5}, r=0)", pose(wps[start].pos, rvs[start]));
        let mut sent = 0.0f64;
        let mut on = false;
        for (w, &rv) in wps[m0 + 1..=m1].iter().zip(&rvs[m0 + 1..=m1]) {
            let f = analog_value(w.flow_fraction);
            max_f = max_f.max(w.flow_fraction);
            if w.extrudes != on || (f - sent).abs() > opts.flow_threshold {
                let _ = writeln!(s, "  set_standard_analog_out({ao}, {f:.5})");
                sent = f;
                on = w.extrudes;
            }
            let _ =
                writeln!(s, "  movep({}, a={a:.5}, v={:.5}, r={:.6})", pose(w.pos, rv), w.speed_m_s, clean(w.blend_m));
        }
        let _ = writeln!(s, "  set_standard_analog_out({ao}, 0.00000)");
        let _ = writeln!(s, "  # retract along T");
        let _ = writeln!(s, "  movel({}, a={a:.5}, v={travel:.5}, r=0)", pose(lift(m1), rvs[m1]));
        let _ = writeln!(s, "end");
        let _ = writeln!(s, "{func}()");
        parts.push(ScriptPart { file_name: format!("{func}.script"), text: s, first_move: m0, moves: m1 - m0 });
    }
    let mut blend_mm = vec![0.0; n];
    for w in &wps {
        blend_mm[w.point] = w.blend_m * 1000.0;
    }
    Ok(RobotProgram {
        parts,
        moves: total_moves,
        print_time_s: print_time,
        max_flow_fraction: max_f,
        farthest_m: farthest,
        preflight: solved.report,
        tool_frames,
        spin,
        waypoints: wps.iter().map(|w| w.point).collect(),
        splits,
        part_ends: (0..n_parts).map(|part| (wps[bounds[part]].point, wps[bounds[part + 1]].point)).collect(),
        approach_mm: opts.approach_mm,
        blend_mm,
        flow_full_scale_mm3_s: opts.flow_full_scale_mm3_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_end_before_the_latest_travel_else_at_the_latest_layer_change_else_at_the_limit() {
        use PartEnd::*;
        let mut e = vec![InsideLayer; 250];
        e[40] = InTravel;
        e[90] = AtLayerChange;
        e[150] = InTravel;
        e[160] = AtLayerChange;
        // A travel within the limit wins over a later layer change; then the layer change.
        assert_eq!(split_parts(&e, 100), vec![0, 40, 90, 150, 250]);
        assert_eq!(split_parts(&[InsideLayer; 250], 100), vec![0, 100, 200, 250]);
        assert_eq!(split_parts(&[InsideLayer; 100], 100), vec![0, 100]);
    }
}
