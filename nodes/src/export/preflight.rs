//! The preflight of a robot program: every pose of a piece's program solved with the arm's
//! inverse kinematics on one branch, joint values chosen continuous from pose to pose, and the
//! checks that decide whether the program can run.
//!
//! **Poses.** The input is the program's poses in execution order across all of a piece's
//! parts (approach, start, print moves, retract of part 1, then of part 2, …) as TCP poses in
//! the robot's base frame. The flange is the TCP moved back by the tool length along the tool
//! z axis (`set_tcp(p[0,0,L,0,0,0])`). Moves the controller makes in Cartesian space (every
//! move but the `movej` to an approach pose, which moves in joint space) are also checked
//! between their ends: at points at most [`PreflightOptions::sample_mm`] and
//! [`PreflightOptions::sample_deg`] apart (position interpolated linearly, orientation by
//! slerp, as the controller does).
//!
//! **Branch and joint values.** One [`Branch`] is kept for the whole piece: the one named in
//! [`PreflightOptions::branch`], or else of the eight the one with the fewest failed checks,
//! then the highest lowest elbow above the plate, then the largest singularity margin, then the
//! smallest largest joint step. Along the
//! sequence each joint whose range allows it (±360°) takes the value nearest the previous one
//! (unwrapped, not in (−π, π]); at the wrist singularity wrist 3 keeps its previous value.
//! Finally each unwrapped joint's whole trajectory is shifted by the multiple of 2π that
//! centres it in the joint's range, so that the program starts where the turns it makes fit.
//!
//! **Checks** (each a [`Check`], thresholds in [`PreflightOptions`]):
//! - every pose and every point checked between two is reachable on the branch;
//! - no joint turns by more than `max_joint_step_deg` (default 60°) between consecutive poses:
//!   such a step is a branch flip or a pass by a singularity;
//! - |sin q₅| ≥ sin(`min_wrist_deg`) (default 5°): away from the wrist singularity;
//! - |sin q₃| ≥ sin(`min_elbow_deg`) (default 5°): the arm neither stretched nor folded;
//! - the wrist point at least `min_shoulder_mm` (default 50 mm) from the shoulder singularity;
//! - every joint within its range, and no joint (wrist 3 above all, over closed paths) winding
//!   through more turns over the piece than its range holds;
//! - the elbow and wrist 1 at least `arm_clearance_mm` (default 50 mm) on the working side of the
//!   robot's mounting plane (base z = 0: the ceiling of an overhead robot, the table of one
//!   standing on it) and above the build plate. Nothing else of the arm is checked for
//!   collisions: not its links against the piece, not the tool (that is the fabrication
//!   stages' job).
//!
//! When several branches pass, the one whose elbow stays highest above the plate (away from the
//! print) is taken, then the one farthest from the singularities.
//!
//! This module writes nothing and does not decide what a failure does to the export.

use std::f64::consts::TAU;

use glam::{DAffine3, DQuat, DVec3};

use super::kinematics::{self, Branch, Joints, RobotModel, Solution, Unreachable, JOINT_NAMES};

/// Thresholds of the checks and the branch choice.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct PreflightOptions {
    /// Largest turn of any joint between consecutive poses (default 60°).
    pub max_joint_step_deg: f64,
    /// Least angle of wrist 2 from the wrist singularity, q₅ = 0 or 180° (default 5°).
    pub min_wrist_deg: f64,
    /// Least angle of the elbow from straight or folded, q₃ = 0 or ±180° (default 5°).
    pub min_elbow_deg: f64,
    /// Least distance of the wrist point from the shoulder singularity (default 50 mm).
    pub min_shoulder_mm: f64,
    /// Least distance of the elbow and wrist 1 from the robot's mounting plane and from the
    /// build plate (default 50 mm).
    pub arm_clearance_mm: f64,
    /// The branch to use (e.g. `"shoulder+ elbow- wrist+"`); `None` (default) chooses.
    pub branch: Option<Branch>,
    /// Greatest distance (default 5 mm) and turn (default 5°) between points checked along a
    /// Cartesian move.
    pub sample_mm: f64,
    pub sample_deg: f64,
}

