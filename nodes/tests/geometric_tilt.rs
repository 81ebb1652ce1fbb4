//! Specifications of the tilt cut: after `AngleCut` every patch can be oriented with each of its
//! wall print directions within the bound of the vertical — on every shared mesh and generator —
//! and the cut counts its cuts apart from the paper's angle cuts.

#[path = "common/mod.rs"]
mod common;

use std::sync::Arc;

use glam::DVec3;
use shellflow_nodes::cap::{angle_deg, OrientRule};
use shellflow_nodes::fab::{self, PathOptions};
use shellflow_nodes::generate;
use shellflow_nodes::geometric::{angle_cut, size_cut, AngleOptions, GeometricError, SizeOptions};
use shellflow_nodes::mesh::{BuildOptions, ImportOptions, RawMesh, SdqMesh};
use shellflow_nodes::partition::{topological_cut, Partition, TopoOptions};

fn fitted(mut raw: RawMesh, fit: f64) -> SdqMesh {
    raw.fit_mm(fit);
    SdqMesh::build(raw, &BuildOptions::default()).unwrap()
}

/// Every shared mesh, and the generators with the node kinds' defaults, fitted to `fit` mm.
fn matrix(fit: f64) -> Vec<(String, SdqMesh)> {
    let mut out = Vec::new();
    let mut files: Vec<std::path::PathBuf> = Vec::new();
    if let Some(dir) = common::shared_dir("sdq") {
        files.extend(std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()));
    }
    for e in std::fs::read_dir(common::repo_data().join("sdq")).unwrap() {
        let p = e.unwrap().path();
        if !files.iter().any(|f| f.file_name() == p.file_name()) {
            files.push(p);
        }
    }
    files.sort();
    for f in files {
        let m = common::load_with(&f, &ImportOptions { fit_mm: Some(fit), ..Default::default() }).unwrap();
        out.push((f.file_name().unwrap().to_string_lossy().into_owned(), m));
    }
    out.push(("Torus()".into(), fitted(generate::torus(150.0, 50.0, 48, 16).unwrap(), fit)));
    for r in [8, 12] {
        out.push((
            format!("EllipsoidUmbilic(resolution: {r})"),
            fitted(generate::ellipsoid_umbilic([3.0, 2.0, 1.0], 0.8, r, 300.0).unwrap(), fit),
        ));
    }
    out.push(("Catenoid()".into(), fitted(generate::catenoid(60.0, 200.0, 32, 16).unwrap(), fit)));
    for order in [2, 3] {
        out.push((format!("Enneper(order: {order})"), fitted(generate::enneper(order, 300.0, 8).unwrap(), fit)));
    }
    out
}

fn cut(
    mesh: SdqMesh,
    opts: &AngleOptions,
) -> Result<(Partition, shellflow_nodes::geometric::AngleReport), GeometricError> {
    let mesh = Arc::new(mesh);
    let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    let (p, _) = size_cut(&p, &SizeOptions::default()).unwrap();
    angle_cut(&p, opts)
}

/// The largest angle between `axis` and any wall print direction of the pieces traced on `p`
/// (both walls), with each piece turned by the axis its patch recorded.
fn traced_tilts(p: &Partition) -> Vec<f64> {
    let layout = fab::Layout::from_partition(p);
    let set = fab::paths(&layout, &PathOptions::default()).unwrap();
    let shells = fab::offset(&set, &Default::default()).unwrap();
    shells
        .pieces
        .iter()
        .map(|piece| {
            let o = &p.record.orientations[piece.side.index()][piece.patch as usize];
            let up = DVec3::from_array(o.up);
            let mean: DVec3 = piece.wall_paths().flat_map(|x| x.points.iter()).map(|q| q.t).sum();
            let up = if up.dot(mean) < 0.0 { -up } else { up };
            piece.wall_paths().flat_map(|x| x.points.iter()).map(|q| angle_deg(up, q.t)).fold(0.0, f64::max)
        })
        .collect()
}

#[test]
fn every_shared_mesh_and_generator_is_cut_so_every_piece_fits_the_tilt_bound_on_its_walls() {
    let mut lines = Vec::new();
    for fit in [300.0, 1000.0] {
        for (name, mesh) in matrix(fit) {
            let (p, r) = cut(mesh, &AngleOptions::default()).unwrap_or_else(|e| panic!("{name} at {fit}: {e}"));
            let tilts = traced_tilts(&p);
            let worst = tilts.iter().copied().fold(0.0, f64::max);
            assert!(worst <= 60.0 + 1e-6, "{name} at {fit} mm: a wall print direction tilts {worst:.2}°");
            for k in 0..2 {
                assert!(r.max_tilt_deg[k] <= 60.0 + 1e-6, "{name}: recorded {:?}", r.max_tilt_deg);
                assert_eq!(p.record.orientations[k].len(), p.sides[k].patches.len());
            }
            assert_eq!(p.record.tilt_cuts, [r.tilt_cuts[0] as u32, r.tilt_cuts[1] as u32]);
            lines.push(format!(
                "{name:34} {fit:5} mm: pieces {:3}+{:<3} angle cuts {:?} tilt cuts {:?} refinements {} worst wall tilt {worst:5.1}°",
                r.pieces[0],
                r.pieces[1],
                r.cuts,
                r.tilt_cuts,
                r.refinements.len()
            ));
        }
    }
    eprintln!("{}", lines.join("\n"));
}

