//! The robot preflight on programs made for it: joint trajectories of a UR10 turned into TCP
//! poses with forward kinematics written apart (`export_util::ur_flange`), and Cartesian paths.
//! A smooth program passes and starts where it was built from; a pass through the wrist
//! singularity, a branch flip, a path out of the arm's reach (also between two reachable
//! poses), a joint beyond its range and wrist 3 or the base winding over closed paths each fail,
//! naming the point, where it is and why.

mod export_util;

use std::f64::consts::TAU;

use export_util::ur_flange;
use glam::{DAffine3, DMat3, DVec3};
use shellflow_nodes::export::kinematics::{forward, Branch, Joints, RobotModel};
use shellflow_nodes::export::preflight::{preflight, Check, PoseKind, PreflightOptions, ProgramPose, Solved};

const TOOL_M: f64 = 0.15;

/// The TCP pose with the tool `TOOL_M` along the flange's z axis.
fn tcp_of(q: &Joints) -> DAffine3 {
    let (r, p) = ur_flange("UR10", q);
    DAffine3::from_mat3_translation(r, p + r.z_axis * TOOL_M)
}

/// A program of print moves through the given TCP poses (point `i` is pose `i`).
fn program(tcps: &[DAffine3]) -> Vec<ProgramPose> {
    tcps.iter()
        .enumerate()
        .map(|(i, &tcp)| ProgramPose {
            tcp,
            kind: PoseKind::Print,
            part: 0,
            point: i,
            position_mm: tcp.translation * 1e3,
        })
        .collect()
}

/// The default cell's build plate in the base frame (the base 0.9 m above it, upside down).
fn plate() -> DAffine3 {
    shellflow_nodes::export::RobotOptions::default().plate_in_base()
}

fn run(tcps: &[DAffine3], opts: &PreflightOptions) -> Solved {
    preflight(RobotModel::UR10, TOOL_M, &plate(), &program(tcps), opts)
}

/// Joint values along a straight line from `a` to `b` in `n` steps.
fn joint_line(a: Joints, b: Joints, n: usize) -> Vec<Joints> {
    (0..=n).map(|k| std::array::from_fn(|j| a[j] + (b[j] - a[j]) * k as f64 / n as f64)).collect()
}

/// A configuration of the default overhead cell: the tool pointing at the plate.
const HOME: Joints = [0.3, -1.0, 1.3, -1.9, -1.5, 0.4];

fn checks(s: &Solved) -> Vec<Check> {
    s.report.failures.iter().map(|f| f.check).collect()
}

#[test]
fn a_smooth_program_passes_on_one_branch_and_starts_at_the_joint_values_it_was_made_from() {
    let qs = joint_line(HOME, [0.6, -1.2, 1.5, -1.6, -1.3, 0.9], 200);
    let tcps: Vec<_> = qs.iter().map(tcp_of).collect();
    let branch = Branch::of(&RobotModel::UR10.dh(), &HOME);
    let s = run(&tcps, &PreflightOptions { branch: Some(branch), ..Default::default() });
    let r = &s.report;
    assert!(r.passed && r.reachable && r.within_limits, "{r:#?}");
    assert_eq!(r.branch, branch.name());
    assert_eq!(r.poses, 201);
    for (q, want) in s.joints.iter().zip(&qs) {
        let q = q.expect("every pose solved");
        assert!(q.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9), "{q:?} ≠ {want:?}");
    }
    // The largest step is the line's own: 0.5 rad over 200 steps on wrist 3.
    assert!((r.max_step_deg - (0.5f64 / 200.0).to_degrees()).abs() < 1e-6, "{}", r.max_step_deg);
    assert_eq!(r.max_step_joint, "wrist 3");
    let start = r.start_joints_deg.unwrap();
    assert!(start.iter().zip(&HOME).all(|(a, b)| (a - b.to_degrees()).abs() < 1e-6));
    // Choosing the branch itself, the preflight passes too, and its start reaches the first pose.
    let auto = run(&tcps, &PreflightOptions::default());
    assert!(auto.report.passed);
    let q0 = auto.joints[0].unwrap();
    let reached = forward(&RobotModel::UR10.dh(), &q0);
    assert!((reached.translation + reached.matrix3.z_axis * TOOL_M - tcps[0].translation).length() < 1e-9);
}

