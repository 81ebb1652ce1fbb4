//! Specifications of the topological cut on every real SDQ mesh (the shared data folder, skipped
//! with a note when absent, and the project's MIT copies in `tests/data`) and on the analytic
//! generators: the result passes the feasibility check, with the patch counts the paper's rules
//! give (Section 4.1, Fig. 4), every stack alternating sides, bounded D2 overlaps, and seams
//! exactly where a stack of strips closes a cycle.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use shellflow_nodes::generate::{
    catenoid, cylinder, ellipsoid_umbilic, enneper, height_field, refine, torus, HeightShape,
};
use shellflow_nodes::mesh::{BuildOptions, Family, ImportOptions, RawMesh, SdqMesh, UChoice};
use shellflow_nodes::partition::{check_feasibility, topological_cut, Partition, SeamReason, TopoError, TopoOptions};

/// Partitions `mesh` with `opts`, checks the result is feasible, and prints a row of the table.
fn partition_with(name: &str, mesh: SdqMesh, opts: &TopoOptions) -> Partition {
    let mesh = Arc::new(mesh);
    let p = topological_cut(&mesh, opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    let report = check_feasibility(&p, opts.d_q);
    assert!(report.is_feasible(), "{name}: {:?}", &report.problems[..report.problems.len().min(5)]);
    common::assert_stacks_alternate(name, &p);
    assert!(p.shared_edges_report.is_empty(), "{name}: unexplained shared edges {:?}", p.shared_edges_report);
    eprintln!(
        "| {name:30} | {:2} | {:3} | {:3} | {} + {} | {:?} | {} + {} |",
        mesh.singularities.len(),
        p.sides[0].patches.len(),
        p.sides[1].patches.len(),
        p.sides[0].seams.len(),
        p.sides[1].seams.len(),
        p.d2_overlaps.iter().map(|o| o.per_separatrix).collect::<Vec<_>>(),
        p.sides[0].unsupported_faces(),
        p.sides[1].unsupported_faces(),
    );
    p
}

fn partition(name: &str, mesh: SdqMesh) -> Partition {
    partition_with(name, mesh, &TopoOptions::default())
}

fn build(raw: RawMesh, u: UChoice) -> SdqMesh {
    SdqMesh::build(raw, &BuildOptions { u }).unwrap()
}

/// A mesh file: from the shared data folder when present, else the MIT copy in `tests/data`
/// when there is one; `None` (with a note) otherwise.
fn mesh_file(name: &str) -> Option<PathBuf> {
    common::sdq_file(name)
}

fn load(name: &str, u: UChoice) -> Option<SdqMesh> {
    let path = mesh_file(name)?;
    Some(common::load_with(&path, &ImportOptions { u, ..Default::default() }).unwrap())
}

/// Every seam of a side, by reason.
fn seams(p: &Partition, family: Family) -> Vec<SeamReason> {
    p.side(family).seams.iter().map(|s| s.reason).collect()
}

fn all_strips_closed(p: &Partition, family: Family) -> bool {
    p.side(family).patches.iter().all(|patch| patch.strips.iter().all(|s| s.closed))
}

#[test]
fn every_real_mesh_partitions_feasibly_for_both_u_choices() {
    let mut files = Vec::new();
    if let Some(dir) = common::shared_dir("sdq") {
        files.extend(std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()));
    }
    files.extend(std::fs::read_dir(common::repo_data().join("sdq")).unwrap().map(|e| e.unwrap().path()));
    files.sort();
    assert!(files.len() >= 6);
    for path in files {
        for u in [UChoice::First, UChoice::Second] {
            let mesh = common::load_with(&path, &ImportOptions { u, ..Default::default() }).unwrap();
            let name = format!("{} {:?}", path.file_name().unwrap().to_string_lossy(), u);
            partition(&name, mesh);
        }
    }
}

