//! Kinematics of the Universal Robots arms the export targets (UR10, UR10e): their DH
//! parameters and joint ranges, forward kinematics, and the closed-form inverse kinematics
//! with all (up to eight) solutions.
//!
//! **Frames.** UR's published standard Denavit–Hartenberg parameters: link `i` is
//! `Rz(qᵢ)·Tz(dᵢ)·Tx(aᵢ)·Rx(αᵢ)` with `α = (π/2, 0, 0, π/2, −π/2, 0)`, `a = (0, a₂, a₃, 0, 0,
//! 0)`, `d = (d₁, 0, 0, d₄, d₅, d₆)`, in metres. Frame 0 is the controller's Base frame (the
//! frame of `p[…]` poses; ROS's `base_link` is this frame turned by π about z) and frame 6 the
//! tool flange (the TCP with `set_tcp(p[0,0,0,0,0,0])`). Joint values are radians.
//!
//! **Inverse.** With the flange at `p` with axes `x₆ y₆ z₆`, the wrist point `p₅ = p − d₆·z₆`
//! lies on the plane of the shoulder-pan angle q₁ at distance d₄ from the base axis, which
//! gives two q₁ (shoulder); `cos q₅ = z₆·n` with `n = (sin q₁, −cos q₁, 0)` the common axis
//! of joints 2–4 gives two q₅ (wrist); q₆ follows from `n` seen in the flange frame; the
//! planar arm of joints 2–4 then reaches the origin of frame 4 with two elbows (q₃ = ±acos).
//! A [`Branch`] names one of the eight sign choices, each a physical configuration:
//! - shoulder `+`: the wrist point lies ahead of the shoulder along `x₁ = (cos q₁, sin q₁, 0)`;
//!   `−`: behind it;
//! - elbow: the sign of q₃;
//! - wrist: the sign of sin q₅.
//!
//! **Singularities.** Each solution carries its distance to the arm's three singularities
//! ([`Margins`]): the wrist (q₅ = 0 or π: joints 4 and 6 aligned; q₄ and q₆ are then only
//! defined by their sum, and q₆ keeps the value the caller hints), the elbow (q₃ = 0 or π: the
//! arm stretched or folded) and the shoulder (the wrist point on the base axis's plane through
//! the shoulder axis: the two shoulder branches meet).
//!
//! This module knows nothing of programs, pieces or files.

use std::f64::consts::{PI, TAU};

use glam::{DAffine3, DMat3, DVec3};

/// Six joint values, radians: base (shoulder pan), shoulder (lift), elbow, wrist 1, wrist 2,
/// wrist 3.
pub type Joints = [f64; 6];

/// The joints' names, as UR's manuals give them.
pub const JOINT_NAMES: [&str; 6] = ["base", "shoulder", "elbow", "wrist 1", "wrist 2", "wrist 3"];

/// A robot model whose kinematics the export knows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum RobotModel {
    /// UR10 (CB-series), 1.3 m reach.
    #[default]
    UR10,
    /// UR10e (e-Series), 1.3 m reach.
    UR10e,
}

/// UR's standard DH parameters (module docs), metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dh {
    pub d1: f64,
    pub a2: f64,
    pub a3: f64,
    pub d4: f64,
    pub d5: f64,
    pub d6: f64,
}

/// The range of each joint, radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    pub lower: Joints,
    pub upper: Joints,
}

impl JointLimits {
    /// Whether joint `j` may take a value and the same value ± 2π: then its value is chosen
    /// continuous from pose to pose rather than in (−π, π].
    pub fn unwraps(&self, j: usize) -> bool {
        self.upper[j] - self.lower[j] > TAU
    }
}

impl RobotModel {
    pub const ALL: [RobotModel; 2] = [RobotModel::UR10, RobotModel::UR10e];

    /// The name in graphs, manifests and program headers.
    pub fn name(self) -> &'static str {
        match self {
            RobotModel::UR10 => "UR10",
            RobotModel::UR10e => "UR10e",
        }
    }

    pub fn from_name(name: &str) -> Option<RobotModel> {
        RobotModel::ALL.into_iter().find(|m| m.name() == name)
    }

    /// UR's published DH parameters of the model.
    pub fn dh(self) -> Dh {
        match self {
            RobotModel::UR10 => Dh { d1: 0.1273, a2: -0.612, a3: -0.5723, d4: 0.163941, d5: 0.1157, d6: 0.0922 },
            RobotModel::UR10e => Dh { d1: 0.1807, a2: -0.6127, a3: -0.57155, d4: 0.17415, d5: 0.11985, d6: 0.11655 },
        }
    }

    /// The joint ranges. Both models' joints turn ±360° (the user manuals), except that the
    /// elbow cannot pass ±180°: the upper arm is in the way (UR's own ROS descriptions limit it
    /// there for the same reason).
    pub fn joint_limits(self) -> JointLimits {
        let full = TAU;
        JointLimits { lower: [-full, -full, -PI, -full, -full, -full], upper: [full, full, PI, full, full, full] }
    }
}

