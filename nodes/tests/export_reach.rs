//! What the default cell reaches (an overhead UR10, base 0.9 m above the build plate, the
//! plate's centre 0.65 m to the side): programs of one pose and its approach (20 mm further
//! along T) on a grid over the paper's 500 × 500 × 500 mm reachable box standing on the plate
//! (9 × 9 × 9 positions), the tool tilted from vertical in 16 directions, each put through the
//! preflight on each branch (reach, the singularity margins, the arm clear of the mount and the
//! plate). Every pose with the tool within 50° of vertical passes on one branch; at 60° all but
//! the box's far lower edge with the tool leaning outwards; the share that passes at steeper
//! tilts is measured and printed (the README quotes it).

mod export_util;

use export_util::ur_flange;
use glam::{DAffine3, DMat3, DVec3};
use shellflow_nodes::export::kinematics::{Branch, RobotModel};
use shellflow_nodes::export::preflight::{preflight, PoseKind, ProgramPose};
use shellflow_nodes::export::{PreflightOptions, RobotOptions};

/// Grid points per axis over the box, tilt directions.
const GRID: usize = 9;
const AZIMUTHS: usize = 16;

/// A tool frame with z = −T (the default tool axis); its x (the spin, which only moves wrist 3)
/// along the print frame's x where it can be.
fn tool_frame(t: DVec3) -> DMat3 {
    let z = -t;
    let a = if z.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let x = (a - z * a.dot(z)).normalize();
    DMat3::from_cols(x, z.cross(x), z)
}

/// Print-frame positions (m) over the box standing on the plate.
fn box_grid() -> Vec<DVec3> {
    let s = |i: usize| i as f64 / (GRID - 1) as f64;
    let mut out = Vec::new();
    for i in 0..GRID {
        for j in 0..GRID {
            for k in 0..GRID {
                out.push(DVec3::new(-0.25 + 0.5 * s(i), -0.25 + 0.5 * s(j), 0.5 * s(k)));
            }
        }
    }
    out
}

/// The program of one pose: the TCP at `p` (print frame, m) with print direction `t`, after its
/// approach pose (20 mm further along T), in the base frame.
fn program(cell: &RobotOptions, p: DVec3, t: DVec3) -> [ProgramPose; 2] {
    let plate = cell.plate_in_base();
    let r = plate.matrix3 * tool_frame(t);
    let tcp = plate.transform_point3(p);
    let lift = plate.matrix3 * t * (cell.approach_mm / 1e3);
    let pose = |at: DVec3, kind| ProgramPose {
        tcp: DAffine3::from_mat3_translation(r, at),
        kind,
        part: 0,
        point: 0,
        position_mm: p * 1e3,
    };
    [pose(tcp + lift, PoseKind::Approach), pose(tcp, PoseKind::Print)]
}

/// Whether the program passes the preflight on `branch`; its joint values checked with the
/// forward kinematics written apart.
fn passes(cell: &RobotOptions, program: &[ProgramPose; 2], branch: Branch) -> bool {
    let opts = PreflightOptions { branch: Some(branch), ..cell.preflight.clone() };
    let l = cell.tool_length_mm / 1e3;
    let solved = preflight(cell.robot, l, &cell.plate_in_base(), program, &opts);
    for (q, pose) in solved.joints.iter().zip(program) {
        if let Some(q) = q {
            let (r, p) = ur_flange(cell.robot.name(), q);
            assert!((p + r.z_axis * l - pose.tcp.translation).length() < 1e-9);
        }
    }
    solved.report.passed
}

/// Per branch, how many of the (position, direction) samples at `tilt_deg` pass (both the pose
/// and its approach); and how many pass on some branch.
fn count(cell: &RobotOptions, tilt_deg: f64) -> ([usize; 8], usize, usize) {
    let mut per_branch = [0usize; 8];
    let (mut any, mut total) = (0, 0);
    let tilt = tilt_deg.to_radians();
    for p in box_grid() {
        for a in 0..AZIMUTHS {
            let az = a as f64 / AZIMUTHS as f64 * std::f64::consts::TAU;
            let t = DVec3::new(tilt.sin() * az.cos(), tilt.sin() * az.sin(), tilt.cos());
            let prog = program(cell, p, t);
            let mut some = false;
            for (b, branch) in Branch::all().into_iter().enumerate() {
                if passes(cell, &prog, branch) {
                    per_branch[b] += 1;
                    some = true;
                }
            }
            any += some as usize;
            total += 1;
        }
    }
    (per_branch, any, total)
}

