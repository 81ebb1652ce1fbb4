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
//! **Planning the moves.** Before the program is made, [`plan_moves`] adds points to a piece's
//! sequence where the motion rules need them:
//! - an extruding move whose print direction T turns by more than
//!   [`MotionOptions::step_deg`] is split into equal moves (position, T, normal, layer height
//!   and flow interpolated), so no pose-to-pose turn while extruding approaches the angle bound;
//!   the rate bound is then met by slowing down;
//! - a move without extrusion that is not a layer step ([`crate::fab::is_layer_step`]) and is
//!   longer than [`MotionOptions::lift_above_mm`] or turns the tool by more than `step_deg`
//!   becomes a **lifted travel** (the tool does not turn or sweep next to the print): up along T from
//!   where the last path ended to [`MotionOptions::travel_clearance_mm`] above the highest
//!   material printed so far, across at that height while the tool turns to the next path's T
//!   (in steps of at most `step_deg`), and down along that T onto the next path's start. Nothing
//!   printed lies above the last layer along T, so the tip clears the print; the tool body
//!   stands above its tip within the tilt bound.
//!
//! It works in the print frame (mm, plate at z = 0) on the program's waypoints (the print
//! points a move ends at, as `urscript` keeps them) and their tool frames. The tool body against
//! the printed material is [`super::clearance`]'s rule; the check here samples it on the final
//! program like the plate.

use glam::{DMat3, DQuat, DVec3};

use super::clearance::{body_axis, LeanOptions, Printed};
use crate::fab::{is_layer_step, Piece, PrintPoint, SegmentType};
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
    /// The slowest a move may be slowed to, as a share of its own speed (default 0.1: 1.5 mm/s
    /// at the paper's 15 mm/s, the flow scaled with it); 1 turns slowing down off.
    pub min_speed_share: f64,
    /// Largest turn of T between the points of a planned move (default 15°, a third of the
    /// angle bound: the spin about the axis adds to it).
    pub step_deg: f64,
    /// Moves without extrusion longer than this (mm), or turning by more than `step_deg`, that
    /// are not layer steps are lifted travels (default 5 mm, two bead widths).
    pub lift_above_mm: f64,
    /// How far above the highest printed material a lifted travel goes (default 5 mm).
    pub travel_clearance_mm: f64,
    /// The most the tool's axis may lean from T to keep its body off the print, degrees
    /// (default 45: the nozzle still lays its bead at the tip), and how fast a lean ramps in
    /// and out along the motion, degrees per mm (default 2). See [`super::clearance`].
    pub max_lean_deg: f64,
    pub lean_ramp_deg_per_mm: f64,
}

impl Default for MotionOptions {
    fn default() -> Self {
        MotionOptions {
            max_turn_deg: 45.0,
            max_turn_rate_deg_s: 90.0,
            sample_mm: 5.0,
            sample_deg: 5.0,
            min_speed_share: 0.1,
            step_deg: 15.0,
            lift_above_mm: 5.0,
            travel_clearance_mm: 5.0,
            max_lean_deg: 45.0,
            lean_ramp_deg_per_mm: 2.0,
        }
    }
}

impl MotionOptions {
    /// The bounds of leaning the tool off the print ([`super::clearance::Leaning`]).
    pub fn lean(&self) -> LeanOptions {
        LeanOptions {
            max_deg: self.max_lean_deg,
            ramp_deg_per_mm: self.lean_ramp_deg_per_mm,
            sample_mm: self.sample_mm,
            sample_deg: self.sample_deg,
        }
    }
}

/// What [`plan_moves`] added to a piece.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MovePlan {
    /// Extruding moves split because T turns fast along them, and the points added.
    pub split_moves: usize,
    pub split_points: usize,
    /// Travels lifted above the print, and the points added.
    pub lifted_travels: usize,
    pub lift_points: usize,
}

