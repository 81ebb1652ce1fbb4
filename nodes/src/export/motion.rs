//! The tool's motion along a piece's program, checked before anything is written: the tool
//! (the shared [`ToolModel`]) never reaches below the build plate at poses sampled along every
//! move, and while extruding its orientation turns by at most a stated angle between
//! consecutive poses and at most a stated rate at the programmed speed.
//!
//! **Slowing down.** Where the tool would turn faster than the rate bound while extruding,
//! [`slow_down`] lowers the speed of that move until it does not (to at most
//! [`MotionOptions::min_speed_share`] of its speed), with the flow scaled by the same factor so
//! the bead keeps its `h·w` per mm; the print time shows it. A turn beyond the angle bound
//! between two poses cannot be slowed away and stays a failure.
//!
//! It works in the print frame (mm, plate at z = 0) on the program's waypoints (the print
//! points a move ends at, as `urscript` keeps them) and their tool frames. It does not check the
//! tool against the printed material.

use glam::{DMat3, DQuat, DVec3};

use crate::fab::PrintPoint;
use crate::tool::ToolModel;

/// The motion bounds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct MotionOptions {
    /// Largest turn of the tool frame (spin about its axis included) between consecutive
    /// extruding poses, degrees (default 45).
    pub max_turn_deg: f64,
    /// Largest turn rate of the tool frame while extruding, at the programmed speed, degrees
    /// per second (default 90).
    pub max_turn_rate_deg_s: f64,
    /// Greatest distance (mm) and turn (degrees) between poses sampled along a move for the
    /// plate check (default 5 and 5).
    pub sample_mm: f64,
    pub sample_deg: f64,
    /// The slowest a move may be slowed to, as a share of its own speed (default 0.25); 1 turns
    /// slowing down off.
    pub min_speed_share: f64,
}

impl Default for MotionOptions {
    fn default() -> Self {
        MotionOptions {
            max_turn_deg: 45.0,
            max_turn_rate_deg_s: 90.0,
            sample_mm: 5.0,
            sample_deg: 5.0,
            min_speed_share: 0.25,
        }
    }
}

/// The share of the rate bound a slowed move is slowed to.
const RATE_MARGIN: f64 = 0.98;

/// Lowers the speed (and the flow with it) of every extruding move that turns the tool faster
/// than the rate bound (module docs): `points` in print order, `frames` their tool frames,
/// `waypoints` the points the program moves to. Returns how many moves were slowed.
pub fn slow_down(points: &mut [PrintPoint], frames: &[DMat3], waypoints: &[usize], opts: &MotionOptions) -> usize {
    let mut slowed = 0;
    for pair in waypoints.windows(2) {
        let (i, j) = (pair[0], pair[1]);
        if !points[j].segment.extrudes() {
            continue;
        }
        let turn = turn_deg(&frames[i], &frames[j]);
        let length = points[i].position.distance(points[j].position);
        let b = &mut points[j];
        if turn <= 1e-9 || turn * b.speed / length.max(1e-9) <= opts.max_turn_rate_deg_s {
            continue;
        }
        // A little under the bound, so the written (rounded) program stays within it.
        let target = RATE_MARGIN * opts.max_turn_rate_deg_s * length / turn;
        let speed = target.max(opts.min_speed_share * b.speed);
        let factor = speed / b.speed;
        b.speed = speed;
        b.flow *= factor;
        slowed += 1;
    }
    slowed
}

/// What the motion check measured on one piece's program.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MotionCheck {
    /// Poses sampled along the moves for the plate check.
    pub samples: usize,
    /// The lowest point of the tool over every sample, mm above the plate, and the print point
    /// of the move it is on.
    pub lowest_tool_z_mm: f64,
    pub lowest_at_point: usize,
    /// The largest turn between consecutive extruding poses (degrees) and where it ends.
    pub max_turn_deg: f64,
    pub max_turn_at_point: usize,
    /// The largest turn rate while extruding (degrees per second) and where it ends.
    pub max_turn_rate_deg_s: f64,
    pub max_rate_at_point: usize,
    /// Extruding moves over either bound.
    pub moves_over_turn: usize,
    pub moves_over_rate: usize,
    /// Extruding moves slowed down to keep the rate bound ([`slow_down`]).
    pub slowed_moves: usize,
    /// The bounds it was checked against.
    pub bounds: MotionOptions,
}