/// The sign of one choice of a [`Branch`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum Sign {
    #[serde(rename = "+")]
    Plus,
    #[serde(rename = "-")]
    Minus,
}

impl Sign {
    fn value(self) -> f64 {
        match self {
            Sign::Plus => 1.0,
            Sign::Minus => -1.0,
        }
    }

    fn symbol(self) -> char {
        match self {
            Sign::Plus => '+',
            Sign::Minus => '-',
        }
    }

    fn of(x: f64) -> Sign {
        if x >= 0.0 {
            Sign::Plus
        } else {
            Sign::Minus
        }
    }
}

/// One of the eight configurations of the arm (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct Branch {
    pub shoulder: Sign,
    pub elbow: Sign,
    pub wrist: Sign,
}

impl Branch {
    /// All eight, in a fixed order.
    pub fn all() -> [Branch; 8] {
        let s = [Sign::Plus, Sign::Minus];
        std::array::from_fn(|i| Branch { shoulder: s[i >> 2], elbow: s[(i >> 1) & 1], wrist: s[i & 1] })
    }

    /// The branch a joint configuration is on (the signs of the module docs), for checks.
    pub fn of(dh: &Dh, q: &Joints) -> Branch {
        let flange = forward(dh, q);
        let wrist_point = flange.translation - flange.matrix3.z_axis * dh.d6;
        let x1 = DVec3::new(q[0].cos(), q[0].sin(), 0.0);
        Branch { shoulder: Sign::of(wrist_point.dot(x1)), elbow: Sign::of(q[2]), wrist: Sign::of(q[4].sin()) }
    }

    /// `"shoulder+ elbow- wrist+"`.
    pub fn name(&self) -> String {
        format!("shoulder{} elbow{} wrist{}", self.shoulder.symbol(), self.elbow.symbol(), self.wrist.symbol())
    }

    /// Parses [`Branch::name`].
    pub fn from_name(name: &str) -> Option<Branch> {
        Branch::all().into_iter().find(|b| b.name() == name.trim())
    }
}

/// How far a solution is from each singularity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins {
    /// |sin q₅|: 0 at the wrist singularity.
    pub wrist_sin: f64,
    /// |sin q₃|: 0 with the arm stretched or folded.
    pub elbow_sin: f64,
    /// The distance of the wrist point from the plane through the base axis perpendicular to
    /// the shoulder axis (`|p₅·x₁|`), m: 0 where the two shoulder branches meet.
    pub shoulder_m: f64,
}

/// A solution of the inverse kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    pub branch: Branch,
    /// Each joint in (−π, π].
    pub joints: Joints,
    pub margins: Margins,
}

/// Why a pose has no solution on a branch.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum Unreachable {
    /// The wrist point is closer to the base axis than d₄: no shoulder angle puts it on the arm's
    /// plane (true for every branch).
    #[error(
        "the wrist would be {distance_mm:.1} mm from the base axis, closer than the arm's offset of {offset_mm:.1} mm"
    )]
    InsideShoulder { distance_mm: f64, offset_mm: f64 },
    /// The arm of joints 2–4 cannot span the distance from the shoulder to the wrist.
    #[error(
        "wrist 1 would be {distance_mm:.1} mm from the shoulder, outside the arm's span of {min_mm:.1}–{max_mm:.1} mm"
    )]
    OutOfSpan { distance_mm: f64, min_mm: f64, max_mm: f64 },
}

/// Relative slack allowed on `asin`/`acos` arguments just outside ±1 from rounding.
const ROUNDING: f64 = 1e-12;

/// |sin q₅| below which q₆ is not determined by the pose and the hint is kept.
const WRIST_DEGENERATE: f64 = 1e-9;

/// The angle in (−π, π].
pub fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > PI {
        w - TAU
    } else {
        w
    }
}

/// One link's transform `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
fn link(theta: f64, d: f64, a: f64, alpha: f64) -> DAffine3 {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    DAffine3::from_mat3_translation(
        DMat3::from_cols(DVec3::new(ct, st, 0.0), DVec3::new(-st * ca, ct * ca, sa), DVec3::new(st * sa, -ct * sa, ca)),
        DVec3::new(a * ct, a * st, d),
    )
}