#[test]
fn a_pass_through_the_wrist_singularity_fails_where_it_happens() {
    // Wrist 2 from +20° to −20°: on the branch the program starts on, it crosses q5 = 0.
    let mut a = HOME;
    a[4] = 0.35;
    let mut b = a;
    b[4] = -0.35;
    let tcps: Vec<_> = joint_line(a, b, 140).iter().map(tcp_of).collect();
    let branch = Branch::of(&RobotModel::UR10.dh(), &a);
    let s = run(&tcps, &PreflightOptions { branch: Some(branch), ..Default::default() });
    let r = &s.report;
    assert!(!r.passed && r.reachable);
    let wrist: Vec<_> = r.failures.iter().filter(|f| f.check == Check::WristSingularity).collect();
    assert_eq!(wrist.len(), 1, "one run of poses near the singularity: {:#?}", r.failures);
    // |q5| < 5° = 0.0873 rad: poses 53 to 87 of 140 (0.35 rad → −0.35 rad, 0.005 rad a step).
    assert_eq!((wrist[0].point, wrist[0].last_point), (53, 87), "{:?}", wrist[0]);
    assert!(wrist[0].message.contains("from the wrist singularity"), "{}", wrist[0].message);
    assert!(r.min_wrist_deg.unwrap() < 0.5);
    // Through the crossing, wrists 1 and 3 swing by half a turn: a flip.
    let flip = r.failures.iter().find(|f| f.check == Check::JointFlip).expect("a flip");
    assert!((69..=71).contains(&flip.point), "{flip:?}");
    assert!(r.max_step_deg > 170.0, "{}", r.max_step_deg);
    eprintln!("{}\n{}", wrist[0], flip);
}

#[test]
fn a_joint_step_above_60_degrees_between_consecutive_poses_is_a_flip() {
    // Two poses 70° apart on the base joint, the move between them checked in Cartesian space.
    let mut far = HOME;
    far[0] += 70f64.to_radians();
    let tcps = [tcp_of(&HOME), tcp_of(&far)];
    let s = run(&tcps, &PreflightOptions::default());
    assert!(s.report.failures.iter().any(|f| f.check == Check::JointFlip && f.point == 1), "{:#?}", s.report);
    // The same within a 75° bound passes.
    let lenient = run(&tcps, &PreflightOptions { max_joint_step_deg: 75.0, ..Default::default() });
    assert!(!checks(&lenient).contains(&Check::JointFlip), "{:#?}", lenient.report.failures);
}

#[test]
fn an_unreachable_pose_fails_and_so_does_one_on_the_move_between_two_reachable_poses() {
    let home = tcp_of(&HOME);
    let away = DAffine3::from_mat3_translation(home.matrix3, DVec3::new(1.6, 0.0, 0.3));
    let s = run(&[home, away], &PreflightOptions::default());
    // A run of unreachable points from part of the way along the move to the pose itself.
    let f = s.report.failures.iter().find(|f| f.check == Check::Unreachable).expect("unreachable");
    assert_eq!((f.check, f.point, f.last_point), (Check::Unreachable, 1, 1), "{f:?}");
    assert!(f.pose.starts_with("on the move to point 1") && f.count > 1, "{f:?}");
    assert!(f.message.starts_with("unreachable: wrist 1 would be"), "{}", f.message);
    assert!(!s.report.reachable && s.joints[1].is_none() && s.joints[0].is_some());

    // Tool pointing along base z (down at the plate of an overhead robot), moving in a straight
    // line across the base axis: both ends reachable, the middle of the move not.
    let down = DMat3::IDENTITY;
    let a = DAffine3::from_mat3_translation(down, DVec3::new(0.5, 0.1, 0.6));
    let b = DAffine3::from_mat3_translation(down, DVec3::new(-0.5, 0.1, 0.6));
    let ends = run(&[a], &PreflightOptions::default());
    assert!(ends.report.passed, "{:#?}", ends.report.failures);
    let s = run(&[a, b], &PreflightOptions::default());
    let on_move: Vec<_> = s.report.failures.iter().filter(|f| f.pose.starts_with("on the move to point 1")).collect();
    assert!(!on_move.is_empty(), "{:#?}", s.report.failures);
    assert!(on_move.iter().any(|f| matches!(f.check, Check::Unreachable | Check::ShoulderSingularity)));
    assert!(s.report.checked > 100, "a 1 m move is checked every 5 mm: {}", s.report.checked);
}

