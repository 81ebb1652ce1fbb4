//! Specifications of cut tracing, patch derivation and print order on tiny meshes built by hand,
//! where every expected cut can be counted on one's fingers: a grid, rows of different lengths,
//! a notched sheet, a ring, a six- and an eight-quad star (one D6, one D8) and a folded grid
//! (one D2).

mod common;

use std::collections::HashMap;
use std::sync::Arc;

use glam::DVec3;
use shellflow_nodes::mesh::{BuildOptions, Family, RawMesh, SdqMesh, UChoice};
use shellflow_nodes::partition::{
    check_feasibility, topological_cut, Partition, PartitionError, ProblemKind, SeamReason, TopoOptions,
};

fn build(raw: RawMesh) -> Arc<SdqMesh> {
    Arc::new(SdqMesh::build(raw, &BuildOptions { u: UChoice::First }).unwrap())
}

fn topo(mesh: &Arc<SdqMesh>, d_q: u32) -> Partition {
    let p = topological_cut(mesh, &TopoOptions { d_q, ..Default::default() }).unwrap();
    let report = check_feasibility(&p, d_q);
    assert!(report.is_feasible(), "{:?}", report.problems);
    p
}

/// Unit quads at the given integer cells `(i, j)` of the plane, counter-clockwise from +z.
fn cells(cells: &[(i32, i32)]) -> RawMesh {
    let mut index: HashMap<(i32, i32), u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut id = |i: i32, j: i32| {
        *index.entry((i, j)).or_insert_with(|| {
            positions.push(DVec3::new(i as f64, j as f64, 0.0));
            positions.len() as u32 - 1
        })
    };
    let faces = cells.iter().map(|&(i, j)| vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]).collect();
    RawMesh { positions, faces }
}

/// Rows stacked upwards, row `j` made of `lengths[j]` quads from `x = 0`.
fn rows(lengths: &[i32]) -> RawMesh {
    let all: Vec<(i32, i32)> =
        lengths.iter().enumerate().flat_map(|(j, &n)| (0..n).map(move |i| (i, j as i32))).collect();
    cells(&all)
}

/// `n` quads around a centre vertex (valence n, interior), each with a rim vertex: a D6 for
/// n = 6, a D8 for n = 8.
fn star(n: u32) -> RawMesh {
    let mut positions = vec![DVec3::ZERO];
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let b = a + std::f64::consts::PI / n as f64;
        positions.push(DVec3::new(a.cos(), a.sin(), 0.0));
        positions.push(DVec3::new(2.0 * b.cos(), 2.0 * b.sin(), 0.0));
    }
    let spoke = |k: u32| 1 + 2 * (k % n);
    let faces = (0..n).map(|k| vec![0, spoke(k), spoke(k) + 1, spoke(k + 1)]).collect();
    RawMesh { positions, faces }
}

