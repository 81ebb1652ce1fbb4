//! Specifications of the size and angle cuts on the cases where the answer is known: a flat bar
//! longer than the box, a half-cylinder turning through 180°, the Enneper D6 surface, blocked
//! patches, and bad options.

mod geometric_support;

use geometric_support as gs;
use shellflow_nodes::geometric::{angle_cut, size_cut, AngleOptions, GeometricError, SizeOptions, Strategy};

#[test]
fn a_flat_bar_of_2000_mm_splits_along_its_length_into_4_pieces_on_one_side_and_at_most_5_on_the_other() {
    let Some(path) = gs::data_file("bar2d_flat.off") else { return };
    let topo = gs::topo(gs::load_fit(&path, 2000.0));
    assert_eq!(topo.patch_counts(), [1, 1]);
    for strategy in [Strategy::Paper, Strategy::Greedy] {
        let (p, r) = size_cut(&topo, &gs::size_opts(500.0, strategy)).unwrap();
        gs::assert_constraints("bar2d", &topo, &p, r.d_q_factor, 500.0, None);
        let mut pieces = r.pieces;
        pieces.sort_unstable();
        eprintln!("bar2d 2000 mm, {strategy:?}: pieces {:?}, cuts {:?}, extents {:?}", r.pieces, r.cuts, r.patches);
        assert_eq!(pieces[0], 4, "{strategy:?}: one side in ⌈2000/500⌉ = 4 pieces");
        assert!(pieces[1] <= 5, "{strategy:?}: the other side in at most 5 pieces, got {}", pieces[1]);
        assert!(r.refinements.is_empty());
    }
}

#[test]
fn a_half_cylinder_bent_through_180_degrees_comes_out_with_every_piece_within_90_degrees() {
    let topo = gs::topo(gs::build_fit(gs::generated("half_cylinder"), 300.0));
    let before = shellflow_nodes::geometric::measure_partition(&topo);
    let a_in: Vec<f64> = before.iter().map(|s| s.iter().map(|m| m.angle_variation_deg).fold(0.0, f64::max)).collect();
    eprintln!("half-cylinder: topological patches {:?}, A_max per side {a_in:?}", topo.patch_counts());
    // One side prints along the arcs (T along the axis: no turn), the other along the axis (T
    // turns with the arc: 23 steps of 7.5°).
    assert!(a_in[0] < 1e-6 || a_in[1] < 1e-6);
    assert!(a_in.iter().any(|&a| (a - 172.5).abs() < 1e-6), "{a_in:?}");
    let mut pieces = Vec::new();
    for strategy in [Strategy::Paper, Strategy::Greedy] {
        let (p, r) = angle_cut(&topo, &AngleOptions { gamma_deg: 90.0, strategy, ..Default::default() }).unwrap();
        gs::assert_constraints("half-cylinder", &topo, &p, r.d_q_factor, 500.0, Some(90.0));
        eprintln!(
            "half-cylinder γ 90°, {strategy:?}: pieces {:?}, cuts {:?}, A_max {:?}",
            r.pieces, r.cuts, r.max_angle_variation_deg
        );
        pieces.push(r.pieces);
    }
    let turning = if a_in[0] > a_in[1] { 0 } else { 1 };
    assert_eq!(pieces[0][turning], 3, "the paper's rule: k = ⌈172.5/90⌉ = 2 cuts, 3 pieces");
    assert_eq!(pieces[1][turning], 2, "greedy: one cut in the middle, 2 pieces of 82.5°");
    assert_eq!(pieces[0][1 - turning], 1);
}

/// The Enneper D6 surface of the SDQ authors' data at 300 mm (when the shared folder has it),
/// and the generator's.
fn enneper_meshes() -> Vec<(String, shellflow_nodes::mesh::SdqMesh)> {
    let mut out = Vec::new();
    if let Some(p) = gs::data_file("enneper_d6.obj") {
        out.push(("enneper_d6.obj".to_string(), gs::load_fit(&p, 300.0)));
    }
    out.push(("enneper generator (order 2)".to_string(), gs::build_fit(gs::generated("enneper_d6"), 300.0)));
    out
}