/// The unit vector a fraction `f` of the way from unit `a` to unit `b` along the great circle.
fn slerp_dir(a: DVec3, b: DVec3, f: f64) -> DVec3 {
    DQuat::IDENTITY.slerp(DQuat::from_rotation_arc(a, b), f) * a
}

/// Adds the points the motion rules need to a piece's sequence (module docs): splits fast-turning
/// extruding moves and lifts travels. Returns the planned piece, or `None` when nothing was added.
pub fn plan_moves(piece: &Piece, opts: &MotionOptions) -> Option<(Piece, MovePlan)> {
    let mut plan = MovePlan::default();
    let mut out = piece.clone();
    let mut prev: Option<PrintPoint> = None;
    let mut printed = HeightGrid::default();
    for path in out.paths.iter_mut() {
        let mut pts: Vec<PrintPoint> = Vec::with_capacity(path.points.len());
        for &p in &path.points {
            if let Some(a) = prev {
                let turn = a.t.angle_between(p.t).to_degrees();
                let length = a.position.distance(p.position);
                if p.segment.extrudes() && turn > opts.step_deg {
                    let n = (turn / opts.step_deg).ceil() as usize;
                    for s in 1..n {
                        let f = s as f64 / n as f64;
                        let h = a.h + (p.h - a.h) * f;
                        // The bead's cross-section follows h: the flow per layer height of `p`.
                        let flow = p.flow * h / p.h;
                        pts.push(PrintPoint {
                            position: a.position.lerp(p.position, f),
                            t: slerp_dir(a.t, p.t, f),
                            normal: a.normal.lerp(p.normal, f).normalize_or(p.normal),
                            h,
                            flow,
                            rung: None,
                            ..p
                        });
                    }
                    plan.split_moves += 1;
                    plan.split_points += n - 1;
                } else if !p.segment.extrudes()
                    && p.segment != SegmentType::Start
                    && (length > opts.lift_above_mm || turn > opts.step_deg)
                    && !is_layer_step(&a, &p)
                {
                    let safe_z = printed
                        .highest_near(a.position, p.position, TRAVEL_CORRIDOR_MM)
                        .max(a.position.z)
                        .max(p.position.z)
                        + opts.travel_clearance_mm;
                    let up = |q: &PrintPoint| -> DVec3 {
                        let s = ((safe_z - q.position.z) / q.t.z.max(MIN_LIFT_COS)).max(opts.travel_clearance_mm);
                        q.position + q.t * s
                    };
                    let (l1, l2) = (up(&a), up(&p));
                    let n = (turn / opts.step_deg).ceil().max(1.0) as usize;
                    let travel = |position: DVec3, t: DVec3| PrintPoint { position, t, rung: None, ..p };
                    pts.push(travel(l1, a.t));
                    for s in 1..=n {
                        let f = s as f64 / n as f64;
                        pts.push(travel(l1.lerp(l2, f), slerp_dir(a.t, p.t, f)));
                    }
                    plan.lifted_travels += 1;
                    plan.lift_points += n + 1;
                }
            }
            if p.segment.extrudes() {
                printed.insert(p.position);
            }
            pts.push(p);
            prev = Some(p);
        }
        path.points = pts;
    }
    (plan != MovePlan::default()).then_some((out, plan))
}

/// How far from a travel's straight line (in plan) printed material counts for its height, mm:
/// the nozzle cone's radius 25 mm up from its tip is about 17 mm.
const TRAVEL_CORRIDOR_MM: f64 = 20.0;

/// The highest printed point per square cell of the plate (in plan).
#[derive(Default)]
struct HeightGrid {
    top: std::collections::HashMap<(i64, i64), f64>,
}

impl HeightGrid {
    const CELL_MM: f64 = 10.0;

    fn cell(x: f64, y: f64) -> (i64, i64) {
        ((x / Self::CELL_MM).floor() as i64, (y / Self::CELL_MM).floor() as i64)
    }

    fn insert(&mut self, p: DVec3) {
        let z = self.top.entry(Self::cell(p.x, p.y)).or_insert(f64::NEG_INFINITY);
        *z = z.max(p.z);
    }