impl Default for PreflightOptions {
    fn default() -> Self {
        PreflightOptions {
            max_joint_step_deg: 60.0,
            min_wrist_deg: 5.0,
            min_elbow_deg: 5.0,
            min_shoulder_mm: 50.0,
            arm_clearance_mm: 50.0,
            branch: None,
            sample_mm: 5.0,
            sample_deg: 5.0,
        }
    }
}

/// What a pose of the program is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseKind {
    /// The `movej` target above a part's start (joint-space move).
    Approach,
    /// A part's start and every print move.
    Print,
    /// The `movel` up from a part's last pose.
    Retract,
}

/// One pose of a program, in execution order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProgramPose {
    /// The TCP in the robot's base frame (m).
    pub tcp: DAffine3,
    pub kind: PoseKind,
    /// The program part (0-based).
    pub part: usize,
    /// The print point the pose is at or lifted from (index in the piece's print order).
    pub point: usize,
    /// That point in the print frame (mm), for messages.
    pub position_mm: DVec3,
}

/// A check of the preflight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    Unreachable,
    JointFlip,
    WristSingularity,
    ElbowSingularity,
    ShoulderSingularity,
    JointLimit,
    Winding,
    ArmClearance,
}

/// A failed check over a run of consecutive checked poses of the program (one pose, or a
/// stretch of them where the same check fails throughout), described at its first.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Failure {
    pub check: Check,
    /// The print point (index in the piece's print order; the print points file's key).
    pub point: usize,
    /// Where it is on the build plate (print frame, mm).
    pub position_mm: [f64; 3],
    /// Which pose: `"print move"`, `"approach of part 2"`, `"on the move to point 12"`
    /// (between two poses), ….
    pub pose: String,
    /// What is wrong, in words.
    pub message: String,
    /// Checked poses in the run, and the print point of its last.
    pub count: usize,
    pub last_point: usize,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [x, y, z] = self.position_mm;
        write!(f, "point {} at ({x:.1}, {y:.1}, {z:.1}) mm ({})", self.point, self.pose)?;
        match self.count {
            0 | 1 => {}
            2 => write!(f, " and the checked pose after it, to point {}", self.last_point)?,
            n => write!(f, " and {} checked poses after it, to point {}", n - 1, self.last_point)?,
        }
        write!(f, ": {}", self.message)
    }
}

/// Most failure runs listed per piece (every failing pose is counted).
pub const LISTED_FAILURES: usize = 20;

/// The preflight of one piece's program (goes into `manifest.json` and `stats.json`). Per-joint
/// arrays are in joint order: base, shoulder, elbow, wrist 1, wrist 2, wrist 3.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Preflight {
    pub robot: RobotModel,
    /// No check failed: the program may run.
    pub passed: bool,
    /// Every pose (and every point checked between poses) solved on the branch.
    pub reachable: bool,
    /// Every joint within its range over the whole piece.
    pub within_limits: bool,
    /// The branch kept through all of the piece's parts (`"shoulder+ elbow- wrist+"`).
    pub branch: String,
    /// Poses of the program (all parts) and points checked in all (poses and between them).
    pub poses: usize,
    pub checked: usize,
    /// Per joint, the largest turn between consecutive poses, degrees.
    pub max_joint_step_deg: [f64; 6],
    /// The largest of them, the joint it is and the pose it ends at (print point, and which pose).
    pub max_step_deg: f64,
    pub max_step_joint: String,
    pub max_step_point: usize,
    pub max_step_pose: String,
    /// The smallest |sin q₅| (the wrist singularity margin; 1 is the farthest), and the same
    /// as the angle of wrist 2 from the singularity in degrees.
    pub min_abs_sin_q5: Option<f64>,
    pub min_wrist_deg: Option<f64>,
    /// The smallest angle of the elbow from straight or folded, degrees.
    pub min_elbow_deg: Option<f64>,
    /// The smallest distance of the wrist point from the shoulder singularity, mm.
    pub min_shoulder_mm: Option<f64>,
    /// The lowest height of the elbow above the build plate, and the least distance of the
    /// elbow or wrist 1 from the robot's mounting plane (on its working side), mm.
    pub min_elbow_above_plate_mm: Option<f64>,
    pub min_arm_from_mount_mm: Option<f64>,
    /// Per joint, the lowest and highest value over the piece, degrees (as written: unwrapped
    /// and centred).
    pub joint_range_deg: Option<[[f64; 2]; 6]>,
    /// The whole turn of wrist 3 over the piece (highest − lowest value), degrees.
    pub wrist3_turn_deg: f64,
    /// The joint values of the first pose (the first `movej`), degrees.
    pub start_joints_deg: Option<[f64; 6]>,
    /// Failed checks: how many checked poses fail one (each check counted), and the first
    /// [`LISTED_FAILURES`] runs of them in program order.
    pub failure_count: usize,
    /// The number of runs (of which `failures` lists the first).
    pub failure_runs: usize,
    pub failures: Vec<Failure>,
}

