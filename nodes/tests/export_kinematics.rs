//! The UR10 and UR10e kinematics: the closed-form inverse against forward kinematics written
//! apart from it (`export_util::ur_flange`, a product of DH matrices), on seeded random
//! configurations; the branches as physical configurations; and a file of sampled poses with
//! every solution, which `tests/python/test_compas_fab_ik.py` compares with compas_fab's
//! analytic UR kinematics.
//!
//! `ik_solutions_of_sampled_poses_are_written_where_shellflow_ik_samples_says` writes that file
//! to `$SHELLFLOW_IK_SAMPLES` (default `<tmp>/shellflow-ik-samples.json`).

mod export_util;

use std::f64::consts::{PI, TAU};

use export_util::ur_flange;
use glam::{DAffine3, DMat3, DVec3};
use shellflow_nodes::export::kinematics::{forward, inverse, solve, wrap, Branch, Joints, RobotModel};

/// Joint values spread over (−π, π], away from the singularities (|sin q3|, |sin q5| > 0.1, the
/// wrist point 50 mm off the shoulder singularity), so that every solution is distinct; and the
/// flange poses they reach.
fn sampled(model: RobotModel, n: usize, seed: u64) -> Vec<(Joints, DAffine3)> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let dh = model.dh();
    let mut out = Vec::new();
    while out.len() < n {
        let q: Joints = std::array::from_fn(|_| (rng.f64() * 2.0 - 1.0) * PI);
        if q[2].sin().abs() < 0.1 || q[4].sin().abs() < 0.1 {
            continue;
        }
        let pose = forward(&dh, &q);
        // Away from the shoulder singularity too (the wrist point off the base axis's plane).
        let shoulder = solve(&dh, &pose, Branch::of(&dh, &q), q[5]).unwrap().margins.shoulder_m;
        if shoulder < 0.05 {
            continue;
        }
        out.push((q, pose));
    }
    out
}

fn affine((r, p): (DMat3, DVec3)) -> DAffine3 {
    DAffine3::from_mat3_translation(r, p)
}

fn distance(a: &DAffine3, b: &DAffine3) -> f64 {
    let m = a.matrix3 - b.matrix3;
    (a.translation - b.translation).length().max(m.x_axis.length()).max(m.y_axis.length()).max(m.z_axis.length())
}

fn same_joints(a: &Joints, b: &Joints, tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| wrap(x - y).abs() < tol)
}

#[test]
fn forward_kinematics_agrees_with_a_product_of_dh_matrices_written_apart() {
    for model in RobotModel::ALL {
        for (q, pose) in sampled(model, 500, 1) {
            let theirs = affine(ur_flange(model.name(), &q));
            assert!(distance(&pose, &theirs) < 1e-12, "{model:?} {q:?}");
        }
    }
}

#[test]
fn every_pose_has_up_to_eight_distinct_solutions_in_elbow_pairs_each_reaching_it_one_of_them_the_configuration_it_came_from(
) {
    // Off the base axis both shoulders exist; for each shoulder and wrist, frame 4 is within
    // the arm's span or not, which gives both elbows or neither: 2, 4, 6 or 8 solutions.
    for model in RobotModel::ALL {
        let mut worst = 0.0f64;
        let mut counts = [0usize; 9];
        let samples = sampled(model, 3000, 2);
        for (q, pose) in &samples {
            let sols = inverse(&model.dh(), pose, 0.0);
            assert!(sols.len() >= 2 && sols.len().is_multiple_of(2), "{model:?} {q:?}: {} solutions", sols.len());
            counts[sols.len()] += 1;
            for (i, s) in sols.iter().enumerate() {
                let reached = affine(ur_flange(model.name(), &s.joints));
                worst = worst.max(distance(&reached, pose));
                assert!(
                    distance(&reached, pose) < 1e-9,
                    "{model:?} {q:?}: {:?} misses by {}",
                    s.branch,
                    distance(&reached, pose)
                );
                for t in &sols[..i] {
                    assert!(!same_joints(&s.joints, &t.joints, 1e-6), "{:?} and {:?} coincide", s.branch, t.branch);
                }
            }
            let found: Vec<_> = sols.iter().filter(|s| same_joints(&s.joints, q, 1e-8)).collect();
            assert_eq!(found.len(), 1, "{model:?}: {q:?} is among the solutions once");
            assert_eq!(found[0].branch, Branch::of(&model.dh(), q));
        }
        eprintln!(
            "{model:?}: {} poses with 2/4/6/8 solutions: {}/{}/{}/{}; FK(IK) within {worst:.1e}",
            samples.len(),
            counts[2],
            counts[4],
            counts[6],
            counts[8]
        );
        assert!(counts[8] > samples.len() / 2);
    }
}

