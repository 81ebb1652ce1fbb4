//! Specifications of what a printable stack of strips is: the strips of a patch follow each
//! other alternating sides (strip k − 1 on one side of strip k, strip k + 1 on the other), and
//! every stage keeps it so. The mesh that shows why is built here: a flat mesh with one D8 vertex
//! and a ring of quads around a hole in each of the four quadrants around it (16 quads, five
//! boundary loops), where the strips crossing the rings fold back around the D8. The same
//! geometric check runs on every shared mesh in `partition_meshes` and `geometric_meshes`.

mod common;

use std::sync::Arc;

use glam::DVec3;
use shellflow_nodes::geometric::{angle_cut, size_cut, AngleOptions, SizeOptions, Strategy};
use shellflow_nodes::mesh::{BuildOptions, Family, SdqMesh};
use shellflow_nodes::partition::{check_feasibility, topological_cut, Partition, TopoOptions};

fn d8_mesh() -> Arc<SdqMesh> {
    Arc::new(SdqMesh::build(common::d8_four_holes(), &BuildOptions::default()).expect("an SDQ mesh"))
}

/// The vertex at (x, y).
fn vertex(mesh: &SdqMesh, x: f64, y: f64) -> u32 {
    mesh.positions.iter().position(|p| p.distance(DVec3::new(x, y, 0.0)) < 1e-9).expect("a vertex there") as u32
}

fn edge(mesh: &SdqMesh, a: (f64, f64), b: (f64, f64)) -> u32 {
    mesh.edge_between(vertex(mesh, a.0, a.1), vertex(mesh, b.0, b.1)).expect("an edge there")
}

/// The eight edges at the D8: the four along the axes (side U's separatrices) and the four
/// diagonals into the holes (side V's).
fn separatrices(mesh: &SdqMesh) -> [Vec<u32>; 2] {
    let axes = [(2.0, 0.0), (0.0, 2.0), (-2.0, 0.0), (0.0, -2.0)].map(|p| edge(mesh, (0.0, 0.0), p));
    let diagonals = [(0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)].map(|p| edge(mesh, (0.0, 0.0), p));
    [axes.to_vec(), diagonals.to_vec()]
}

#[test]
fn the_test_mesh_has_one_d8_sixteen_quads_and_five_boundary_loops() {
    let mesh = d8_mesh();
    assert_eq!(mesh.num_faces(), 16);
    assert_eq!(mesh.num_vertices(), 25);
    assert_eq!(mesh.boundary_loops.len(), 5);
    assert_eq!(mesh.singularities.len(), 1);
    assert_eq!(mesh.singularities[0].valence, 8);
    assert_eq!(mesh.singularities[0].vertex, vertex(&mesh, 0.0, 0.0));
    // Side U's strips are the four rings, side V's cross them: 4 strips of two quads along the
    // axes and 8 of one quad along the outer boundary.
    assert_eq!(mesh.strips(Family::U).len(), 4);
    assert!(mesh.strips(Family::U).iter().all(|s| s.closed && s.faces.len() == 4));
    let mut lengths: Vec<usize> = mesh.strips(Family::V).iter().map(|s| s.faces.len()).collect();
    lengths.sort_unstable();
    assert_eq!(lengths, [1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2]);
}

#[test]
fn a_stack_that_folds_back_around_the_holes_is_not_printable() {
    // The separatrix cuts and one seam opening side V's cycle of strips: each strip of side V
    // then touches at most two others and they form one path, but every strip along an axis
    // has both its neighbours on its outer side.
    let mesh = d8_mesh();
    let [u, mut v] = separatrices(&mesh);
    v.push(edge(&mesh, (2.0, 0.0), (1.5, 0.5)));
    let fold = Partition::from_cuts(&mesh, [u, v]).unwrap();
    assert_eq!(fold.side(Family::V).patches.len(), 1);
    assert_eq!(fold.side(Family::V).patches[0].strips.len(), 12);
    let report = check_feasibility(&fold, 3);
    assert!(!report.is_feasible(), "a folded stack passed the check");
    let problems: Vec<String> = report.problems.iter().map(|p| p.to_string()).collect();
    assert!(problems.iter().all(|p| p.starts_with("side V: patch 0: ")), "{problems:?}");
    assert!(problems.iter().any(|p| p.contains("touch strip") && p.contains("folds back")), "{problems:?}");
}