/// The preflight and the joint values of every pose (`None` where a pose has no solution).
#[derive(Clone, Debug, PartialEq)]
pub struct Solved {
    pub report: Preflight,
    pub joints: Vec<Option<Joints>>,
}

/// A point where the arm is checked: a pose or a point on the move into it.
struct Sample {
    flange: DAffine3,
    /// The pose it is, or the pose whose move it lies on.
    pose: usize,
    is_pose: bool,
}

/// The flange for a TCP pose: `L` back along the tool z axis.
fn flange_of(tcp: &DAffine3, tool_length_m: f64) -> DAffine3 {
    DAffine3::from_mat3_translation(tcp.matrix3, tcp.translation - tcp.matrix3.z_axis * tool_length_m)
}

fn samples(poses: &[ProgramPose], tool_length_m: f64, opts: &PreflightOptions) -> Vec<Sample> {
    let mut out = Vec::with_capacity(poses.len());
    for (i, p) in poses.iter().enumerate() {
        let flange = flange_of(&p.tcp, tool_length_m);
        if i > 0 && p.kind != PoseKind::Approach {
            let prev = &poses[i - 1].tcp;
            let (qa, qb) = (DQuat::from_mat3(&prev.matrix3), DQuat::from_mat3(&p.tcp.matrix3));
            let turn_deg = qa.angle_between(qb).to_degrees();
            let dist_mm = prev.translation.distance(p.tcp.translation) * 1e3;
            let steps = crate::tool::samples_along(dist_mm, turn_deg, opts.sample_mm, opts.sample_deg);
            for k in 1..steps {
                let t = k as f64 / steps as f64;
                let tcp = DAffine3::from_mat3_translation(
                    glam::DMat3::from_quat(qa.slerp(qb, t)),
                    prev.translation.lerp(p.tcp.translation, t),
                );
                out.push(Sample { flange: flange_of(&tcp, tool_length_m), pose: i, is_pose: false });
            }
        }
        out.push(Sample { flange, pose: i, is_pose: true });
    }
    out
}

/// One branch walked along the samples.
struct Walk {
    branch: Branch,
    /// Per sample, the unwrapped joints (before centring).
    joints: Vec<Option<Joints>>,
    failures: Vec<(Check, usize, String)>,
    max_step: [f64; 6],
    /// The sample index where the largest step ends.
    max_step_at: usize,
    min_margin: f64,
    min_wrist_sin: f64,
    min_elbow_sin: f64,
    min_shoulder_m: f64,
    min_elbow_above_plate_m: f64,
    min_arm_from_mount_m: f64,
}

impl Walk {
    fn largest_step(&self) -> f64 {
        self.max_step.iter().copied().fold(0.0, f64::max)
    }
}

/// Thresholds in the units the checks compare.
struct Limits {
    step: f64,
    wrist_sin: f64,
    elbow_sin: f64,
    shoulder_m: f64,
    clearance_m: f64,
}

fn describe_unreachable(u: Unreachable) -> String {
    format!("unreachable: {u}")
}