#[test]
fn a_half_cylinder_is_cut_by_the_tilt_bound_and_its_cuts_are_counted_as_tilt_cuts() {
    // A vault: one side's print direction turns through 180° across the strips; γ = 180° lets
    // the angle cut leave it whole, so only the tilt bound cuts.
    let vault =
        SdqMesh::build(generate::cylinder(150.0, 300.0, 180.0, 24, 12).unwrap(), &BuildOptions::default()).unwrap();
    let (p, r) = cut(vault.clone(), &AngleOptions { gamma_deg: 360.0, ..Default::default() }).unwrap();
    assert_eq!(r.cuts, [0, 0], "no angle cut at γ = 360°");
    assert!(r.tilt_cuts.iter().sum::<usize>() > 0, "{r:?}");
    assert!(traced_tilts(&p).iter().all(|&t| t <= 60.0 + 1e-6));
    // Without the bound the same mesh has a piece whose directions no orientation keeps within it.
    let (_, loose) = cut(vault, &AngleOptions { gamma_deg: 360.0, max_tilt_deg: None, ..Default::default() }).unwrap();
    assert_eq!(loose.tilt_cuts, [0, 0]);
    assert!(loose.pieces[0] + loose.pieces[1] < r.pieces[0] + r.pieces[1]);
}

#[test]
fn the_orientation_for_the_least_support_keeps_the_tilt_bound_and_lowers_the_base() {
    let mesh = SdqMesh::build(generate::enneper(2, 300.0, 8).unwrap(), &BuildOptions::default()).unwrap();
    let mut spread = Vec::new();
    for rule in [OrientRule::LeastTilt, OrientRule::LeastSupport] {
        let (p, r) = cut(mesh.clone(), &AngleOptions { orient_for: rule, ..Default::default() }).unwrap();
        assert!(traced_tilts(&p).iter().all(|&t| t <= 60.0 + 1e-6), "{rule:?}");
        spread.push(r.max_tilt_deg);
    }
    // LeastTilt is the smallest cap; LeastSupport uses the slack the bound leaves.
    for k in 0..2 {
        assert!(spread[0][k] <= spread[1][k] + 1e-9, "{spread:?}");
    }
}

#[test]
fn the_shared_enneper_at_gamma_120_keeps_three_pieces_a_side_with_a_75_degree_bound() {
    let Some(path) = common::sdq_file("enneper_d6.obj") else { return };
    let mesh = common::load_with(&path, &ImportOptions { fit_mm: Some(300.0), ..Default::default() }).unwrap();
    let (p, r) =
        cut(mesh.clone(), &AngleOptions { gamma_deg: 120.0, max_tilt_deg: Some(75.0), ..Default::default() }).unwrap();
    assert_eq!(r.pieces, [3, 3]);
    assert_eq!(r.cuts, [0, 0], "no geometric (angle) cut");
    assert_eq!(r.tilt_cuts, [0, 0]);
    assert!(traced_tilts(&p).iter().all(|&t| t <= 75.0 + 1e-6));
    // With the default bound of 60°: report what the smallest cap gives (the paper's 0.5(h + m)
    // leaves 58–71°).
    let (p60, r60) =
        cut(mesh, &AngleOptions { gamma_deg: 120.0, orient_for: OrientRule::LeastTilt, ..Default::default() }).unwrap();
    eprintln!(
        "enneper_d6 γ 120, bound 60°: pieces {:?}, tilt cuts {:?}, smallest-cap tilt {:?}, traced {:?}",
        r60.pieces,
        r60.tilt_cuts,
        r60.max_tilt_deg,
        traced_tilts(&p60)
    );
}

#[test]
fn a_face_whose_own_print_directions_exceed_the_bound_fails_naming_the_patch_its_tilt_and_the_bound() {
    // One quad twisted so that its two rungs point 150° apart: no orientation keeps both within
    // 60° of vertical, and no cut separates one face's two rungs.
    let t = 150f64.to_radians();
    let positions = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(10.0, 0.0, 0.0),
        DVec3::new(10.0, 10.0 * t.cos(), 10.0 * t.sin()),
        DVec3::new(0.0, 10.0, 0.0),
    ];
    let faces = vec![vec![0, 1, 2, 3]];
    let mesh = SdqMesh::build(RawMesh { positions, faces }, &BuildOptions::default()).unwrap();
    let err = cut(mesh, &AngleOptions { gamma_deg: 360.0, refine_when_blocked: false, ..Default::default() })
        .expect_err("cannot be oriented within 60°");
    let text = err.to_string();
    assert!(matches!(err, GeometricError::TiltBlocked { .. }), "{text}");
    assert!(text.contains("60°") && text.contains("patch with lowest face"), "{text}");
}

/// Opt-in: the tilt cut on the matrix with timings (`cargo test --test geometric_tilt -- --ignored`).
#[test]
#[ignore]
fn tilt_matrix_with_timings() {
    for fit in [300.0, 1000.0] {
        for (name, mesh) in matrix(fit) {
            let t = std::time::Instant::now();
            match cut(mesh, &AngleOptions::default()) {
                Ok((_, r)) => eprintln!(
                    "{name:34} {fit:5} pieces {:3}+{:<3} angle {:?} tilt {:?} size {:?} refine {} max tilt {:5.1}/{:5.1} {:?}",
                    r.pieces[0],
                    r.pieces[1],
                    r.cuts,
                    r.tilt_cuts,
                    r.size_recuts,
                    r.refinements.len(),
                    r.max_tilt_deg[0],
                    r.max_tilt_deg[1],
                    t.elapsed()
                ),
                Err(e) => eprintln!("{name:34} {fit:5} ERROR {e}"),
            }
        }
    }
}