#[test]
fn the_enneper_d6_surface_at_300_mm_keeps_its_3_plus_3_patches_at_120_degrees_and_splits_at_90() {
    for (name, mesh) in enneper_meshes() {
        let topo = gs::topo(mesh);
        assert_eq!(topo.patch_counts(), [3, 3], "{name}");
        let m = shellflow_nodes::geometric::measure_partition(&topo);
        let a: Vec<Vec<f64>> =
            m.iter().map(|s| s.iter().map(|x| (x.angle_variation_deg * 10.0).round() / 10.0).collect()).collect();
        eprintln!("{name}: A_max per topological patch {a:?}");
        for strategy in [Strategy::Paper, Strategy::Greedy] {
            let (p, _, r) = gs::pipeline(&topo, 500.0, 120.0, strategy);
            gs::assert_constraints(&name, &topo, &p, r.d_q_factor, 500.0, Some(120.0));
            assert_eq!(p.patch_counts(), [3, 3], "{name}, γ 120°, {strategy:?}: no cut");
            assert_eq!(r.cuts, [0, 0]);
            let (p, sr, r) = gs::pipeline(&topo, 500.0, 90.0, strategy);
            gs::assert_constraints(&name, &topo, &p, r.d_q_factor, 500.0, Some(90.0));
            assert_eq!(sr.cuts, [0, 0], "{name}: 300 mm fits the box");
            if name.ends_with(".obj") {
                // The file's patches turn by 87–97°; the generator's (radius 1, 8 × 8 quads per
                // sector) by 65°, so γ = 90° leaves those whole.
                assert!(r.pieces[0] > 3 && r.pieces[1] > 3, "{name}, γ 90°, {strategy:?}: {:?}", r.pieces);
            }
            eprintln!(
                "{name}, γ 90°, {strategy:?}: pieces U {} V {} (angle cuts {:?}), A_max {:?}",
                r.pieces[0], r.pieces[1], r.cuts, r.max_angle_variation_deg
            );
        }
    }
}

/// A row of `n` square quads of `quad_mm`, one quad wide.
fn row_of_quads(n: u32, quad_mm: f64) -> shellflow_nodes::mesh::SdqMesh {
    let mut raw = gs::common::grid(n, 1);
    raw.scale(quad_mm);
    shellflow_nodes::mesh::SdqMesh::build(raw, &Default::default()).unwrap()
}

#[test]
fn a_patch_whose_cut_lines_are_all_taken_by_the_other_side_is_refined_and_then_fits() {
    // 4 quads of 500 mm in a row: one side cuts across at 500, 1000 and 1500 mm; the other side
    // would cut between its strips on exactly these lines, so it has no free line at all.
    let topo = gs::topo(row_of_quads(4, 500.0));
    for strategy in [Strategy::Paper, Strategy::Greedy] {
        let (p, r) = size_cut(&topo, &gs::size_opts(500.0, strategy)).unwrap();
        gs::assert_constraints("row of 4", &topo, &p, r.d_q_factor, 500.0, None);
        eprintln!("row of 4 quads, {strategy:?}: pieces {:?}, refinements {:?}", r.pieces, r.refinements);
        assert_eq!(r.refinements.len(), 1, "{strategy:?}");
        assert_eq!(r.d_q_factor, 2);
        assert_eq!(p.mesh.num_faces(), 16);
        assert!(r.refinements[0].reason.contains("cut on the other side"), "{}", r.refinements[0].reason);
        let mut pieces = r.pieces;
        pieces.sort_unstable();
        assert_eq!(pieces, [4, 5]);
    }
}

#[test]
fn without_refinement_a_blocked_patch_fails_naming_the_patch_and_the_bound() {
    let topo = gs::topo(row_of_quads(4, 500.0));
    let opts = SizeOptions { refine_when_blocked: false, ..gs::size_opts(500.0, Strategy::Paper) };
    match size_cut(&topo, &opts) {
        Err(e @ GeometricError::SizeBlocked { .. }) => {
            let GeometricError::SizeBlocked { extent_mm, bound_mm, input_patch, .. } = &e else { unreachable!() };
            assert!(*extent_mm > 1000.0 && *bound_mm == 500.0 && *input_patch == 0, "{e}");
            let msg = e.to_string();
            eprintln!("{msg}");
            assert!(msg.contains("lowest face") && msg.contains("500.0 mm") && msg.contains("other side"), "{msg}");
        }
        other => panic!("expected SizeBlocked, got {other:?}"),
    }
}