fn walk(model: RobotModel, plate: &DAffine3, samples: &[Sample], branch: Branch, limits: &Limits) -> Walk {
    let dh = model.dh();
    let range = model.joint_limits();
    let mut w = Walk {
        branch,
        joints: Vec::with_capacity(samples.len()),
        failures: Vec::new(),
        max_step: [0.0; 6],
        max_step_at: 0,
        min_margin: f64::INFINITY,
        min_wrist_sin: f64::INFINITY,
        min_elbow_sin: f64::INFINITY,
        min_shoulder_m: f64::INFINITY,
        min_elbow_above_plate_m: f64::INFINITY,
        min_arm_from_mount_m: f64::INFINITY,
    };
    // Heights above the plate: along the plate's z axis in the base frame.
    let up = plate.matrix3.z_axis;
    let above_plate = |p: DVec3| (p - plate.translation).dot(up);
    let mut prev: Option<Joints> = None;
    let mut last_pose: Option<Joints> = None;
    for (s_index, s) in samples.iter().enumerate() {
        let hint = prev.map_or(0.0, |q| q[5]);
        let solved: Result<Solution, Unreachable> = kinematics::solve(&dh, &s.flange, branch, hint);
        let sol = match solved {
            Ok(sol) => sol,
            Err(u) => {
                w.failures.push((Check::Unreachable, s_index, describe_unreachable(u)));
                w.joints.push(None);
                if s.is_pose {
                    last_pose = None;
                }
                continue;
            }
        };
        let mut q = sol.joints;
        if let Some(p) = prev {
            for j in 0..6 {
                if range.unwraps(j) {
                    q[j] += TAU * ((p[j] - q[j]) / TAU).round();
                }
            }
        }
        let m = sol.margins;
        w.min_wrist_sin = w.min_wrist_sin.min(m.wrist_sin);
        w.min_elbow_sin = w.min_elbow_sin.min(m.elbow_sin);
        w.min_shoulder_m = w.min_shoulder_m.min(m.shoulder_m);
        let margin =
            (m.wrist_sin / limits.wrist_sin).min(m.elbow_sin / limits.elbow_sin).min(m.shoulder_m / limits.shoulder_m);
        w.min_margin = w.min_margin.min(margin);
        if m.wrist_sin < limits.wrist_sin {
            w.failures.push((
                Check::WristSingularity,
                s_index,
                format!(
                    "wrist 2 is {:.1}° from the wrist singularity (it must stay {:.1}° away): the wrist would spin",
                    m.wrist_sin.asin().to_degrees(),
                    limits.wrist_sin.asin().to_degrees()
                ),
            ));
        }
        if m.elbow_sin < limits.elbow_sin {
            w.failures.push((
                Check::ElbowSingularity,
                s_index,
                format!(
                    "the elbow is {:.1}° from {} (it must stay {:.1}° away)",
                    m.elbow_sin.asin().to_degrees(),
                    if q[2].abs() < std::f64::consts::FRAC_PI_2 {
                        "straight, the arm at full stretch"
                    } else {
                        "folded"
                    },
                    limits.elbow_sin.asin().to_degrees()
                ),
            ));
        }
        if m.shoulder_m < limits.shoulder_m {
            w.failures.push((
                Check::ShoulderSingularity,
                s_index,
                format!(
                    "the wrist passes {:.0} mm from the shoulder singularity, above or below the base (it must stay {:.0} mm away)",
                    m.shoulder_m * 1e3,
                    limits.shoulder_m * 1e3
                ),
            ));
        }
        let [elbow, wrist1] = kinematics::elbow_and_wrist1(&dh, &q);
        w.min_elbow_above_plate_m = w.min_elbow_above_plate_m.min(above_plate(elbow));
        w.min_arm_from_mount_m = w.min_arm_from_mount_m.min(elbow.z.min(wrist1.z));
        let nearest = [
            ("elbow", "the robot's mounting plane (it would swing into the mount)", elbow.z),
            ("wrist 1", "the robot's mounting plane (it would swing into the mount)", wrist1.z),
            ("elbow", "the build plate", above_plate(elbow)),
            ("wrist 1", "the build plate", above_plate(wrist1)),
        ]
        .into_iter()
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .expect("four distances");
        if nearest.2 < limits.clearance_m {
            w.failures.push((
                Check::ArmClearance,
                s_index,
                format!(
                    "the {} is {:.0} mm from {} (it must stay {:.0} mm clear)",
                    nearest.0,
                    nearest.2 * 1e3,
                    nearest.1,
                    limits.clearance_m * 1e3
                ),
            ));
        }
        if s.is_pose {
            if let Some(lp) = last_pose {
                let mut worst: Option<(usize, f64)> = None;
                for j in 0..6 {
                    let step = (q[j] - lp[j]).abs();
                    if step > w.largest_step() {
                        w.max_step_at = s_index;
                    }
                    w.max_step[j] = w.max_step[j].max(step);
                    if step > limits.step && worst.is_none_or(|(_, s)| step > s) {
                        worst = Some((j, step));
                    }
                }
                if let Some((j, step)) = worst {
                    w.failures.push((
                        Check::JointFlip,
                        s_index,
                        format!(
                            "joint {} ({}) turns {:.0}° from the previous pose (at most {:.0}°): the arm would flip",
                            j + 1,
                            JOINT_NAMES[j],
                            step.to_degrees(),
                            limits.step.to_degrees()
                        ),
                    ));
                }
            }
            last_pose = Some(q);
        }
        prev = Some(q);
        w.joints.push(Some(q));
    }
    w
}