impl MotionCheck {
    /// What is wrong, in words (empty when the motion is within its bounds).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.lowest_tool_z_mm < 0.0 {
            out.push(format!(
                "the tool reaches {:.1} mm below the build plate on the move to point {}",
                -self.lowest_tool_z_mm, self.lowest_at_point
            ));
        }
        if self.moves_over_turn > 0 {
            out.push(format!(
                "the tool turns {:.0}° between two extruding poses (at most {:.0}°; {} moves), first worst at point {}",
                self.max_turn_deg, self.bounds.max_turn_deg, self.moves_over_turn, self.max_turn_at_point
            ));
        }
        if self.moves_over_rate > 0 {
            out.push(format!(
                "the tool turns at {:.0}°/s while extruding (at most {:.0}°/s; {} moves), worst on the move to point {}",
                self.max_turn_rate_deg_s, self.bounds.max_turn_rate_deg_s, self.moves_over_rate, self.max_rate_at_point
            ));
        }
        out
    }
}

/// The angle of the rotation from `a` to `b`, degrees.
fn turn_deg(a: &DMat3, b: &DMat3) -> f64 {
    DQuat::from_mat3(a).angle_between(DQuat::from_mat3(b)).to_degrees()
}

/// The lowest point of the tool with its tip at `tip` and its frame `frame` (the body runs from
/// the tip back towards the flange, along −z of the tool frame), mm above the plate.
fn lowest_tool_z(tool: &ToolModel, tip: DVec3, frame: &DMat3) -> f64 {
    let body = -frame.z_axis.normalize();
    tip.z - tool.reach_below_tip(body)
}