#[test]
fn a_single_quad_wider_than_the_box_is_refined_or_reported() {
    let topo = gs::topo(row_of_quads(1, 800.0));
    let (p, r) = size_cut(&topo, &gs::size_opts(500.0, Strategy::Paper)).unwrap();
    gs::assert_constraints("one quad", &topo, &p, r.d_q_factor, 500.0, None);
    // One refinement gives 2 × 2 quads of 400 mm; both sides then want the middle lines, so
    // the second side needs a second refinement.
    eprintln!("one 800 mm quad: pieces {:?}, refinements {:?}", r.pieces, r.refinements);
    assert_eq!(r.refinements.len(), 2);
    let opts = SizeOptions { refine_when_blocked: false, ..gs::size_opts(500.0, Strategy::Paper) };
    let e = size_cut(&topo, &opts).unwrap_err();
    eprintln!("{e}");
    assert!(matches!(e, GeometricError::SizeBlocked { .. }) && e.to_string().contains("one quad"), "{e}");
    // A box too small for any number of refinements allowed: fails, does not loop.
    let opts = SizeOptions { max_refinements: 2, ..gs::size_opts(50.0, Strategy::Greedy) };
    let e = size_cut(&topo, &opts).unwrap_err();
    assert!(e.to_string().contains("after 2 refinements"), "{e}");
}

#[test]
fn bad_options_are_refused_with_the_option_named() {
    let topo = gs::topo(row_of_quads(2, 100.0));
    for b in [[0.0, 500.0, 500.0], [f64::NAN, 1.0, 1.0], [-1.0, 2.0, 3.0]] {
        let e = size_cut(&topo, &SizeOptions { box_mm: b, ..Default::default() }).unwrap_err();
        assert!(matches!(e, GeometricError::BadOption { option: "box_mm", .. }), "{e}");
    }
    for g in [0.0, -10.0, f64::INFINITY] {
        let e = angle_cut(&topo, &AngleOptions { gamma_deg: g, ..Default::default() }).unwrap_err();
        assert!(matches!(e, GeometricError::BadOption { option: "gamma_deg", .. }), "{e}");
    }
    let e = size_cut(&topo, &SizeOptions { max_rounds: 0, ..Default::default() }).unwrap_err();
    assert!(matches!(e, GeometricError::BadOption { option: "max_rounds", .. }), "{e}");
}

#[test]
fn the_rounds_are_bounded() {
    let Some(path) = gs::data_file("bar2d_flat.off") else { return };
    let topo = gs::topo(gs::load_fit(&path, 2000.0));
    // Side V's first shifted cut leaves a piece too long, which takes a second round.
    let opts = SizeOptions { max_rounds: 1, ..gs::size_opts(500.0, Strategy::Paper) };
    let e = size_cut(&topo, &opts).unwrap_err();
    assert!(matches!(e, GeometricError::NotConverged { rounds: 1, .. }), "{e}");
}

#[test]
fn a_crease_sharper_than_gamma_on_a_line_the_other_side_has_cut_fails_without_refining() {
    // A flat 20 × 4 grid folded by 100° along its middle rung line: the side whose print
    // direction crosses the fold sees one step of 100° there. Give the other side a cut along
    // exactly that line (as a size cut across its strips would be).
    let (nx, ny) = (20u32, 4u32);
    let mut raw = gs::common::grid(nx, ny);
    let fold = 100f64.to_radians();
    for p in &mut raw.positions {
        let x = (p.x - 10.0) * 50.0;
        let (y, z) = (p.y * 50.0, 0.0);
        *p = if x <= 0.0 { glam::DVec3::new(x, y, z) } else { glam::DVec3::new(x * fold.cos(), y, x * fold.sin()) };
    }
    let mesh = std::sync::Arc::new(shellflow_nodes::mesh::SdqMesh::build(raw, &Default::default()).unwrap());
    let fold_edges: Vec<u32> = (0..mesh.num_edges() as u32)
        .filter(|&e| mesh.edges[e as usize].iter().all(|&v| mesh.positions[v as usize].x.abs() < 1e-9))
        .collect();
    assert_eq!(fold_edges.len(), ny as usize);
    let family = mesh.edge_family[fold_edges[0] as usize];
    // The side printing across the fold is the one of the fold edges' colour; the other side
    // cuts them.
    let mut cuts = [Vec::new(), Vec::new()];
    cuts[family.other().index()] = fold_edges.clone();
    let p = shellflow_nodes::partition::Partition::from_cuts(&mesh, cuts).unwrap();
    let e = angle_cut(&p, &AngleOptions { gamma_deg: 90.0, ..Default::default() }).unwrap_err();
    eprintln!("{e}");
    match &e {
        GeometricError::AngleBlocked { side, refinements, a_max_deg, .. } => {
            assert_eq!(*side, family);
            assert_eq!(*refinements, 0, "refining cannot remove a crease");
            assert!((a_max_deg - 100.0).abs() < 1e-6);
        }
        other => panic!("expected AngleBlocked, got {other:?}"),
    }
    assert!(e.to_string().contains("single step of 100.0°"), "{e}");
    // Without the other side's cut, greedy cuts the crease exactly there (2 flat pieces); the
    // paper's 2 equidistant cuts miss it and need another round.
    let p = shellflow_nodes::partition::Partition::from_cuts(&mesh, [Vec::new(), Vec::new()]).unwrap();
    for strategy in [Strategy::Paper, Strategy::Greedy] {
        let opts = AngleOptions { gamma_deg: 90.0, strategy, box_mm: None, ..Default::default() };
        let (q, r) = angle_cut(&p, &opts).unwrap();
        eprintln!("folded bar, {strategy:?}: pieces {:?}, A_max {:?}", r.pieces, r.max_angle_variation_deg);
        assert!(fold_edges.iter().all(|e| q.side(family).is_cut(*e)), "{strategy:?}");
        assert!(r.max_angle_variation_deg[family.index()] < 1e-6);
        if strategy == Strategy::Greedy {
            assert_eq!(r.pieces[family.index()], 2);
        }
    }
}