/// The (position, direction) samples at `tilt_deg` that fail on `branch`.
fn failing(cell: &RobotOptions, tilt_deg: f64, branch: Branch) -> Vec<(DVec3, DVec3)> {
    let tilt = tilt_deg.to_radians();
    let mut out = Vec::new();
    for p in box_grid() {
        for a in 0..AZIMUTHS {
            let az = a as f64 / AZIMUTHS as f64 * std::f64::consts::TAU;
            let t = DVec3::new(tilt.sin() * az.cos(), tilt.sin() * az.sin(), tilt.cos());
            if !passes(cell, &program(cell, p, t), branch) {
                out.push((p, t));
            }
        }
    }
    out
}

#[test]
fn the_default_cell_reaches_the_whole_box_on_one_branch_up_to_50_degrees_and_at_60_all_but_its_far_lower_edge() {
    let cell = RobotOptions::default();
    assert_eq!(cell.robot, RobotModel::UR10);
    let mut on_every = [true; 8];
    for tilt in [0.0, 10.0, 20.0, 30.0, 40.0, 50.0] {
        let (per_branch, any, total) = count(&cell, tilt);
        assert_eq!(any, total, "at {tilt}° some pose passes on no branch");
        for (ok, n) in on_every.iter_mut().zip(per_branch) {
            *ok &= n == total;
        }
    }
    let branches: Vec<String> =
        Branch::all().into_iter().zip(on_every).filter(|(_, ok)| *ok).map(|(b, _)| b.name()).collect();
    eprintln!("every pose of the box up to 50° passes on {branches:?}");
    assert!(!branches.is_empty(), "no single branch reaches the whole box up to 50°");
    // At 60° the arm cannot stretch to the box's far lower edge with the tool leaning outwards.
    let (_, any, total) = count(&cell, 60.0);
    eprintln!("at 60°: {any} of {total} pass");
    assert!(total - any <= 25, "{any} of {total}");
    for b in Branch::all() {
        let misses = failing(&cell, 60.0, b);
        if misses.len() == total - any {
            for (p, t) in misses {
                assert!(p.x > 0.2 && p.z < 0.07 && t.x > 0.0, "{} misses {p} with T = {t}", b.name());
            }
        }
    }
}

#[test]
fn the_share_of_the_box_reached_at_steeper_tilts_is_measured() {
    for model in RobotModel::ALL {
        let cell = RobotOptions { robot: model, ..Default::default() };
        let mut rows = Vec::new();
        for tilt in [60.0, 65.0, 70.0, 75.0, 80.0, 85.0, 90.0] {
            let (per_branch, any, total) = count(&cell, tilt);
            let best = per_branch.iter().copied().max().unwrap();
            rows.push((tilt, 100.0 * any as f64 / total as f64, 100.0 * best as f64 / total as f64));
        }
        eprintln!("{model:?} in the default cell: tilt from vertical → share of the box's poses (9×9×9 positions × 16 directions) that pass on some branch / on the best single branch");
        for (tilt, any, best) in &rows {
            eprintln!("  {tilt:>4.0}°: {any:5.1} % / {best:5.1} %");
        }
        // What the README states, for the UR10.
        if model == RobotModel::UR10 {
            let at = |t: f64| rows.iter().find(|r| r.0 == t).unwrap().1;
            assert!(at(60.0) >= 99.8 && at(70.0) >= 98.8 && at(80.0) >= 96.0, "{rows:?}");
            assert!(at(90.0) < 100.0, "a tool lying flat cannot reach everywhere");
        }
    }
}