#[test]
fn swapping_the_u_choice_swaps_the_two_sides() {
    for name in ["enneper_d6.obj", "complete01_8xd6.obj", "evolute_tube.obj", "gnet1_annulus.obj"] {
        let (Some(a), Some(b)) = (load(name, UChoice::First), load(name, UChoice::Second)) else { continue };
        let (pa, pb) = (partition(name, a), partition(name, b));
        assert_eq!(pa.sides[0].cut, pb.sides[1].cut, "{name}");
        assert_eq!(pa.sides[1].cut, pb.sides[0].cut, "{name}");
        assert_eq!(pa.sides[0].patches, pb.sides[1].patches, "{name}");
    }
}

#[test]
fn the_one_d6_enneper_file_gives_three_patches_on_each_side() {
    for u in [UChoice::First, UChoice::Second] {
        let Some(mesh) = load("enneper_d6.obj", u) else { return };
        let p = partition("enneper_d6.obj", mesh);
        assert_eq!(p.patch_counts(), [3, 3]);
        // The three separatrices run 8 edges to the boundary and cut 3 equal pieces.
        for side in &p.sides {
            assert_eq!(side.cut.len(), 24);
            assert!(side.patches.iter().all(|patch| patch.faces.len() == 126));
            assert!(side.seams.is_empty());
        }
        assert!(p.shared_edges.is_empty(), "D6 cuts of the two sides are transversal");
    }
}

#[test]
fn the_generated_enneper_surfaces_give_one_patch_per_separatrix_pair() {
    // Order n: one vertex of valence 2n + 2, n + 1 separatrices of each colour.
    for (order, resolution, patches) in [(2, 8, 3), (2, 3, 3), (3, 8, 4), (4, 5, 5)] {
        for u in [UChoice::First, UChoice::Second] {
            let p = partition(
                &format!("enneper order {order} r{resolution}"),
                build(enneper(order, 300.0, resolution).unwrap(), u),
            );
            assert_eq!(p.patch_counts(), [patches, patches], "order {order}");
            assert!(p.shared_edges.is_empty());
            for side in &p.sides {
                assert!(side.seams.is_empty());
                assert_eq!(side.cut.len() as u32, (order + 1) * resolution);
                assert_eq!(side.unsupported_faces(), 0);
            }
        }
    }
}

#[test]
fn a_refined_enneper_keeps_its_three_and_three_patches() {
    let raw = refine(&refine(&enneper(2, 300.0, 4).unwrap()).unwrap()).unwrap();
    let p = partition("enneper order 2, refined twice", build(raw, UChoice::First));
    assert_eq!(p.patch_counts(), [3, 3]);
    assert_eq!(p.sides[0].cut.len(), 3 * 16);
}

#[test]
fn the_d2_ellipsoid_patch_overlaps_by_d_q_edges_per_separatrix() {
    for d_q in [1, 3, 5] {
        for u in [UChoice::First, UChoice::Second] {
            let raw = ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 12, 200.0).unwrap();
            let opts = TopoOptions { d_q, ..Default::default() };
            let p = partition_with(&format!("ellipsoid D2, d_q = {d_q}"), build(raw, u), &opts);
            assert_eq!(p.d2_overlaps.len(), 1);
            let o = &p.d2_overlaps[0];
            assert_eq!(o.vertex, 0, "the generator's vertex 0 is the umbilic");
            assert_eq!(o.per_separatrix, [d_q, d_q], "d_q = {d_q}");
            assert_eq!(o.shared_edges, p.shared_edges, "every shared edge is in the overlap");
            // Fold + stub + C_U on one side: two small patches beside the stub, one around.
            assert_eq!(p.patch_counts(), [3, 3], "d_q = {d_q}");
            let report = check_feasibility(&p, d_q);
            assert_eq!(report.d2_overlaps[0].per_separatrix, [d_q, d_q]);
            // The same partition is not feasible for a smaller bound.
            if d_q > 1 {
                assert!(!check_feasibility(&p, d_q - 1).is_feasible());
            }
        }
    }
}