/// Poses circling `turns` times about the base axis (radius 0.6 m, 0.6 m along base z), the tool
/// pointing along base z and its x axis fixed in space.
fn circles_about_the_base(turns: f64) -> Vec<DAffine3> {
    let down = DMat3::IDENTITY;
    let n = (turns * 360.0 / 2.0).round() as usize;
    (0..=n)
        .map(|k| {
            let a = turns * TAU * k as f64 / n as f64;
            DAffine3::from_mat3_translation(down, DVec3::new(0.6 * a.cos(), 0.6 * a.sin(), 0.6))
        })
        .collect()
}

#[test]
fn closed_paths_around_the_base_wind_the_base_and_wrist_3_and_fail_past_their_range() {
    let once = run(&circles_about_the_base(1.5), &PreflightOptions::default());
    let r = &once.report;
    assert!(r.passed, "{:#?}", r.failures);
    // The base turns 540° and wrist 3 turns back as much to keep the tool's x fixed.
    let range = r.joint_range_deg.unwrap();
    assert!((range[0][1] - range[0][0] - 540.0).abs() < 1.0, "{range:?}");
    assert!((r.wrist3_turn_deg - 540.0).abs() < 1.0, "{}", r.wrist3_turn_deg);
    // Centred in the ±360° range.
    assert!(range[0][0] >= -360.0 && range[0][1] <= 360.0 && range[5][0] >= -360.0 && range[5][1] <= 360.0);

    let thrice = run(&circles_about_the_base(3.0), &PreflightOptions::default());
    let r = &thrice.report;
    assert!(!r.passed && r.reachable && !r.within_limits);
    let winding: Vec<_> = r.failures.iter().filter(|f| f.check == Check::Winding).collect();
    assert_eq!(winding.len(), 2, "{:#?}", r.failures);
    assert!(winding.iter().any(|f| f.message.contains("joint 1 (base) winds through 1080°")), "{winding:#?}");
    assert!(winding.iter().any(|f| f.message.contains("joint 6 (wrist 3) winds through 1080°")), "{winding:#?}");
    // Named where the turn passes 720°: two turns and a bit into the three (of 540 poses).
    for f in &winding {
        assert!((360..=362).contains(&f.point), "{f}");
    }
    eprintln!("{}", winding[0]);
}

#[test]
fn wrist_3_spinning_the_tool_past_its_range_fails_even_below_two_full_turns_if_no_start_fits() {
    // Wrist 3 from 30° to 730° (700°): no multiple of 360° puts that inside ±360°.
    let mut a = HOME;
    a[5] = 30f64.to_radians();
    let mut b = a;
    b[5] = 730f64.to_radians();
    let s = run(&joint_line(a, b, 140).iter().map(tcp_of).collect::<Vec<_>>(), &PreflightOptions::default());
    let f = s.report.failures.iter().find(|f| f.check == Check::JointLimit).expect("a joint past its range");
    assert!(f.message.starts_with("joint 6 (wrist 3) would be at"), "{}", f.message);
    assert!(!s.report.within_limits);
    // 10° less and it fits.
    b[5] = 720f64.to_radians();
    let fits = run(&joint_line(a, b, 140).iter().map(tcp_of).collect::<Vec<_>>(), &PreflightOptions::default());
    assert!(fits.report.passed, "{:#?}", fits.report.failures);
    let w = fits.report.joint_range_deg.unwrap()[5];
    // 30° + 690° shifted by −360°: −330° to 360°.
    assert!((w[0] + 330.0).abs() < 1e-6 && (w[1] - 360.0).abs() < 1e-6, "{w:?}");
}

#[test]
fn the_branch_asked_for_is_kept_and_every_pose_is_on_it() {
    let qs = joint_line(HOME, [0.5, -1.1, 1.4, -1.7, -1.4, 0.6], 50);
    let tcps: Vec<_> = qs.iter().map(tcp_of).collect();
    let dh = RobotModel::UR10.dh();
    for b in Branch::all() {
        let s = run(&tcps, &PreflightOptions { branch: Some(b), ..Default::default() });
        assert_eq!(s.report.branch, b.name());
        for q in s.joints.iter().flatten() {
            assert_eq!(Branch::of(&dh, q), b);
        }
    }
}
