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