#[test]
fn a_d2_closer_to_the_boundary_than_d_q_overlaps_only_up_to_the_boundary() {
    // Resolution 4: both separatrices of the umbilic are 4 edges long.
    let raw = ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 4, 200.0).unwrap();
    let p = partition_with(
        "ellipsoid D2 r4, d_q = 6",
        build(raw, UChoice::First),
        &TopoOptions { d_q: 6, ..Default::default() },
    );
    assert_eq!(p.d2_overlaps[0].per_separatrix, [4, 4]);
    // No C_U / C_V: both separatrices in full on both sides, four quadrants... two per side.
    assert_eq!(p.patch_counts(), [2, 2]);
}

#[test]
fn tubes_are_feasible_with_one_seam_where_strips_run_along_the_tube() {
    for u in [UChoice::First, UChoice::Second] {
        // Catenoid and cylinder: U = rings around by default (a vase: no seam), the other
        // family runs along the tube and stacks cyclically (one seam opens it, one piece).
        for (name, raw) in [
            ("catenoid", catenoid(40.0, 120.0, 32, 12).unwrap()),
            ("tube", cylinder(50.0, 200.0, 360.0, 24, 10).unwrap()),
        ] {
            let p = partition(&format!("{name} {u:?}"), build(raw, u));
            assert_eq!(p.patch_counts(), [1, 1]);
            let (rings, along) = if u == UChoice::First { (Family::U, Family::V) } else { (Family::V, Family::U) };
            assert!(seams(&p, rings).is_empty());
            assert!(all_strips_closed(&p, rings));
            assert_eq!(seams(&p, along), [SeamReason::Cycle]);
            assert!(!all_strips_closed(&p, along));
        }
        let Some(mesh) = load("evolute_tube.obj", u) else { continue };
        let p = partition("evolute_tube.obj", mesh);
        assert_eq!(p.patch_counts(), [1, 1]);
        assert_eq!(p.sides.iter().map(|s| s.seams.len()).sum::<usize>(), 1);
    }
}

#[test]
fn the_annulus_is_feasible_with_one_seam_across_its_rings() {
    for u in [UChoice::First, UChoice::Second] {
        let Some(mesh) = load("gnet1_annulus.obj", u) else { return };
        let p = partition("gnet1_annulus.obj", mesh);
        assert_eq!(p.patch_counts(), [1, 1]);
        let (rings, radial) = if u == UChoice::First { (Family::U, Family::V) } else { (Family::V, Family::U) };
        assert!(seams(&p, rings).is_empty());
        assert_eq!(p.side(rings).patches[0].strips.iter().filter(|s| s.closed).count(), 20);
        assert_eq!(seams(&p, radial), [SeamReason::Cycle]);
    }
}

#[test]
fn the_torus_needs_one_seam_per_side_and_prints_as_a_stack_of_rings() {
    for u in [UChoice::First, UChoice::Second] {
        let p = partition(&format!("torus {u:?}"), build(torus(100.0, 35.0, 36, 16).unwrap(), u));
        assert_eq!(p.patch_counts(), [1, 1]);
        for family in Family::BOTH {
            assert_eq!(seams(&p, family), [SeamReason::Cycle]);
            assert!(all_strips_closed(&p, family));
        }
        assert!(p.shared_edges.is_empty());
    }
}

#[test]
fn the_genus_one_costa_surface_stays_one_piece_per_side_with_its_handle_cut() {
    for u in [UChoice::First, UChoice::Second] {
        let Some(mesh) = load("costa_genus1.obj", u) else { return };
        let p = partition("costa_genus1.obj", mesh);
        // Each side's strips branch twice (where the petals' short strips start) and close two
        // cycles (the handle): two seams at the branching strips open everything, and the best
        // choice of them leaves a single stack (a greedy choice left two pieces on one side).
        assert_eq!(p.patch_counts(), [1, 1]);
        for family in Family::BOTH {
            assert_eq!(p.side(family).seams.len(), 2, "{family:?}");
        }
    }
}