#[test]
fn a_refined_partition_keeps_the_d2_overlap_the_same_length_in_millimetres() {
    // The ellipsoid's D2 patch at 2,000 mm with a 150 mm box needs more lines than it has.
    let topo = gs::topo(gs::build_fit(gs::generated("ellipsoid_d2"), 2000.0));
    assert_eq!(topo.d2_overlaps.len(), 1);
    let overlap: usize = topo.d2_overlaps[0].shared_edges.len();
    let (p, r) = size_cut(&topo, &gs::size_opts(150.0, Strategy::Paper)).unwrap();
    eprintln!("ellipsoid at 2,000 mm, box 150 mm: pieces {:?}, refinements {}", r.pieces, r.refinements.len());
    assert!(!r.refinements.is_empty());
    let f = r.d_q_factor as usize;
    assert_eq!(p.d2_overlaps[0].shared_edges.len(), overlap * f);
    assert_eq!(p.shared_edges.len(), topo.shared_edges.len() * f);
    gs::assert_constraints("ellipsoid refined", &topo, &p, r.d_q_factor, 150.0, None);
    // The new vertices are numbered after the file's.
    assert!(p
        .mesh
        .vertex_source
        .iter()
        .enumerate()
        .all(|(v, &s)| v < topo.mesh.num_vertices() || s as usize >= topo.mesh.source_vertices));
}

#[test]
fn the_reports_carry_what_stats_json_needs() {
    let topo = gs::topo(gs::build_fit(gs::generated("half_cylinder"), 1200.0));
    let (sized, sr) = size_cut(&topo, &gs::size_opts(500.0, Strategy::Greedy)).unwrap();
    let (p, ar) = angle_cut(&sized, &gs::angle_opts(90.0, 500.0, Strategy::Greedy)).unwrap();
    for (k, side) in ar.patches.iter().enumerate() {
        assert_eq!(side.len(), p.sides[k].patches.len());
        for (m, patch) in side.iter().zip(&p.sides[k].patches) {
            assert_eq!(m.faces, patch.faces.len());
            assert_eq!(m.strips, patch.strips.len());
            assert!(m.extents_mm[0] >= m.extents_mm[1] && m.extents_mm[1] >= m.extents_mm[2]);
        }
        let a = side.iter().map(|m| m.angle_variation_deg).fold(0.0, f64::max);
        assert_eq!(a, ar.max_angle_variation_deg[k]);
    }
    let largest = ar.patches.iter().flatten().map(|m| m.extents_mm[0]).fold(0.0, f64::max);
    assert_eq!(largest, ar.largest_extent_mm);
    assert!(largest <= 500.0 * (1.0 + 1e-6));
    assert_eq!(sr.pieces, sized.patch_counts());
    assert!(sr.paper_pieces.is_some(), "greedy also reports the paper rule's count");
    let stats = serde_json::json!({
        "geometric_cuts": {"size": sr.cuts[0] + sr.cuts[1], "angle": ar.cuts[0] + ar.cuts[1] + ar.size_recuts[0] + ar.size_recuts[1]},
        "max_angle_variation_deg": {"U": ar.max_angle_variation_deg[0], "V": ar.max_angle_variation_deg[1]},
        "largest_piece_extent_mm": ar.largest_extent_mm,
    });
    eprintln!("{stats}");
    // Reports serialize.
    serde_json::to_string(&sr).unwrap();
    serde_json::to_string(&ar).unwrap();
}