#[test]
fn each_branch_is_the_configuration_its_name_says() {
    // Shoulder: the wrist point ahead of (+) or behind (−) the shoulder along x1; elbow: the
    // sign of q3; wrist: the sign of sin q5 — read off the joint values with the FK written apart.
    let model = RobotModel::UR10;
    let d6 = 0.0922;
    for (_, pose) in sampled(model, 300, 3) {
        for s in inverse(&model.dh(), &pose, 0.0) {
            let q = s.joints;
            let (r, p) = ur_flange("UR10", &q);
            let wrist_point = p - r.z_axis * d6;
            let ahead = wrist_point.dot(DVec3::new(q[0].cos(), q[0].sin(), 0.0));
            assert_eq!(s.branch.shoulder == shellflow_nodes::export::kinematics::Sign::Plus, ahead > 0.0);
            assert_eq!(s.branch.elbow == shellflow_nodes::export::kinematics::Sign::Plus, q[2] > 0.0);
            assert_eq!(s.branch.wrist == shellflow_nodes::export::kinematics::Sign::Plus, q[4].sin() > 0.0);
        }
    }
}

#[test]
fn a_branch_followed_along_a_smooth_path_moves_every_joint_smoothly() {
    // A tool circling 0.3 m under an overhead-like pose, tilting as it goes: consecutive solutions
    // on one branch differ by little (no flips), in proportion to the step.
    let model = RobotModel::UR10;
    let dh = model.dh();
    let start: Joints = [0.4, -1.3, 1.6, -1.8, 1.2, 0.3];
    let centre = forward(&dh, &start);
    let branch = Branch::of(&dh, &start);
    let mut prev: Option<Joints> = None;
    let mut largest = 0.0f64;
    for k in 0..=720 {
        let a = k as f64 / 720.0 * TAU;
        let offset = DVec3::new(0.15 * a.cos() - 0.15, 0.15 * a.sin(), 0.05 * (2.0 * a).sin());
        let tilt = DMat3::from_axis_angle(DVec3::new(a.cos(), a.sin(), 0.0), 0.3 * a.sin());
        let pose = DAffine3::from_mat3_translation(tilt * centre.matrix3, centre.translation + offset);
        let s = solve(&dh, &pose, branch, prev.map_or(0.0, |q| q[5])).expect("reachable");
        assert!(distance(&forward(&dh, &s.joints), &pose) < 1e-9);
        if let Some(p) = prev {
            for (a, b) in s.joints.iter().zip(&p) {
                largest = largest.max(wrap(a - b).abs());
            }
        }
        prev = Some(s.joints);
    }
    // 720 steps of 1.3 mm and < 0.2°: no joint turns more than 2° in one.
    assert!(largest < 2f64.to_radians(), "largest step {largest} rad");
}

#[test]
fn ik_solutions_of_sampled_poses_are_written_where_shellflow_ik_samples_says() {
    let path = std::env::var_os("SHELLFLOW_IK_SAMPLES")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shellflow-ik-samples.json"));
    let mut models = serde_json::Map::new();
    for (m, model) in RobotModel::ALL.into_iter().enumerate() {
        let dh = model.dh();
        let samples: Vec<serde_json::Value> = sampled(model, 300, 10 + m as u64)
            .into_iter()
            .map(|(_, pose)| {
                let r = pose.matrix3;
                let solutions: Vec<serde_json::Value> = inverse(&dh, &pose, 0.0)
                    .iter()
                    .map(|s| serde_json::json!({"branch": s.branch.name(), "joints": s.joints}))
                    .collect();
                serde_json::json!({
                    "flange": {
                        "point": pose.translation.to_array(),
                        "xaxis": r.x_axis.to_array(),
                        "yaxis": r.y_axis.to_array(),
                        "zaxis": r.z_axis.to_array(),
                    },
                    "solutions": solutions,
                })
            })
            .collect();
        let d = [dh.d1, dh.a2, dh.a3, dh.d4, dh.d5, dh.d6];
        models.insert(model.name().into(), serde_json::json!({"dh_d1_a2_a3_d4_d5_d6": d, "samples": samples}));
    }
    let doc = serde_json::json!({
        "format": "shellflow.ik-samples/1",
        "frames": "base frame of UR's DH parameters (the controller's Base); the flange is DH frame 6; metres, radians",
        "models": models,
    });
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).unwrap();
    }
    std::fs::write(&path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
    eprintln!("wrote {}", path.display());
}