#[test]
fn sheets_without_singularities_are_one_patch_per_side() {
    for (name, raw) in [
        ("half-cylinder vault", cylinder(80.0, 200.0, 180.0, 16, 10).unwrap()),
        ("saddle", height_field(HeightShape::Saddle, 12, 12, 200.0, 60.0).unwrap()),
        ("wave", height_field(HeightShape::Wave, 20, 14, 200.0, 50.0).unwrap()),
    ] {
        let p = partition(name, build(raw, UChoice::First));
        assert_eq!(p.patch_counts(), [1, 1]);
        assert!(p.sides.iter().all(|s| s.cut.is_empty() && s.seams.is_empty()));
    }
    for name in ["bar2d_flat.off", "wave_cablenet.obj", "conical1.obj", "inspired_conjugate.off"] {
        if let Some(mesh) = load(name, UChoice::First) {
            assert_eq!(partition(name, mesh).patch_counts(), [1, 1], "{name}");
        }
    }
}

#[test]
fn cutting_closed_strips_opens_every_ring_along_one_line_and_keeps_one_piece() {
    let opts = TopoOptions { cut_closed_strips: true, ..Default::default() };
    for (name, raw, rings) in [
        ("tube, rings cut", cylinder(50.0, 200.0, 360.0, 24, 10).unwrap(), 10),
        ("catenoid, rings cut", catenoid(40.0, 120.0, 32, 12).unwrap(), 12),
    ] {
        let p = partition_with(name, build(raw, UChoice::First), &opts);
        assert_eq!(p.patch_counts(), [1, 1]);
        let u = p.side(Family::U);
        assert!(u.patches[0].strips.iter().all(|s| !s.closed));
        let slit = &u.seams.iter().find(|s| s.reason == SeamReason::ClosedStrip).unwrap().edges;
        assert_eq!(slit.len(), rings);
        // One straight slit: its edges form one path of consecutive edges.
        let mesh = &p.mesh;
        let mut degree = std::collections::BTreeMap::new();
        for &e in slit {
            for v in mesh.edges[e as usize] {
                *degree.entry(v).or_insert(0) += 1;
            }
        }
        assert_eq!(degree.values().filter(|&&d| d == 1).count(), 2, "{name}: a slit is one open path");
        assert!(p.shared_edges.is_empty(), "{name}: the slit avoids the other side's seam");
    }
    let p = partition_with("torus, rings cut", build(torus(100.0, 35.0, 36, 16).unwrap(), UChoice::First), &opts);
    assert_eq!(p.patch_counts(), [1, 1]);
    assert!(Family::BOTH.iter().all(|&f| !all_strips_closed(&p, f)));
}

#[test]
fn the_cut_is_deterministic_and_survives_serialization() {
    let raw = ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 8, 200.0).unwrap();
    let mesh = Arc::new(build(raw, UChoice::First));
    let a = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    let b = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    assert!(a == b, "two runs differ");
    let text = serde_json::to_string(&a).unwrap();
    assert!(text == serde_json::to_string(&b).unwrap());
    // JSON floats need not read back bit for bit; everything else must.
    let back: Partition = serde_json::from_str(&text).unwrap();
    assert!(back.mesh.faces == a.mesh.faces && back.mesh.edge_family == a.mesh.edge_family);
    assert!(back.sides == a.sides, "sides differ after a round trip");
    assert!(back.d2_overlaps == a.d2_overlaps && back.shared_edges == a.shared_edges);
}

#[test]
fn a_d_q_of_zero_is_refused() {
    let mesh = Arc::new(build(enneper(2, 300.0, 3).unwrap(), UChoice::First));
    let err = topological_cut(&mesh, &TopoOptions { d_q: 0, ..Default::default() }).unwrap_err();
    assert_eq!(err, TopoError::InvalidDq { d_q: 0 });
    assert!(err.to_string().contains("d_q"));
}