/// Shifts each unwrapped joint's trajectory by the multiple of 2π that centres it in its range
/// and adds the limit and winding failures.
fn centre_and_check_limits(model: RobotModel, w: &mut Walk) {
    let range = model.joint_limits();
    for j in 0..6 {
        let values = w.joints.iter().filter_map(|q| q.map(|q| q[j]));
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if !lo.is_finite() {
            return;
        }
        let (lower, upper) = (range.lower[j], range.upper[j]);
        if range.unwraps(j) {
            let centre = 0.5 * (lower + upper) - 0.5 * (lo + hi);
            let shift = TAU * (centre / TAU).round();
            for q in w.joints.iter_mut().flatten() {
                q[j] += shift;
            }
            if hi - lo > upper - lower + 1e-9 {
                // Where the turn so far first exceeds the range.
                let (mut run_lo, mut run_hi) = (f64::INFINITY, f64::NEG_INFINITY);
                let first = w.joints.iter().position(|q| {
                    q.is_some_and(|q| {
                        run_lo = run_lo.min(q[j]);
                        run_hi = run_hi.max(q[j]);
                        run_hi - run_lo > upper - lower + 1e-9
                    })
                });
                w.failures.push((
                    Check::Winding,
                    first.unwrap_or(0),
                    format!(
                        "joint {} ({}) winds through {:.0}° over the piece, more than its range of {:.0}°",
                        j + 1,
                        JOINT_NAMES[j],
                        (hi - lo).to_degrees(),
                        (upper - lower).to_degrees()
                    ),
                ));
                continue;
            }
        }
        let out = w.joints.iter().position(|q| q.is_some_and(|q| q[j] < lower - 1e-9 || q[j] > upper + 1e-9));
        if let Some(i) = out {
            let v = w.joints[i].expect("found above")[j];
            w.failures.push((
                Check::JointLimit,
                i,
                format!(
                    "joint {} ({}) would be at {:.0}°, outside its range of {:.0}° to {:.0}° (the piece turns it through {:.0}°)",
                    j + 1,
                    JOINT_NAMES[j],
                    v.to_degrees(),
                    lower.to_degrees(),
                    upper.to_degrees(),
                    (hi - lo).to_degrees()
                ),
            ));
        }
    }
}

fn pose_name(poses: &[ProgramPose], s: &Sample) -> String {
    let p = &poses[s.pose];
    let part =
        if poses.last().is_some_and(|l| l.part > 0) { format!(" of part {}", p.part + 1) } else { String::new() };
    match (s.is_pose, p.kind) {
        (true, PoseKind::Approach) => format!("approach{part}"),
        (true, PoseKind::Retract) => format!("retract{part}"),
        (true, PoseKind::Print) => format!("print move{part}"),
        (false, PoseKind::Retract) => format!("on the retract{part}"),
        (false, _) => format!("on the move to point {}{part}", p.point),
    }
}

/// The preflight of a program (module docs). `plate` is the build plate's frame in the base
/// frame (its z axis up, away from the plate), `poses` is not empty.
pub fn preflight(
    model: RobotModel,
    tool_length_m: f64,
    plate: &DAffine3,
    poses: &[ProgramPose],
    opts: &PreflightOptions,
) -> Solved {
    let samples = samples(poses, tool_length_m, opts);
    let limits = Limits {
        step: opts.max_joint_step_deg.to_radians(),
        wrist_sin: opts.min_wrist_deg.to_radians().sin(),
        elbow_sin: opts.min_elbow_deg.to_radians().sin(),
        shoulder_m: opts.min_shoulder_mm / 1e3,
        clearance_m: opts.arm_clearance_mm / 1e3,
    };
    let candidates: Vec<Branch> = match opts.branch {
        Some(b) => vec![b],
        None => Branch::all().to_vec(),
    };
    let walks = {
        use rayon::prelude::*;
        candidates
            .par_iter()
            .map(|&b| {
                let mut w = walk(model, plate, &samples, b, &limits);
                centre_and_check_limits(model, &mut w);
                w
            })
            .collect::<Vec<_>>()
    };
    let best = walks
        .into_iter()
        .min_by(|a, b| {
            a.failures
                .len()
                .cmp(&b.failures.len())
                .then(b.min_elbow_above_plate_m.total_cmp(&a.min_elbow_above_plate_m))
                .then(b.min_margin.total_cmp(&a.min_margin))
                .then(a.largest_step().total_cmp(&b.largest_step()))
        })
        .expect("at least one branch");
    report(model, poses, &samples, best)
}