/// Checks a program's motion: `points` in print order, `frames` their tool frames (print
/// frame), `waypoints` the indices of the points the program moves to, in order.
pub fn check_motion(
    points: &[PrintPoint],
    frames: &[DMat3],
    waypoints: &[usize],
    tool: &ToolModel,
    opts: &MotionOptions,
) -> MotionCheck {
    let mut c = MotionCheck { lowest_tool_z_mm: f64::INFINITY, bounds: *opts, ..Default::default() };
    let note_low = |c: &mut MotionCheck, z: f64, point: usize| {
        c.samples += 1;
        if z < c.lowest_tool_z_mm {
            c.lowest_tool_z_mm = z;
            c.lowest_at_point = point;
        }
    };
    if let Some(&first) = waypoints.first() {
        note_low(&mut c, lowest_tool_z(tool, points[first].position, &frames[first]), first);
    }
    for pair in waypoints.windows(2) {
        let (i, j) = (pair[0], pair[1]);
        let (a, b) = (&points[i], &points[j]);
        let turn = turn_deg(&frames[i], &frames[j]);
        let length = a.position.distance(b.position);
        let n = (length / opts.sample_mm).max(turn / opts.sample_deg).ceil().clamp(1.0, 1e4) as usize;
        let (qa, qb) = (DQuat::from_mat3(&frames[i]), DQuat::from_mat3(&frames[j]));
        for s in 1..=n {
            let f = s as f64 / n as f64;
            let frame = DMat3::from_quat(qa.slerp(qb, f));
            note_low(&mut c, lowest_tool_z(tool, a.position.lerp(b.position, f), &frame), j);
        }
        if !b.segment.extrudes() {
            continue;
        }
        if turn > c.max_turn_deg {
            c.max_turn_deg = turn;
            c.max_turn_at_point = j;
        }
        if turn > opts.max_turn_deg {
            c.moves_over_turn += 1;
        }
        let rate = if turn <= 1e-9 { 0.0 } else { turn * b.speed / length.max(1e-9) };
        if rate > c.max_turn_rate_deg_s {
            c.max_turn_rate_deg_s = rate;
            c.max_rate_at_point = j;
        }
        if rate > opts.max_turn_rate_deg_s {
            c.moves_over_rate += 1;
        }
    }
    if c.lowest_tool_z_mm == f64::INFINITY {
        c.lowest_tool_z_mm = 0.0;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fab::SegmentType;

    fn point(x: f64, z: f64, segment: SegmentType) -> PrintPoint {
        PrintPoint {
            position: DVec3::new(x, 0.0, z),
            t: DVec3::Z,
            normal: DVec3::Y,
            h: 2.0,
            w: 2.5,
            speed: 15.0,
            flow: 75.0,
            segment,
            rung: None,
        }
    }

    /// A tool pointing down (z = −T) turned by `deg` about y.
    fn frame(deg: f64) -> DMat3 {
        DMat3::from_rotation_y(deg.to_radians()) * DMat3::from_cols(DVec3::X, -DVec3::Y, -DVec3::Z)
    }

    #[test]
    fn a_vertical_tool_above_the_plate_turning_slowly_passes() {
        let pts: Vec<PrintPoint> = (0..10).map(|i| point(i as f64 * 10.0, 5.0, SegmentType::Wall)).collect();
        let frames: Vec<DMat3> = (0..10).map(|i| frame(i as f64)).collect();
        let c = check_motion(&pts, &frames, &(0..10).collect::<Vec<_>>(), &ToolModel::default(), &Default::default());
        assert!(c.problems().is_empty(), "{:?}", c.problems());
        assert!((c.max_turn_deg - 1.0).abs() < 1e-6);
        assert!((c.max_turn_rate_deg_s - 1.5).abs() < 1e-6, "1° over 10 mm at 15 mm/s");
    }

    #[test]
    fn a_turn_of_fifty_degrees_while_extruding_fails_and_names_its_point() {
        let pts = vec![point(0.0, 50.0, SegmentType::Wall), point(10.0, 50.0, SegmentType::Wall)];
        let c = check_motion(&pts, &[frame(0.0), frame(50.0)], &[0, 1], &ToolModel::default(), &Default::default());
        assert_eq!((c.moves_over_turn, c.max_turn_at_point), (1, 1));
        assert!(c.problems()[0].contains("turns 50°"), "{:?}", c.problems());
        // Not extruding, the same turn is a travel: no orientation failure.
        let travel = vec![point(0.0, 50.0, SegmentType::Wall), point(10.0, 50.0, SegmentType::Transition)];
        let c = check_motion(&travel, &[frame(0.0), frame(50.0)], &[0, 1], &ToolModel::default(), &Default::default());
        assert_eq!(c.moves_over_turn + c.moves_over_rate, 0);
    }

    #[test]
    fn a_tilted_tool_near_the_plate_reaches_below_it() {
        // Tilted 60° at 5 mm: the body's cylinder comes down far below the tip.
        let pts = vec![point(0.0, 5.0, SegmentType::Wall), point(1.0, 5.0, SegmentType::Wall)];
        let c = check_motion(&pts, &[frame(60.0), frame(60.0)], &[0, 1], &ToolModel::default(), &Default::default());
        assert!(c.lowest_tool_z_mm < 0.0, "{c:?}");
        assert!(c.problems()[0].contains("below the build plate"), "{:?}", c.problems());
    }

    #[test]
    fn a_fast_turn_is_slowed_to_the_rate_bound_with_its_flow_and_a_turn_too_fast_to_slow_stays_too_fast() {
        // 20° over 2 mm at 15 mm/s is 150°/s: slowed to 0.98 · 9 mm/s (just under 90°/s), flow
        // by the same factor.
        let mut pts = vec![point(0.0, 50.0, SegmentType::Wall), point(2.0, 50.0, SegmentType::Wall)];
        let frames = [frame(0.0), frame(20.0)];
        assert_eq!(slow_down(&mut pts, &frames, &[0, 1], &Default::default()), 1);
        assert!((pts[1].speed - 8.82).abs() < 1e-9 && (pts[1].flow - 44.1).abs() < 1e-9, "{:?}", pts[1]);
        let c = check_motion(&pts, &frames, &[0, 1], &ToolModel::default(), &Default::default());
        assert_eq!(c.moves_over_rate, 0, "{c:?}");
        // 40° over 0.5 mm would need 2.8 mm/s, below a quarter of 15: slowed to 3.75, still too fast.
        let mut pts = vec![point(0.0, 50.0, SegmentType::Wall), point(0.5, 50.0, SegmentType::Wall)];
        let frames = [frame(0.0), frame(40.0)];
        slow_down(&mut pts, &frames, &[0, 1], &Default::default());
        assert!((pts[1].speed - 3.75).abs() < 1e-9);
        let c = check_motion(&pts, &frames, &[0, 1], &ToolModel::default(), &Default::default());
        assert_eq!(c.moves_over_rate, 1, "{c:?}");
    }
}