/// A grid of `2n × n` quads on the half-plane `j ≥ 0`, its bottom edge folded onto itself
/// (vertex `(i, 0)` glued to `(−i, 0)`), embedded by `w = ζ²`: vertex `(0, 0)` becomes a D2
/// (valence 2) with both separatrices `n` edges long — the fold and the line `i = 0`.
fn folded(n: i32) -> RawMesh {
    let mut index: HashMap<(i32, i32), u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut id = |i: i32, j: i32| {
        let key = if j == 0 { (i.abs(), 0) } else { (i, j) };
        *index.entry(key).or_insert_with(|| {
            let (x, y) = (i as f64, j as f64);
            positions.push(DVec3::new(x * x - y * y, 2.0 * x * y, 0.0));
            positions.len() as u32 - 1
        })
    };
    let mut faces = Vec::new();
    for j in 0..n {
        for i in -n..n {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    RawMesh { positions, faces }
}

fn strip_lengths(p: &Partition, family: Family, patch: usize) -> Vec<usize> {
    p.side(family).patches[patch].strips.iter().map(|s| s.faces.len()).collect()
}

#[test]
fn a_grid_without_singularities_is_one_patch_of_stacked_rows_and_columns() {
    let mesh = build(common::grid(5, 3));
    let p = topo(&mesh, 3);
    assert_eq!(p.patch_counts(), [1, 1]);
    assert!(p.sides.iter().all(|s| s.cut.is_empty()));
    // U strips run along +x (the first face's first edge): 3 rows of 5; V: 5 columns of 3.
    assert_eq!(strip_lengths(&p, Family::U, 0), [5, 5, 5]);
    assert_eq!(strip_lengths(&p, Family::V, 0), [3; 5]);
    // Rows print bottom to top, starting with the lowest strip number: row 0 = faces 0..5.
    assert_eq!(p.side(Family::U).patches[0].strips[0].faces, [0, 1, 2, 3, 4]);
    assert_eq!(p.side(Family::U).patches[0].strips[2].faces, [10, 11, 12, 13, 14]);
    assert!(p.sides.iter().all(|s| s.unsupported_faces() == 0));
}

#[test]
fn the_first_printed_strip_is_at_the_end_that_leaves_fewer_faces_unsupported() {
    // Rows 2, 4: printing the short row first leaves 2 faces of the long one on air.
    for lengths in [[2, 4], [4, 2]] {
        let p = topo(&build(rows(&lengths)), 3);
        let u = &p.side(Family::U).patches[0];
        assert_eq!(u.strips[0].faces.len(), 4, "{lengths:?}");
        assert!(u.unsupported.is_empty());
    }
    // Rows 4, 4, 2: columns are 3, 3, 2, 2 high; from the left nothing hangs.
    let p = topo(&build(rows(&[4, 4, 2])), 3);
    assert_eq!(strip_lengths(&p, Family::U, 0), [4, 4, 2]);
    assert_eq!(strip_lengths(&p, Family::V, 0), [3, 3, 2, 2]);
    // Rows 2, 4, 2: either end leaves 2 faces of the middle row unsupported; a tie on the
    // count and on the first strip's length keeps the lower strip number first (row 0).
    let p = topo(&build(rows(&[2, 4, 2])), 3);
    let u = &p.side(Family::U).patches[0];
    assert_eq!(u.unsupported.len(), 2);
    assert_eq!(u.strips[0].faces, [0, 1]);
    let report = check_feasibility(&p, 3);
    assert_eq!(report.unsupported_count(Family::U), 2);
}

/// A quarter annulus of `rings` rings of `n` quads each, ring `j` between radii `1 + j` and
/// `2 + j`, listed from the outermost ring in: the strips along the rings are concentric arcs,
/// all of `n` faces, longer outwards.
fn arcs(rings: i32, n: i32) -> RawMesh {
    let mut positions = Vec::new();
    for j in 0..=rings {
        for i in 0..=n {
            let a = std::f64::consts::FRAC_PI_2 * i as f64 / n as f64;
            let r = 1.0 + j as f64;
            positions.push(DVec3::new(r * a.cos(), r * a.sin(), 0.0));
        }
    }
    let id = |i: i32, j: i32| (j * (n + 1) + i) as u32;
    let faces = (0..rings)
        .rev()
        .flat_map(|j| (0..n).map(move |i| vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]));
    RawMesh { positions, faces: faces.collect() }
}

#[test]
fn a_stack_of_arcs_prints_from_the_innermost_so_that_its_layers_lengthen_as_they_rise() {
    // Either end leaves nothing unsupported; printing the outer arc first would stack ever
    // shorter layers, their print directions converging over the print (the tool body would
    // lean into what it has laid), so the shorter end goes first.
    let mesh = build(arcs(4, 6));
    let p = topo(&mesh, 3);
    let u = &p.side(Family::U).patches[0];
    assert_eq!(strip_lengths(&p, Family::U, 0), [6; 4]);
    assert!(u.unsupported.is_empty());
    let radius = |faces: &[u32]| mesh.face_centroid(faces[0]).length();
    let radii: Vec<f64> = u.strips.iter().map(|s| radius(&s.faces)).collect();
    assert!(radii.windows(2).all(|w| w[0] < w[1]), "rings print inside out: {radii:?}");
}

#[test]
fn a_branching_stack_is_split_by_seams_along_the_cheapest_shared_runs() {
    // A row of 7 with three arms standing on it: 2 × 2 on the left, one quad in the middle,
    // 2 wide × 3 high on the right. The row has three neighbouring strips on side U, all on its
    // upper side. A stack keeps one of them there (two would fold the stack back: one arm
    // printed down onto the row, the other up from it), so two arms are cut off, the middle one
    // (one shared edge) and one of the two wide ones (two).
    let mut c: Vec<(i32, i32)> = (0..7).map(|i| (i, 0)).collect();
    c.extend([(0, 1), (1, 1), (0, 2), (1, 2), (3, 1), (5, 1), (6, 1), (5, 2), (6, 2), (5, 3), (6, 3)]);
    let mesh = build(cells(&c));
    let p = topo(&mesh, 3);
    common::assert_stacks_alternate("a row with three arms", &p);
    let u = p.side(Family::U);
    assert_eq!(u.seams.len(), 2);
    assert!(u.seams.iter().all(|s| s.reason == SeamReason::Branch));
    let mut cut: Vec<usize> = u.seams.iter().map(|s| s.edges.len()).collect();
    cut.sort_unstable();
    assert_eq!(cut, [1, 2]);
    assert_eq!(u.patches.len(), 3);
    let middle = 7 + 4; // the face of cell (3, 1)
    assert_eq!(u.patches[u.face_patch[middle] as usize].faces, [middle as u32]);
    // Side V: columns 3, 3, 1, 2, 1, 4, 4 high stack left to right: no seam.
    assert!(p.side(Family::V).seams.is_empty());
    assert_eq!(p.side(Family::V).patches.len(), 1);
}

#[test]
fn a_ring_of_quads_is_a_vase_on_one_side_and_gets_one_seam_on_the_other() {
    let mesh = build(common::ring(8));
    let p = topo(&mesh, 3);
    assert_eq!(p.patch_counts(), [1, 1]);
    let u = &p.side(Family::U).patches[0];
    assert!(u.strips.len() == 1 && u.strips[0].closed && u.strips[0].faces.len() == 8);
    // Side V: eight one-face strips around the ring, a cycle: one seam of one edge opens it.
    let v = p.side(Family::V);
    assert_eq!(v.seams.len(), 1);
    assert_eq!(v.seams[0].reason, SeamReason::Cycle);
    assert_eq!(v.cut.len(), 1);
    assert_eq!(v.patches[0].strips.len(), 8);

    // Opening closed strips cuts one rung of the ring, not the other side's seam.
    let opts = TopoOptions { cut_closed_strips: true, ..Default::default() };
    let q = topological_cut(&mesh, &opts).unwrap();
    assert!(check_feasibility(&q, 3).is_feasible());
    let u = q.side(Family::U);
    assert_eq!(u.cut.len(), 1);
    assert_ne!(u.cut, q.side(Family::V).cut);
    assert!(!u.patches[0].strips[0].closed);
    assert_eq!(u.seams[0].reason, SeamReason::ClosedStrip);
}

#[test]
fn a_d6_star_is_cut_along_three_spokes_on_each_side_transversally() {
    for (n, patches) in [(6u32, 3usize), (8, 4)] {
        let mesh = build(star(n));
        let p = topo(&mesh, 3);
        assert_eq!(p.patch_counts(), [patches, patches], "valence {n}");
        for family in Family::BOTH {
            let side = p.side(family);
            // Every spoke of the side's colour, and only those.
            assert_eq!(side.cut.len(), n as usize / 2);
            assert!(side.cut.iter().all(|&e| mesh.edge_family[e as usize] == family));
            assert!(side.patches.iter().all(|patch| patch.faces.len() == 2 && patch.strips.len() == 1));
        }
        assert!(p.shared_edges.is_empty());
    }
}

#[test]
fn a_folded_d2_gets_its_separatrix_a_d_q_stub_and_a_perpendicular_cut_on_each_side() {
    let n = 6;
    let mesh = build(folded(n));
    assert_eq!(mesh.singularities.len(), 1);
    assert_eq!(mesh.singularities[0].valence, 2);
    for d_q in 1..n as u32 {
        let p = topo(&mesh, d_q);
        assert_eq!(p.patch_counts(), [3, 3], "d_q = {d_q}");
        let o = &p.d2_overlaps[0];
        assert_eq!(o.per_separatrix, [d_q, d_q]);
        assert_eq!(p.shared_edges.len() as u32, 2 * d_q);
        for family in Family::BOTH {
            let side = p.side(family);
            let own = side.cut.iter().filter(|&&e| mesh.edge_family[e as usize] == family).count() as u32;
            let across = side.cut.len() as u32 - own;
            // Across: the stub. Own colour: the separatrix (n) and C through q (2n edges: n on
            // each sheet of the fold, from q's row to the boundary).
            assert_eq!(across, d_q, "{family:?}, d_q = {d_q}");
            assert_eq!(own, n as u32 + 2 * n as u32, "{family:?}, d_q = {d_q}");
            // Beside the stub, two stacks of d_q strips (one per sheet); around, the n − d_q
            // strips that turn around the D2 region, whole.
            let mut sizes: Vec<usize> = side.patches.iter().map(|p| p.strips.len()).collect();
            sizes.sort_unstable();
            let mut expected = vec![d_q as usize, d_q as usize, (n as u32 - d_q) as usize];
            expected.sort_unstable();
            assert_eq!(sizes, expected, "{family:?}, d_q = {d_q}");
        }
    }
    // With the stub as long as the separatrix there is no C_U: two quadrants per side.
    let p = topo(&mesh, n as u32);
    assert_eq!(p.patch_counts(), [2, 2]);
    assert_eq!(p.d2_overlaps[0].per_separatrix, [n as u32; 2]);
}

#[test]
fn the_check_finds_a_self_adjacent_strip_and_an_uncut_singularity() {
    // No cuts at all on the folded D2: the strip along the fold touches itself.
    let mesh = build(folded(3));
    let p = Partition::from_cuts(&mesh, [Vec::new(), Vec::new()]).unwrap();
    let report = check_feasibility(&p, 3);
    let kinds: Vec<&ProblemKind> = report.problems.iter().map(|pr| &pr.kind).collect();
    assert!(kinds.iter().any(|k| matches!(k, ProblemKind::SelfAdjacent { .. })), "{kinds:?}");
    let d2 = mesh.singularities[0].vertex;
    assert!(kinds
        .iter()
        .any(|k| matches!(k, ProblemKind::SingularityNotCut { vertex, valence: 2, .. } if *vertex == d2)));
    // Problems read as sentences naming the side and the patch.
    let text = report.first_problem().unwrap().to_string();
    assert!(text.starts_with("side "), "{text}");
}

#[test]
fn the_check_finds_a_cyclic_stack_and_edges_shared_away_from_a_d2() {
    // A ring with no cuts: the V strips close a cycle.
    let mesh = build(common::ring(6));
    let p = Partition::from_cuts(&mesh, [Vec::new(), Vec::new()]).unwrap();
    let report = check_feasibility(&p, 3);
    assert!(report.problems.iter().any(|pr| pr.side == Some(Family::V)
        && matches!(pr.kind, ProblemKind::NotAStack { .. } | ProblemKind::GapInStack { .. })));
    // The same edge cut on both sides of a grid, with no D2 anywhere.
    let mesh = build(common::grid(3, 3));
    let e = mesh.edge_between(1, 5).unwrap();
    let p = Partition::from_cuts(&mesh, [vec![e], vec![e]]).unwrap();
    assert_eq!(p.shared_edges, [e]);
    let report = check_feasibility(&p, 3);
    assert!(report.problems.iter().any(|pr| pr.kind == ProblemKind::SharedEdge { edge: e }));
}

#[test]
fn from_cuts_splits_patches_at_cut_lines_and_strips_at_cut_rungs() {
    let mesh = build(common::grid(4, 4));
    // The horizontal line y = 2 (U-coloured edges) cut on side U: two patches of two rows.
    let line: Vec<u32> = (0..4).map(|i| mesh.edge_between(10 + i, 11 + i).unwrap()).collect();
    assert!(line.iter().all(|&e| mesh.edge_family[e as usize] == Family::U));
    let p = Partition::from_cuts(&mesh, [line.clone(), Vec::new()]).unwrap();
    assert_eq!(p.side(Family::U).patches.len(), 2);
    assert!(p.side(Family::U).patches.iter().all(|patch| patch.strips.len() == 2));
    // The same line cut on side V crosses the V strips (columns): every column is split into
    // two strips, and the halves make two patches.
    let p = Partition::from_cuts(&mesh, [Vec::new(), line.clone()]).unwrap();
    let v = p.side(Family::V);
    assert_eq!(v.patches.len(), 2);
    assert!(v.patches.iter().all(|patch| patch.strips.len() == 4 && patch.strips.iter().all(|s| s.faces.len() == 2)));
    assert!(check_feasibility(&p, 3).is_feasible());
    // Half a line separates nothing: one patch, still a simple stack.
    let p = Partition::from_cuts(&mesh, [line[..2].to_vec(), Vec::new()]).unwrap();
    assert_eq!(p.side(Family::U).patches.len(), 1);
    assert!(check_feasibility(&p, 3).is_feasible());
    // Edges that do not exist are refused.
    let err = Partition::from_cuts(&mesh, [vec![10_000], Vec::new()]).unwrap_err();
    assert_eq!(err, PartitionError::EdgeOutOfRange { side: Family::U, edge: 10_000, edges: mesh.num_edges() });
}

#[test]
fn added_cuts_keep_the_topological_records() {
    let mesh = build(folded(6));
    let p = topo(&mesh, 2);
    // Cut the big patch of side U once more along one of its own-colour edge lines.
    let u = p.side(Family::U);
    let big = u.patches.iter().max_by_key(|patch| patch.faces.len()).unwrap();
    let strip = &big.strips[big.strips.len() / 2];
    let f = strip.faces[0];
    let he = (0..4).map(|k| 4 * f + k).find(|&h| mesh.edge_family[mesh.edge(h) as usize] == Family::U).unwrap();
    let q = p.with_added_cuts([&[mesh.edge(he)], &[]]).unwrap();
    assert_eq!(q.d2_overlaps, p.d2_overlaps);
    assert_eq!(q.side(Family::U).cut.len(), u.cut.len() + 1);
    assert_eq!(q.side(Family::V), p.side(Family::V));
    assert!(check_feasibility(&q, 2).is_feasible());
}

#[test]
fn the_check_judges_tampered_partitions_without_panicking() {
    let mesh = build(common::grid(4, 3));
    let good = topo(&mesh, 3);
    let kinds =
        |p: &Partition| -> Vec<ProblemKind> { check_feasibility(p, 3).problems.into_iter().map(|x| x.kind).collect() };

    // Strips out of print order: row 0, row 2, row 1.
    let mut p = good.clone();
    p.sides[0].patches[0].strips.swap(1, 2);
    assert!(kinds(&p).iter().any(|k| matches!(k, ProblemKind::NotAStack { .. })), "{:?}", kinds(&p));

    // An empty strip, a face listed twice, a face in no patch.
    let mut p = good.clone();
    p.sides[0].patches[0].strips.push(shellflow_nodes::partition::PatchStrip { faces: Vec::new(), closed: false });
    assert!(kinds(&p).contains(&ProblemKind::EmptyStrip { strip: 3 }));
    let mut p = good.clone();
    p.sides[1].patches[0].faces.push(0);
    assert!(kinds(&p).contains(&ProblemKind::FaceNotInOnePatch { face: 0, count: 2 }));
    let mut p = good.clone();
    p.sides[1].patches[0].faces.retain(|&f| f != 5);
    assert!(kinds(&p).contains(&ProblemKind::FaceNotInOnePatch { face: 5, count: 0 }));

    // A strip that skips a face, and wrong unsupported faces.
    let mut p = good.clone();
    p.sides[0].patches[0].strips[0].faces.remove(1);
    p.sides[0].patches[0].strips[1].faces.push(1);
    assert!(kinds(&p).iter().any(|k| matches!(k, ProblemKind::StripBroken { .. })));
    let mut p = good.clone();
    p.sides[0].patches[0].unsupported.push(7);
    assert!(kinds(&p).iter().any(|k| matches!(k, ProblemKind::UnsupportedMismatch { .. })));

    // A cut list that is not sorted, and a cut that names no edge.
    let mut p = good.clone();
    p.sides[0].cut = vec![3, 1];
    assert!(kinds(&p).contains(&ProblemKind::BadCutList { edge: 1 }));
    let mut p = good;
    p.sides[1].cut = vec![9_999];
    assert!(kinds(&p).contains(&ProblemKind::BadCutList { edge: 9_999 }));
}