fn report(model: RobotModel, poses: &[ProgramPose], samples: &[Sample], mut w: Walk) -> Solved {
    // Runs: per check, failures at consecutive samples.
    w.failures.sort_by_key(|f| (f.0, f.1));
    let mut runs: Vec<(Check, usize, usize, &String)> = Vec::new();
    for (check, s_index, message) in &w.failures {
        match runs.last_mut() {
            Some(run) if run.0 == *check && run.2 + 1 == *s_index => run.2 = *s_index,
            _ => runs.push((*check, *s_index, *s_index, message)),
        }
    }
    runs.sort_by_key(|r| (r.1, r.0));
    let failures: Vec<Failure> = runs
        .iter()
        .take(LISTED_FAILURES)
        .map(|&(check, first, last, message)| {
            let s = &samples[first];
            let p = &poses[s.pose];
            Failure {
                check,
                point: p.point,
                position_mm: p.position_mm.to_array(),
                pose: pose_name(poses, s),
                message: message.clone(),
                count: last - first + 1,
                last_point: poses[samples[last].pose].point,
            }
        })
        .collect();
    let joints: Vec<Option<Joints>> =
        samples.iter().zip(&w.joints).filter(|(s, _)| s.is_pose).map(|(_, q)| *q).collect();
    let solved: Vec<Joints> = w.joints.iter().flatten().copied().collect();
    let joint_range_deg = (!solved.is_empty()).then(|| {
        std::array::from_fn(|j| {
            let lo = solved.iter().map(|q| q[j]).fold(f64::INFINITY, f64::min);
            let hi = solved.iter().map(|q| q[j]).fold(f64::NEG_INFINITY, f64::max);
            [lo.to_degrees(), hi.to_degrees()]
        })
    });
    let (max_j, max_step) =
        w.max_step.iter().copied().enumerate().fold((0, 0.0), |best, (j, s)| if s > best.1 { (j, s) } else { best });
    let finite = |x: f64| x.is_finite().then_some(x);
    let any = |c: Check| w.failures.iter().any(|f| f.0 == c);
    let report = Preflight {
        robot: model,
        passed: w.failures.is_empty(),
        reachable: !any(Check::Unreachable),
        within_limits: !any(Check::JointLimit) && !any(Check::Winding),
        branch: w.branch.name(),
        poses: poses.len(),
        checked: samples.len(),
        max_joint_step_deg: w.max_step.map(f64::to_degrees),
        max_step_deg: max_step.to_degrees(),
        max_step_joint: JOINT_NAMES[max_j].to_string(),
        max_step_point: poses[samples[w.max_step_at].pose].point,
        max_step_pose: pose_name(poses, &samples[w.max_step_at]),
        min_abs_sin_q5: finite(w.min_wrist_sin),
        min_wrist_deg: finite(w.min_wrist_sin).map(|s| s.asin().to_degrees()),
        min_elbow_deg: finite(w.min_elbow_sin).map(|s| s.asin().to_degrees()),
        min_shoulder_mm: finite(w.min_shoulder_m).map(|m| m * 1e3),
        min_elbow_above_plate_mm: finite(w.min_elbow_above_plate_m).map(|m| m * 1e3),
        min_arm_from_mount_mm: finite(w.min_arm_from_mount_m).map(|m| m * 1e3),
        joint_range_deg,
        wrist3_turn_deg: joint_range_deg.map_or(0.0, |r: [[f64; 2]; 6]| r[5][1] - r[5][0]),
        start_joints_deg: joints.first().copied().flatten().map(|q| q.map(f64::to_degrees)),
        failure_count: w.failures.len(),
        failure_runs: runs.len(),
        failures,
    };
    Solved { report, joints }
}