/// The tool flange in the base frame for joint values `q`: the product of the six links.
pub fn forward(dh: &Dh, q: &Joints) -> DAffine3 {
    let h = PI / 2.0;
    link(q[0], dh.d1, 0.0, h)
        * link(q[1], 0.0, dh.a2, 0.0)
        * link(q[2], 0.0, dh.a3, 0.0)
        * link(q[3], dh.d4, 0.0, h)
        * link(q[4], dh.d5, 0.0, -h)
        * link(q[5], dh.d6, 0.0, 0.0)
}

/// `asin`/`acos` argument: within ±1, or just outside by rounding.
fn unit(x: f64) -> Option<f64> {
    if x.abs() <= 1.0 {
        Some(x)
    } else if x.abs() <= 1.0 + ROUNDING {
        Some(x.signum())
    } else {
        None
    }
}

/// The solution on `branch` for the flange pose `flange` (base frame, m; its rotation must be
/// orthonormal). `q6_hint` is the wrist-3 value taken where the pose does not determine it
/// (at the wrist singularity).
pub fn solve(dh: &Dh, flange: &DAffine3, branch: Branch, q6_hint: f64) -> Result<Solution, Unreachable> {
    let (x6, y6, z6) = (flange.matrix3.x_axis, flange.matrix3.y_axis, flange.matrix3.z_axis);
    let wrist_point = flange.translation - z6 * dh.d6;
    let radius = wrist_point.x.hypot(wrist_point.y);
    let inside = || Unreachable::InsideShoulder { distance_mm: radius * 1e3, offset_mm: dh.d4.abs() * 1e3 };
    if radius == 0.0 {
        return Err(inside());
    }
    let offset = unit(dh.d4 / radius).ok_or_else(inside)?.asin();
    let azimuth = wrist_point.y.atan2(wrist_point.x);
    let q1 = match branch.shoulder {
        Sign::Plus => azimuth + offset,
        Sign::Minus => azimuth + PI - offset,
    };
    let (s1, c1) = q1.sin_cos();
    let x1 = DVec3::new(c1, s1, 0.0);
    let n = DVec3::new(s1, -c1, 0.0);

    let w = branch.wrist.value();
    // |sin q5| from the cross product keeps its precision near the singularity, where acos
    // of the dot product would not.
    let q5 = w * z6.cross(n).length().atan2(z6.dot(n));
    let (s5, c5) = q5.sin_cos();
    let q6 = if s5.abs() < WRIST_DEGENERATE { q6_hint } else { (-w * n.dot(y6)).atan2(w * n.dot(x6)) };
    let (s6, c6) = q6.sin_cos();

    // Frame 4: its x axis and origin from the flange's axes and q5, q6.
    let x4 = (x6 * c6 - y6 * s6) * c5 - z6 * s5;
    let origin4 = wrist_point + (x6 * s6 + y6 * c6) * dh.d5;
    // The planar arm of joints 2–4 in frame 1 (x₁, ẑ), from the shoulder at height d₁.
    let rel = origin4 - DVec3::new(0.0, 0.0, dh.d1);
    let (u, v) = (rel.dot(x1), rel.z);
    let c3 = (u * u + v * v - dh.a2 * dh.a2 - dh.a3 * dh.a3) / (2.0 * dh.a2 * dh.a3);
    let c3 = unit(c3).ok_or(Unreachable::OutOfSpan {
        distance_mm: u.hypot(v) * 1e3,
        min_mm: (dh.a2.abs() - dh.a3.abs()).abs() * 1e3,
        max_mm: (dh.a2.abs() + dh.a3.abs()) * 1e3,
    })?;
    let q3 = branch.elbow.value() * c3.acos();
    let s3 = q3.sin();
    let q2 = v.atan2(u) - (dh.a3 * s3).atan2(dh.a2 + dh.a3 * c3);
    let q234 = x4.z.atan2(x4.dot(x1));
    let q4 = q234 - q2 - q3;

    let joints = [wrap(q1), wrap(q2), q3, wrap(q4), q5, wrap(q6)];
    let margins = Margins { wrist_sin: s5.abs(), elbow_sin: s3.abs(), shoulder_m: wrist_point.dot(x1).abs() };
    Ok(Solution { branch, joints, margins })
}

/// The elbow (joint 3) and wrist 1 (joint 4) in the base frame, for clearance checks: the
/// origins of DH frames 2 and 3 (on the axes of joints 3 and 4, in the arm's plane).
pub fn elbow_and_wrist1(dh: &Dh, q: &Joints) -> [DVec3; 2] {
    let x1 = DVec3::new(q[0].cos(), q[0].sin(), 0.0);
    let shoulder = DVec3::new(0.0, 0.0, dh.d1);
    let elbow = shoulder + (x1 * q[1].cos() + DVec3::Z * q[1].sin()) * dh.a2;
    let q23 = q[1] + q[2];
    let wrist1 = elbow + (x1 * q23.cos() + DVec3::Z * q23.sin()) * dh.a3;
    [elbow, wrist1]
}