    /// The highest point in the cells of the box around the segment `a b` (in plan) grown by
    /// `r`: at least everything within `r` of the segment.
    fn highest_near(&self, a: DVec3, b: DVec3, r: f64) -> f64 {
        let (lo, hi) = (a.min(b) - DVec3::splat(r), a.max(b) + DVec3::splat(r));
        let ((x0, y0), (x1, y1)) = (Self::cell(lo.x, lo.y), Self::cell(hi.x, hi.y));
        let mut top = f64::NEG_INFINITY;
        for x in x0..=x1 {
            for y in y0..=y1 {
                if let Some(&z) = self.top.get(&(x, y)) {
                    top = top.max(z);
                }
            }
        }
        top
    }
}

/// The least vertical component of T used to find how far along T a lifted travel rises (T
/// within 60° of vertical has at least 0.5; a steeper one rises by the clearance).
const MIN_LIFT_COS: f64 = 0.5;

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
    /// Sampled poses where the tool body touches printed material ([`super::clearance`]), and
    /// the first: the print point of its move, the point that laid the bead, how far up the tool.
    pub poses_touching_print: usize,
    pub first_touch: Option<FirstTouch>,
    /// Each touching pose as (the print point its move starts from, the one it ends at, how far
    /// along): where [`super::clearance::Leaning::lean_between`] leans further.
    #[serde(skip)]
    pub touching: Vec<(usize, usize, f64)>,
    /// How the tool leaned away from the print ([`super::clearance::Leaning`]).
    pub lean: super::clearance::LeanReport,
    /// What [`plan_moves`] added.
    pub planned: MovePlan,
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
        if let Some(t) = &self.first_touch {
            out.push(format!(
                "the tool body touches printed material at {} sampled poses (leaning up to {:.0}° did not clear it), \
                 first on the move to point {}: the bead laid by point {}, {:.1} mm up the tool",
                self.poses_touching_print, self.bounds.max_lean_deg, t.at_point, t.bead_of_point, t.up_mm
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

/// Where the tool body first touches the print (see [`MotionCheck::first_touch`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FirstTouch {
    pub at_point: usize,
    pub bead_of_point: usize,
    pub up_mm: f64,
}

/// The angle of the rotation from `a` to `b`, degrees.
fn turn_deg(a: &DMat3, b: &DMat3) -> f64 {
    DQuat::from_mat3(a).angle_between(DQuat::from_mat3(b)).to_degrees()
}

/// The lowest point of the tool with its tip at `tip` and its frame `frame` (the body runs from
/// the tip back towards the flange, along −z of the tool frame), mm above the plate.
fn lowest_tool_z(tool: &ToolModel, tip: DVec3, frame: &DMat3) -> f64 {
    tip.z - tool.reach_below_tip(body_axis(frame))
}

/// The moves of a program's parts on and off the print: per part the print points of its first
/// and last move, and how far along T above them its approach starts and its retract ends (mm).
/// Between parts the tool goes from one retract to the next approach.
pub struct Lifts<'a> {
    pub part_ends: &'a [(usize, usize)],
    pub approach_mm: f64,
}

/// Checks a program's motion: `points` in print order, `frames` their tool frames (print
/// frame), `waypoints` the indices of the points the program moves to, in order, `lifts` its
/// approaches and retracts, `printed` the beads of `points` ([`Printed::of`]): its poses
/// ([`check_poses`]) and its turns ([`check_turns`]).
pub fn check_motion(
    points: &[PrintPoint],
    frames: &[DMat3],
    waypoints: &[usize],
    lifts: &Lifts<'_>,
    printed: &Printed,
    tool: &ToolModel,
    opts: &MotionOptions,
) -> MotionCheck {
    let mut c = check_poses(points, frames, waypoints, lifts, printed, tool, opts);
    check_turns(&mut c, points, frames, waypoints, opts);
    c
}

/// Poses a fraction of the way along a move from `(a, fa)` to `(b, fb)` (tip, frame), at most
/// `opts`' distance and turn apart: `(fraction, tip, frame)`, the start included if `from_start`.
fn poses_along<'a>(
    (a, fa): (DVec3, &'a DMat3),
    (b, fb): (DVec3, &'a DMat3),
    opts: &MotionOptions,
    from_start: bool,
) -> impl Iterator<Item = (f64, DVec3, DMat3)> + 'a {
    let n = crate::tool::samples_along(a.distance(b), turn_deg(fa, fb), opts.sample_mm, opts.sample_deg);
    let (qa, qb) = (DQuat::from_mat3(fa), DQuat::from_mat3(fb));
    (usize::from(!from_start)..=n).map(move |s| {
        let f = s as f64 / n as f64;
        (f, a.lerp(b, f), DMat3::from_quat(qa.slerp(qb, f)))
    })
}

/// The pose part of [`check_motion`]: the tool above the plate and clear of the print at poses
/// sampled along every move, the approaches, retracts and moves between parts included (the
/// turn fields are left at zero). Depends on the poses only, not on the speeds.
pub fn check_poses(
    points: &[PrintPoint],
    frames: &[DMat3],
    waypoints: &[usize],
    lifts: &Lifts<'_>,
    printed: &Printed,
    tool: &ToolModel,
    opts: &MotionOptions,
) -> MotionCheck {
    let mut c = MotionCheck { lowest_tool_z_mm: f64::INFINITY, bounds: *opts, ..Default::default() };
    // A pose on the move ending at print point `at`, the beads laid up to point `start`
    // counting as printed (those of the points a move skips are its own); whether it touches.
    let note = |c: &mut MotionCheck, tip: DVec3, frame: &DMat3, at: usize, start: usize| -> bool {
        c.samples += 1;
        let z = lowest_tool_z(tool, tip, frame);
        if z < c.lowest_tool_z_mm {
            c.lowest_tool_z_mm = z;
            c.lowest_at_point = at;
        }
        let touch = printed.touch(tool, tip, body_axis(frame), start + 1);
        if let Some(touch) = touch {
            c.poses_touching_print += 1;
            c.first_touch.get_or_insert(FirstTouch { at_point: at, bead_of_point: touch.owner, up_mm: touch.up_mm });
        }
        touch.is_some()
    };
    if let Some(&first) = waypoints.first() {
        note(&mut c, points[first].position, &frames[first], first, first);
    }
    for pair in waypoints.windows(2) {
        let (i, j) = (pair[0], pair[1]);
        for (f, tip, frame) in
            poses_along((points[i].position, &frames[i]), (points[j].position, &frames[j]), opts, false)
        {
            if note(&mut c, tip, &frame, j, i) {
                c.touching.push((i, j, f));
            }
        }
    }
    // On and off the print: the approach down onto each part's first point, the retract up
    // from its last, the move from one part's retract to the next one's approach; the beads laid
    // up to the part's first point (approach) or its last count as printed.
    let above = |i: usize| points[i].position + points[i].t.normalize() * lifts.approach_mm;
    for (k, &(first, last)) in lifts.part_ends.iter().enumerate() {
        let mut moves = Vec::with_capacity(3);
        if let Some(&(_, prev_last)) = k.checked_sub(1).and_then(|p| lifts.part_ends.get(p)) {
            moves.push(((above(prev_last), prev_last), (above(first), first), prev_last, false));
        }
        moves.push(((above(first), first), (points[first].position, first), first, k == 0));
        moves.push(((points[last].position, last), (above(last), last), last, false));
        for ((a, fa), (b, fb), start, from_start) in moves {
            for (_, tip, frame) in poses_along((a, &frames[fa]), (b, &frames[fb]), opts, from_start) {
                note(&mut c, tip, &frame, start, start);
            }
        }
    }
    if c.lowest_tool_z_mm == f64::INFINITY {
        c.lowest_tool_z_mm = 0.0;
    }
    c
}

/// The turn part of [`check_motion`], into `c`: while extruding, the largest turn between
/// consecutive poses and the largest turn rate at the programmed speed, and the moves over
/// either bound.
pub fn check_turns(
    c: &mut MotionCheck,
    points: &[PrintPoint],
    frames: &[DMat3],
    waypoints: &[usize],
    opts: &MotionOptions,
) {
    for pair in waypoints.windows(2) {
        let (i, j) = (pair[0], pair[1]);
        let (a, b) = (&points[i], &points[j]);
        if !b.segment.extrudes() {
            continue;
        }
        let turn = turn_deg(&frames[i], &frames[j]);
        let length = a.position.distance(b.position);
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

    /// The motion check of a sequence with no parts, no printed material and the default tool
    /// and bounds.
    fn free_motion(points: &[PrintPoint], frames: &[DMat3], waypoints: &[usize]) -> MotionCheck {
        let lifts = Lifts { part_ends: &[], approach_mm: 20.0 };
        check_motion(points, frames, waypoints, &lifts, &Printed::default(), &ToolModel::default(), &Default::default())
    }

    #[test]
    fn a_vertical_tool_above_the_plate_turning_slowly_passes() {
        let pts: Vec<PrintPoint> = (0..10).map(|i| point(i as f64 * 10.0, 5.0, SegmentType::Wall)).collect();
        let frames: Vec<DMat3> = (0..10).map(|i| frame(i as f64)).collect();
        let c = free_motion(&pts, &frames, &(0..10).collect::<Vec<_>>());
        assert!(c.problems().is_empty(), "{:?}", c.problems());
        assert!((c.max_turn_deg - 1.0).abs() < 1e-6);
        assert!((c.max_turn_rate_deg_s - 1.5).abs() < 1e-6, "1° over 10 mm at 15 mm/s");
    }

    #[test]
    fn a_turn_of_fifty_degrees_while_extruding_fails_and_names_its_point() {
        let pts = vec![point(0.0, 50.0, SegmentType::Wall), point(10.0, 50.0, SegmentType::Wall)];
        let c = free_motion(&pts, &[frame(0.0), frame(50.0)], &[0, 1]);
        assert_eq!((c.moves_over_turn, c.max_turn_at_point), (1, 1));
        assert!(c.problems()[0].contains("turns 50°"), "{:?}", c.problems());
        // Not extruding, the same turn is a travel: no orientation failure.
        let travel = vec![point(0.0, 50.0, SegmentType::Wall), point(10.0, 50.0, SegmentType::Transition)];
        let c = free_motion(&travel, &[frame(0.0), frame(50.0)], &[0, 1]);
        assert_eq!(c.moves_over_turn + c.moves_over_rate, 0);
    }

    #[test]
    fn a_tilted_tool_near_the_plate_reaches_below_it() {
        // Tilted 60° at 5 mm: the body's cylinder comes down far below the tip.
        let pts = vec![point(0.0, 5.0, SegmentType::Wall), point(1.0, 5.0, SegmentType::Wall)];
        let c = free_motion(&pts, &[frame(60.0), frame(60.0)], &[0, 1]);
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
        let c = free_motion(&pts, &frames, &[0, 1]);
        assert_eq!(c.moves_over_rate, 0, "{c:?}");
        // 40° over 0.2 mm would need 0.44 mm/s, below a tenth of 15: slowed to 1.5, still too fast.
        let mut pts = vec![point(0.0, 50.0, SegmentType::Wall), point(0.2, 50.0, SegmentType::Wall)];
        let frames = [frame(0.0), frame(40.0)];
        slow_down(&mut pts, &frames, &[0, 1], &Default::default());
        assert!((pts[1].speed - 1.5).abs() < 1e-9);
        let c = free_motion(&pts, &frames, &[0, 1]);
        assert_eq!(c.moves_over_rate, 1, "{c:?}");
    }

    fn piece_of(paths: Vec<Vec<PrintPoint>>) -> Piece {
        use crate::fab::{PathKind, PrintPath, Transform};
        Piece {
            side: crate::mesh::Family::U,
            patch: 0,
            faces: Vec::new(),
            removed_faces: Vec::new(),
            strips: Vec::new(),
            paths: paths
                .into_iter()
                .map(|points| PrintPath { kind: PathKind::Wall, strip: Some(0), layer: 1, closed: false, points })
                .collect(),
            wall: None,
            transform: Transform::default(),
            up: DVec3::Z,
            ribs: Vec::new(),
            screws: Vec::new(),
            summary: Default::default(),
            checks: Default::default(),
        }
    }

    fn tilted(mut p: PrintPoint, deg: f64) -> PrintPoint {
        p.t = DVec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos());
        p
    }

    #[test]
    fn an_extruding_move_whose_print_direction_turns_fast_is_split_into_turns_of_at_most_the_step() {
        let a = tilted(point(0.0, 10.0, SegmentType::Wall), -20.0);
        let b = tilted(point(3.0, 10.0, SegmentType::Wall), 40.0);
        let (planned, plan) =
            plan_moves(&piece_of(vec![vec![a, b]]), &Default::default()).expect("a 60° turn is split");
        let pts = &planned.paths[0].points;
        assert_eq!((plan.split_moves, plan.split_points, pts.len()), (1, 3, 5), "60° in four steps of 15°");
        for w in pts.windows(2) {
            assert!(w[0].t.angle_between(w[1].t).to_degrees() <= 15.0 + 1e-9);
            assert!(w[1].segment.extrudes() && (w[1].position.x - w[0].position.x - 0.75).abs() < 1e-9);
        }
        assert_eq!(plan_moves(&piece_of(vec![vec![a, tilted(b, -10.0)]]), &Default::default()), None);
    }

    #[test]
    fn a_travel_between_paths_rises_above_the_printed_material_turns_up_there_and_comes_down_along_t() {
        // A path printed up to z 30, then a travel to a path starting 40 mm away at z 12.
        let first: Vec<PrintPoint> =
            (0..=10).map(|i| point(i as f64, 10.0 + 2.0 * i as f64, SegmentType::Wall)).collect();
        let start = tilted(point(50.0, 12.0, SegmentType::Transition), 30.0);
        let next = vec![start, tilted(point(55.0, 12.0, SegmentType::Wall), 30.0)];
        let (planned, plan) =
            plan_moves(&piece_of(vec![first, next]), &Default::default()).expect("the travel is lifted");
        assert_eq!(plan.lifted_travels, 1);
        let pts = &planned.paths[1].points;
        let lifted = &pts[..pts.len() - 2];
        assert_eq!(lifted.len(), plan.lift_points);
        // Up along the last T (vertical) from (10, 30) to 5 mm above the highest bead (z 30) …
        assert!((lifted[0].position - DVec3::new(10.0, 0.0, 35.0)).length() < 1e-9, "{:?}", lifted[0].position);
        // … across at that height, turning to the next T in steps of at most 15° …
        for w in lifted.windows(2) {
            assert!((w[1].position.z - 35.0).abs() < 1e-9);
            assert!(w[0].t.angle_between(w[1].t).to_degrees() <= 15.0 + 1e-9);
        }
        // … to the point above the next start along its T, then down onto it.
        let above = *lifted.last().unwrap();
        assert!((above.position - start.position).cross(start.t).length() < 1e-9);
        assert!(lifted.iter().all(|p| !p.segment.extrudes()));
        assert_eq!(pts[pts.len() - 2], start);
        // A layer step (one layer up along T) is not lifted.
        let step = vec![point(10.0, 32.0, SegmentType::Transition), point(11.0, 32.0, SegmentType::Wall)];
        let first: Vec<PrintPoint> = (0..=10).map(|i| point(i as f64, 30.0, SegmentType::Wall)).collect();
        assert_eq!(plan_moves(&piece_of(vec![first, step]), &Default::default()), None);
    }
}