#[test]
fn the_topological_cut_splits_the_folded_stack_into_four_that_alternate() {
    let mesh = d8_mesh();
    let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    let report = check_feasibility(&p, 3);
    assert!(report.is_feasible(), "{:?}", report.problems);
    common::assert_stacks_alternate("D8 with four holes", &p);
    // Side U: the four rings, each a closed strip. Side V: the cycle of twelve strips around the
    // D8, opened on one side of each axis strip, where it would fold back: four stacks.
    assert_eq!(p.patch_counts(), [4, 4]);
    assert!(p.side(Family::U).patches.iter().all(|patch| patch.strips.len() == 1 && patch.strips[0].closed));
    let v = p.side(Family::V);
    assert_eq!(v.patches.iter().map(|patch| patch.strips.len()).sum::<usize>(), 12);
}

#[test]
fn the_size_and_angle_cuts_keep_every_stack_alternating_on_the_d8_mesh() {
    for fit in [300.0, 1000.0] {
        let mut raw = common::d8_four_holes();
        raw.fit_mm(fit);
        let mesh = Arc::new(SdqMesh::build(raw, &BuildOptions::default()).unwrap());
        let topo = topological_cut(&mesh, &TopoOptions::default()).unwrap();
        for strategy in [Strategy::Paper, Strategy::Greedy] {
            let opts = SizeOptions { strategy, ..SizeOptions::default() };
            let (sized, _) = size_cut(&topo, &opts).unwrap();
            let (angled, _) = angle_cut(&sized, &AngleOptions { strategy, ..AngleOptions::default() }).unwrap();
            for (stage, p) in [("size", &sized), ("angle", &angled)] {
                let what = format!("D8 with four holes at {fit} mm, {stage} cut, {strategy:?}");
                assert!(check_feasibility(p, 3).is_feasible(), "{what}");
                common::assert_stacks_alternate(&what, p);
            }
        }
    }
}

#[test]
fn the_side_rule_of_the_check_agrees_with_the_geometry_on_random_cuts() {
    // Random cuts of both colours on both sides make patches of every shape: stacks, folds,
    // wraps, branches. Whatever the check says about the strips' sides, the geometry says too.
    let mut meshes = vec![("D8 with four holes".to_string(), d8_mesh())];
    for name in ["wave_cablenet.obj", "complete01_8xd6.obj", "evolute_tube.obj", "gnet1_annulus.obj"] {
        if let Some(path) = common::sdq_file(name) {
            meshes.push((name.to_string(), Arc::new(common::load(&path).unwrap())));
        }
    }
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut folds, mut agreed) = (0, 0);
    for (name, mesh) in &meshes {
        for round in 0..60 {
            let share = [5, 10, 20, 40][round % 4];
            // Each edge cut on one side at most, so no shared edges crowd the report.
            let mut cuts = [Vec::new(), Vec::new()];
            for e in 0..mesh.num_edges() as u32 {
                let r = random();
                if r % 100 < share {
                    cuts[(r >> 32) as usize % 2].push(e);
                }
            }
            let p = Partition::from_cuts(mesh, cuts).unwrap();
            let report = check_feasibility(&p, 3);
            if report.more_problems > 0 {
                continue; // the list is cut short: a fold may be among those only counted
            }
            let by_rule = report.problems.iter().any(|pr| {
                let text = pr.to_string();
                text.contains("folds back") || text.contains("on both of its sides")
            });
            let by_geometry = common::stacks_alternate(&p).is_err();
            assert_eq!(by_rule, by_geometry, "{name}, round {round}: {:?}", common::stacks_alternate(&p));
            folds += by_rule as usize;
            agreed += 1;
        }
    }
    assert!(folds > 0, "no random partition folded: the comparison saw only stacks ({agreed} partitions)");
    assert!(agreed >= 80, "only {agreed} partitions compared");
}