/// Every solution for the flange pose (up to eight, in [`Branch::all`] order).
pub fn inverse(dh: &Dh, flange: &DAffine3, q6_hint: f64) -> Vec<Solution> {
    Branch::all().into_iter().filter_map(|b| solve(dh, flange, b, q6_hint).ok()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &DAffine3, b: &DAffine3) -> f64 {
        let m = a.matrix3 - b.matrix3;
        (a.translation - b.translation).length().max(m.x_axis.length()).max(m.y_axis.length()).max(m.z_axis.length())
    }

    #[test]
    fn zero_joints_stretch_the_arm_along_minus_x_as_ur_documents() {
        // All joints at 0: the arm lies along −x, the flange d4 + d6 to the side (−y) and d1 − d5 up.
        for model in RobotModel::ALL {
            let dh = model.dh();
            let f = forward(&dh, &[0.0; 6]);
            let want = DVec3::new(dh.a2 + dh.a3, -(dh.d4 + dh.d6), dh.d1 - dh.d5);
            assert!((f.translation - want).length() < 1e-12, "{model:?}: {}", f.translation);
            assert!((f.matrix3.z_axis - DVec3::NEG_Y).length() < 1e-12);
        }
    }

    #[test]
    fn every_solution_of_a_reachable_pose_reproduces_it_and_one_is_the_configuration_it_came_from() {
        let dh = RobotModel::UR10.dh();
        let q: Joints = [0.3, -1.2, 1.4, -1.9, 1.1, 0.4];
        let pose = forward(&dh, &q);
        let sols = inverse(&dh, &pose, 0.0);
        assert_eq!(sols.len(), 8);
        for s in &sols {
            assert!(close(&forward(&dh, &s.joints), &pose) < 1e-10, "{:?}", s.branch);
            assert_eq!(Branch::of(&dh, &s.joints), s.branch);
        }
        let same = sols.iter().find(|s| s.joints.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9));
        assert_eq!(same.map(|s| s.branch), Some(Branch::of(&dh, &q)));
    }

    #[test]
    fn at_the_wrist_singularity_wrist_3_keeps_the_hint() {
        let dh = RobotModel::UR10.dh();
        let q: Joints = [0.3, -1.2, 1.4, -1.9, 0.0, 0.4];
        let pose = forward(&dh, &q);
        // On the shoulder and elbow branch of q (on the other shoulder branch the pose is not singular).
        let s = solve(&dh, &pose, Branch::of(&dh, &q), 1.25);
        let s = s.expect("a singular pose is still reachable");
        assert_eq!(s.joints[5], 1.25);
        assert!(s.margins.wrist_sin < 1e-6);
        assert!(close(&forward(&dh, &s.joints), &pose) < 1e-9);
    }

    #[test]
    fn poses_beyond_the_arm_or_at_the_base_axis_are_unreachable_on_every_branch() {
        let dh = RobotModel::UR10.dh();
        let far = DAffine3::from_translation(DVec3::new(1.5, 0.0, 0.3));
        let axis = DAffine3::from_translation(DVec3::new(0.0, 0.0, 0.5));
        for b in Branch::all() {
            assert!(matches!(solve(&dh, &far, b, 0.0), Err(Unreachable::OutOfSpan { .. })));
            assert!(matches!(solve(&dh, &axis, b, 0.0), Err(Unreachable::InsideShoulder { .. })));
        }
    }

    #[test]
    fn the_elbow_and_wrist_1_are_the_origins_of_frames_2_and_3() {
        let dh = RobotModel::UR10e.dh();
        let q: Joints = [0.3, -1.2, 1.4, -1.9, 1.1, 0.4];
        let h = PI / 2.0;
        let f2 = link(q[0], dh.d1, 0.0, h) * link(q[1], 0.0, dh.a2, 0.0);
        let f3 = f2 * link(q[2], 0.0, dh.a3, 0.0);
        let [e, w] = elbow_and_wrist1(&dh, &q);
        assert!((e - f2.translation).length() < 1e-12 && (w - f3.translation).length() < 1e-12);
    }

    #[test]
    fn branch_names_round_trip() {
        for b in Branch::all() {
            assert_eq!(Branch::from_name(&b.name()), Some(b));
        }
        assert_eq!(Branch::from_name("shoulder+ elbow- wrist+").map(|b| b.elbow), Some(Sign::Minus));
        assert_eq!(Branch::from_name("elbow up"), None);
    }
}
