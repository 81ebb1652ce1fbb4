//! Specifications of the fabrication stages (paths, offset, tolerance, orient, support, ribs):
//! on every real SDQ mesh (shared data when present, the project's MIT copies, each fitted to
//! 300 mm and cut with the topological, size and angle cuts) and on the generators, every check
//! of `fab::checks` passes; and the stages' particular promises, each on the smallest surface
//! that shows it.

mod fab_util;

use fab_util::{
    build, common, cut, enneper_d6, generated, load_fit, mesh_files, run, run_cut, run_layout, Chain, Options,
};
use glam::DVec3;
use shellflow_engine::{Data, DataType, Value};
use shellflow_nodes::fab::checks::{self, check_tolerance, check_walls};
use shellflow_nodes::fab::summary::fab_summary;
use shellflow_nodes::fab::{
    self, choose_n, layer_counts, FabError, FabricatedPieces, Layout, OffsetOptions, OrientOptions, PatchSpec,
    PathKind, PathMode, PathOptions, RibOptions, SegmentType, StripSpec, SupportOptions, ToleranceOptions, UWall,
};
use shellflow_nodes::generate::{self, HeightShape};
use shellflow_nodes::mesh::{Family, SdqMesh};
use std::sync::Arc;

/// Asserts every stored check of the final stage and the tolerance check; returns a summary line.
fn assert_all_checks(name: &str, chain: &Chain) -> String {
    let fab = &chain.fab;
    let mut unsupported = 0;
    let mut oob = (0u64, 0u64);
    let mut tilt = 0.0f64;
    for (i, p) in fab.pieces.iter().enumerate() {
        let c = &p.checks;
        let layers = c.layers.as_ref().unwrap();
        assert!(layers.ok(), "{name} piece {i}: layers {layers:?}");
        assert_eq!(layers.nonpositive_h, 0, "{name} piece {i}");
        assert!(layers.max_t_turn_deg < 90.0, "{name} piece {i}: T turns {}° between rungs", layers.max_t_turn_deg);
        unsupported += layers.unsupported;
        oob.0 += layers.out_of_bounds;
        oob.1 += layers.points;
        let walls = c.walls.as_ref().unwrap();
        assert!(walls.ok(), "{name} piece {i}: walls {walls:?}");
        let orient = c.orient.as_ref().unwrap();
        assert!(orient.ok(), "{name} piece {i}: orient {orient:?}");
        tilt = tilt.max(orient.max_tilt_deg);
        let support = c.support.as_ref().unwrap();
        assert!(support.ok(), "{name} piece {i}: support {support:?}");
        let ribs = c.ribs.as_ref().unwrap();
        assert!(ribs.ok(), "{name} piece {i}: ribs {ribs:?}");
    }
    let tol = check_tolerance(&chain.gaps);
    assert!(tol.ok(), "{name}: tolerance {tol:?}");
    let failures = checks::failures(fab);
    assert!(failures.is_empty(), "{name}: {failures:?}");
    let s = fab_summary(fab);
    format!(
        "{name:32} pieces {:2}+{:<2} time {:6.2} h  support {:4.1} %  h out of bounds {:5.1} %  unsupported {:3}  max tilt {:5.1}°  gaps {} of {} boundaries",
        s.pieces[0],
        s.pieces[1],
        s.print_time_h,
        s.support_share_pct,
        100.0 * oob.0 as f64 / oob.1.max(1) as f64,
        unsupported,
        tilt,
        tol.boundaries - tol.boundaries_without_gap,
        tol.boundaries,
    )
}

#[test]
fn every_real_mesh_and_generator_passes_every_fabrication_check() {
    let mut lines = Vec::new();
    for path in mesh_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let chain = run_cut(load_fit(&path, 300.0), 90.0, &Options::default());
        lines.push(assert_all_checks(&name, &chain));
    }
    for (name, mesh) in generated() {
        let chain = run_cut(mesh, 90.0, &Options::default());
        lines.push(assert_all_checks(name, &chain));
    }
    eprintln!("{}", lines.join("\n"));
}

#[test]
fn layer_count_keeps_every_layer_within_the_bounds_when_one_n_can() {
    let o = PathOptions { max_layer_height_mm: Some(3.0), mode: PathMode::Uniform, ..Default::default() }; // target 2, bounds [1, 3]
    assert_eq!(choose_n(&[10.0, 10.0], &o), (5, 0));
    // 4..12 mm rungs: N in [4, 4] is the only N with every h in [1, 3].
    assert_eq!(choose_n(&[4.0, 8.0, 12.0], &o), (4, 0));
    // 24 mm needs N ≥ 8, 4 mm allows N ≤ 4: no N fits, so N = 8 keeps every h ≤ 3 and the
    // 4 mm rung gets h = 0.5, below the minimum (counted).
    assert_eq!(choose_n(&[4.0, 24.0, 14.0], &o), (8, 1));
    // A strip narrower than the minimum layer: one path, counted out of bounds, h never zero.
    assert_eq!(choose_n(&[0.5, 0.6], &o), (1, 2));
}

#[test]
fn adaptive_layers_keep_every_rung_within_the_bounds_and_change_count_rarely() {
    let o = PathOptions::default(); // target 2, bounds [1, 2.5]
    assert_eq!((o.min_h(), o.max_h()), (1.0, 2.5), "the largest layer is the bead width");
    // A strip widening from 4 to 24 mm: no single N keeps [1, 2.5] (the paper's N would leave
    // 4 mm rungs at 0.4 mm or 24 mm rungs at 4 mm), per-rung counts do.
    let widening: Vec<f64> = (0..=20).map(|i| 4.0 + i as f64).collect();
    let (n, out) = layer_counts(&widening, &o);
    assert_eq!(out, 0);
    for (l, k) in widening.iter().zip(&n) {
        let h = l / *k as f64;
        assert!((1.0..=2.5).contains(&h), "{l} mm in {k} layers: h = {h}");
    }
    // The count moves one at a time and only when h leaves the band around the target.
    assert!(n.windows(2).all(|w| w[1] >= w[0] && w[1] - w[0] <= 1), "{n:?}");
    assert!(n.windows(2).filter(|w| w[1] != w[0]).count() <= 10, "{n:?}");
    // Uniform keeps the paper's one N per strip.
    let (u, _) = layer_counts(&widening, &PathOptions { mode: PathMode::Uniform, ..o });
    assert!(u.iter().all(|&k| k == u[0]));
}

#[test]
fn a_widening_strip_gets_partial_paths_that_start_inside_it_with_every_height_in_bounds() {
    // One strip, one quad wide, whose rungs grow from 6 to 18 mm: a trapezoid strip.
    let mut positions = Vec::new();
    let n = 12;
    for i in 0..=n {
        let x = 10.0 * i as f64;
        positions.push(DVec3::new(x, 0.0, 0.0));
        positions.push(DVec3::new(x, 6.0 + i as f64, 0.0));
    }
    let faces = (0..n).map(|i| vec![2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1]).collect();
    let mesh = Arc::new(build(shellflow_nodes::mesh::RawMesh { positions, faces }));
    let layout =
        Layout::from_partition(&shellflow_nodes::partition::topological_cut(&mesh, &Default::default()).unwrap());
    let set = fab::paths(&layout, &PathOptions::default()).unwrap();
    let piece = set
        .pieces
        .iter()
        .find(|p| p.strips.len() == 1 && p.strips[0].faces.len() == n as usize)
        .expect("the piece printed along the long strip");
    let walls: Vec<_> = piece.wall_paths().collect();
    let full = walls.iter().filter(|p| p.points.iter().filter(|q| q.rung.is_some()).count() == n as usize + 1).count();
    assert!(walls.len() > full, "partial paths exist: {} paths, {full} full", walls.len());
    for p in walls.iter().flat_map(|p| p.points.iter()) {
        assert!(p.h >= 1.0 - 1e-9 && p.h <= 2.5 + 1e-9, "h = {}", p.h);
    }
    let c = piece.checks.layers.as_ref().unwrap();
    assert!(c.ok() && c.out_of_bounds_length_share() == 0.0, "{c:?}");
}

/// A flat grid `nx × ny` of `size`-mm quads, as one patch per side with strips in row order.
fn grid_layout(nx: u32, ny: u32, size: f64) -> Layout {
    let raw = generate::height_field(HeightShape::Flat, nx, ny, size * nx.max(ny) as f64, 0.0).unwrap();
    let mesh = Arc::new(build(raw));
    let p = shellflow_nodes::partition::topological_cut(&mesh, &Default::default()).unwrap();
    Layout::from_partition(&p)
}

#[test]
fn on_a_flat_grid_paths_stack_by_exactly_h_along_t_and_flow_is_h_w_v() {
    let layout = grid_layout(6, 6, 10.0);
    let set = fab::paths(&layout, &PathOptions::default()).unwrap();
    assert_eq!(set.pieces.len(), 2);
    for piece in &set.pieces {
        assert_eq!(piece.strips.len(), 6);
        for s in &piece.strips {
            assert_eq!(s.n_paths, 5, "10 mm rungs at a 2 mm target");
        }
        let walls: Vec<_> = piece.wall_paths().collect();
        assert_eq!(walls.len(), 30);
        let mut prev: Option<&fab::PrintPath> = None;
        for path in &walls {
            for p in &path.points {
                assert!((p.h - 2.0).abs() < 1e-12);
                assert!((p.t.length() - 1.0).abs() < 1e-12);
                if p.segment == SegmentType::Wall {
                    assert!((p.flow - p.h * p.w * p.speed).abs() < 1e-12);
                    assert_eq!(p.speed, 15.0);
                }
                // Rests on the previous path: p − h·T is one of its points (the first path
                // rests on the strip's base side, the support's top).
                let under = p.position - p.t * p.h;
                match prev {
                    Some(q) => assert!(q.points.iter().any(|x| x.position.distance(under) < 1e-9)),
                    None => {
                        let on_boundary = (under.x.abs() - 30.0).abs() < 1e-9 || (under.y.abs() - 30.0).abs() < 1e-9;
                        assert!(under.z.abs() < 1e-9 && on_boundary, "the first path rests on the boundary side");
                    }
                }
            }
            prev = Some(path);
        }
        let c = piece.checks.layers.as_ref().unwrap();
        assert!(c.ok() && c.out_of_bounds == 0 && c.unsupported == 0, "{c:?}");
    }
}

#[test]
fn a_piece_is_one_sequence_joined_by_transitions_and_closed_strips_print_closed_paths() {
    let tube = build(generate::cylinder(60.0, 200.0, 360.0, 32, 16).unwrap());
    let chain = run(tube, &Options::default());
    let piece = chain.fab.pieces.iter().find(|p| p.side == Family::U).unwrap();
    assert!(piece.strips.iter().all(|s| s.closed), "U strips of a tube are rings");
    let mut starts = 0;
    for (k, path) in piece.paths.iter().enumerate() {
        let first = &path.points[0];
        match first.segment {
            SegmentType::Start => {
                starts += 1;
                assert_eq!(k, 0);
            }
            SegmentType::Transition => assert_eq!(path.kind, PathKind::Wall),
            SegmentType::SupportTransition => assert_ne!(path.kind, PathKind::Wall),
            // The step up to the next layer is printed: it keeps the orientation and the flow.
            SegmentType::Wall => {
                let prev = piece.paths[k - 1].points.last().unwrap();
                assert!(fab::is_layer_step(prev, first), "path {k} starts printing without a layer step");
                assert_eq!(first.flow, first.h * first.w * first.speed);
            }
            other => panic!("path {k} starts with {other:?}"),
        }
        if first.segment != SegmentType::Wall {
            assert_eq!(first.flow, 0.0, "no extrusion on a move into a path that is not a layer step");
        }
        if path.kind == PathKind::Wall {
            assert!(path.closed);
            assert_eq!(
                path.points[0].position,
                path.points.last().unwrap().position,
                "a closed path ends where it starts"
            );
        }
        // Within a strip, the transition into the next layer is one step of h along T.
        if let (Some(next), PathKind::Wall) = (piece.paths.get(k + 1), path.kind) {
            if next.strip == path.strip {
                let end = path.points.last().unwrap();
                let step = next.points[0].position - end.position;
                assert!(
                    (step.length() - next.points[0].h).abs() < 1e-6,
                    "step {} vs h {}",
                    step.length(),
                    next.points[0].h
                );
            }
        }
    }
    assert_eq!(starts, 1);
    // Open strips (a grid) print back and forth: each path starts where the previous ended.
    let set = fab::paths(&grid_layout(4, 3, 10.0), &PathOptions::default()).unwrap();
    for piece in &set.pieces {
        for w in piece.paths.windows(2) {
            if w[0].strip == w[1].strip {
                let (end, start) = (w[0].points.last().unwrap(), &w[1].points[0]);
                let gap = end.position.distance(start.position);
                assert!((gap - start.h).abs() < 1e-9, "gap {gap} vs h {}", start.h);
            }
        }
    }
}

#[test]
fn walls_are_t_minus_n_apart_with_u_in_front_unless_swapped() {
    let saddle = build(generate::height_field(HeightShape::Saddle, 12, 12, 240.0, 60.0).unwrap());
    let layout = cut(saddle, 90.0);
    let set = fab::paths(&layout, &PathOptions::default()).unwrap();
    let dirs = fab::offset_directions(&set.mesh);
    for (u_wall, sign) in [(UWall::Front, 1.0), (UWall::Back, -1.0)] {
        let o = OffsetOptions { u_wall, ..Default::default() };
        assert_eq!(o.thickness(), 10.0);
        assert_eq!(o.offset(), 3.75, "t/2 − 0.5n");
        assert_eq!(o.wall_distance(), 7.5, "t − n");
        let shells = fab::offset(&set, &o).unwrap();
        for p in &shells.pieces {
            let w = p.checks.walls.as_ref().unwrap();
            assert!(w.ok() && w.faces_compared > 0, "{w:?}");
            // Every wall vertex is the mesh vertex moved ±o along its (mitred) normal.
            let wall = p.wall.as_ref().unwrap();
            let s = if p.side == Family::U { sign } else { -sign };
            for (k, &v) in wall.mesh_vertex.iter().enumerate() {
                let d = wall.positions[k] - set.mesh.positions[v as usize];
                assert!((d - dirs[v as usize] * (s * 3.75)).length() < 1e-9);
            }
            // Paths are on their wall: h and w are the nozzle's width now.
            assert!(p.wall_paths().flat_map(|x| &x.points).all(|q| q.w == 2.5));
        }
        // The same check from outside the stage.
        let again = check_walls(&shells.mesh, &shells.pieces, &o);
        assert!(again.iter().all(|c| c.ok()));
    }
    // A wall on the wrong side is caught: check U-front walls against a U-back reading.
    let shells = fab::offset(&set, &OffsetOptions::default()).unwrap();
    let flipped =
        check_walls(&shells.mesh, &shells.pieces, &OffsetOptions { u_wall: UWall::Back, ..Default::default() });
    assert!(flipped.iter().all(|c| c.wrong_side == c.faces_compared && !c.ok()));
}

#[test]
fn tolerance_removes_strips_only_on_the_chosen_side_and_only_at_patch_boundaries() {
    let (_, mesh) = enneper_d6();
    let layout = cut(mesh, 120.0);
    let shells =
        fab::offset(&fab::paths(&layout, &PathOptions::default()).unwrap(), &OffsetOptions::default()).unwrap();
    for side in Family::BOTH {
        let gaps = fab::tolerance(&shells, &ToleranceOptions { side }).unwrap();
        let report = gaps.tolerance.as_ref().unwrap();
        assert_eq!(report.side, side);
        assert_eq!(report.boundaries, 3, "three patches around the D6 meet pairwise");
        assert!(report.skipped.is_empty());
        let c = check_tolerance(&gaps);
        assert!(c.ok(), "{c:?}");
        assert!(c.removed_faces > 0);
        for (i, (before, after)) in shells.pieces.iter().zip(&gaps.pieces).enumerate() {
            if after.side == side {
                // At most one strip (16 faces here) per boundary this piece gave a gap on.
                let gave = report.removed.iter().filter(|r| r.piece == i as u32).count();
                assert!(
                    after.removed_faces.len() <= 16 * gave,
                    "piece {i}: {} faces for {gave}",
                    after.removed_faces.len()
                );
            } else {
                assert!(after.removed_faces.is_empty());
                assert_eq!(after.paths, before.paths, "the other side is untouched");
            }
        }
        // Every face still has a wall on the other side: no hole where gaps could cross.
        assert_eq!(c.holes, 0);
    }
}

#[test]
fn oriented_pieces_stand_upright_on_the_plate_inside_the_box() {
    let (_, mesh) = enneper_d6();
    let chain = run_cut(mesh, 120.0, &Options::default());
    for p in &chain.oriented.pieces {
        let o = p.checks.orient.as_ref().unwrap();
        assert!(o.ok(), "{o:?}");
        assert!(o.up_error_deg < 1e-9);
        assert!(o.first_strip_lowest);
        assert!(o.max_tilt_deg < 90.0);
        // The transform is a rotation (orthonormal, det 1) and took the walls there.
        let r = p.transform.rotation;
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        assert!((r * r.transpose() - glam::DMat3::IDENTITY).to_cols_array().iter().all(|x| x.abs() < 1e-12));
    }
    // A small box is reported, not hidden.
    let small = OrientOptions { box_mm: [100.0; 3], ..Default::default() };
    let o = fab::orient(&chain.gaps, &small).unwrap();
    assert!(o.pieces.iter().all(|p| !p.checks.orient.as_ref().unwrap().fits_box));
}

#[test]
fn support_stands_on_the_plate_meets_the_first_path_and_prints_at_its_own_speed() {
    let (_, mesh) = enneper_d6();
    let chain = run_cut(mesh, 120.0, &Options::default());
    for p in &chain.supported.pieces {
        let c = p.checks.support.as_ref().unwrap();
        assert!(c.ok() && c.reaches_plate() && c.meets_first_path(), "{c:?}");
        assert!(c.platform_layers >= 3 && c.scaffold_layers >= 1);
        let first_wall = p.first_wall_path().unwrap();
        assert!(p.paths[..first_wall].iter().all(|x| x.kind != PathKind::Wall), "support first");
        assert!(p.paths[first_wall..].iter().all(|x| x.kind == PathKind::Wall));
        for q in p.points() {
            match q.segment {
                SegmentType::Platform | SegmentType::Scaffold | SegmentType::SupportTransition => {
                    assert_eq!(q.speed, 23.0)
                }
                SegmentType::Wall | SegmentType::Rib | SegmentType::Transition => assert_eq!(q.speed, 15.0),
                SegmentType::Start => {}
            }
            assert!(q.position.z >= -1e-9, "nothing below the plate");
        }
        let s = &p.summary;
        let share = s.support_share();
        assert!(share > 0.0 && share < 1.0);
        // Volume is Σ h·w·length over the moves.
        let mut v = 0.0;
        let mut prev: Option<DVec3> = None;
        for q in p.points() {
            if let (Some(a), true) = (prev, q.segment.extrudes()) {
                v += q.h * q.w * a.distance(q.position);
            }
            prev = Some(q.position);
        }
        assert!((v - s.total().volume_mm3).abs() < 1e-6 * v);
    }
}

#[test]
fn ribs_stand_every_four_strips_and_one_side_is_interrupted_where_the_other_crosses() {
    let (_, mesh) = enneper_d6();
    let layout = cut(mesh, 120.0);
    let chain = run_layout(layout.clone(), &Options::default()).unwrap();
    let fab = &chain.fab;
    assert!(!fab.screws.is_empty(), "the two sides' ribs cross");
    for s in &fab.screws {
        assert_eq!(fab.pieces[s.pieces[0] as usize].side, Family::U);
        assert_eq!(fab.pieces[s.pieces[1] as usize].side, Family::V);
    }
    for (i, p) in fab.pieces.iter().enumerate() {
        let c = p.checks.ribs.as_ref().unwrap();
        assert!(c.ok(), "piece {i}: {c:?}");
        assert_eq!(c.every, 4);
        assert_eq!(c.rib_height_mm, 5.0, "t − 2n: the hollow between the walls");
        assert!(c.ribs > 0 && c.excursions > 0);
        match p.side {
            Family::U => assert_eq!(c.interrupted, 0, "U ribs are continuous"),
            Family::V => assert!(c.interrupted > 0, "V ribs leave slots at the crossings"),
        }
        // Consecutive ribs along a strip are 4 rungs apart.
        let coords: Vec<i64> = p.ribs.iter().map(|r| r.coord).collect();
        assert!(coords.windows(2).all(|w| w[1] - w[0] == 4));
    }
    // The check from outside agrees, and catches a wrong spacing.
    assert!(shellflow_nodes::fab::check_ribs(fab).iter().all(|c| c.ok()));
    let three =
        run_layout(layout, &Options { ribs: RibOptions { every: 3, ..Default::default() }, ..Default::default() })
            .unwrap();
    let n4: u32 = fab.pieces.iter().map(|p| p.ribs.len() as u32).sum();
    let n3: u32 = three.fab.pieces.iter().map(|p| p.ribs.len() as u32).sum();
    assert!(n3 > n4);
    let mut wrong = three.fab.clone();
    wrong.params.ribs = Some(RibOptions::default());
    assert!(shellflow_nodes::fab::check_ribs(&wrong).iter().any(|c| !c.ok()));
}

#[test]
fn a_rib_starts_on_the_first_layer_only_and_a_layer_that_crosses_its_line_without_one_ends_it() {
    // One patch of a flat grid whose first strip covers half the length of the others: the rib
    // line through the first strip starts on the piece's first layer; the one beyond it would
    // start in the hollow of the second strip, with no rib under it, and is not made.
    let full = grid_layout(8, 4, 20.0);
    let long =
        full.patches.iter().find(|p| p.strips.iter().all(|s| s.faces.len() == 8)).expect("a side with 8-face strips");
    let mut strips = long.strips.clone();
    strips[0].faces.truncate(4);
    let faces = strips.iter().flat_map(|s| s.faces.clone()).collect();
    let layout = Layout::new(full.mesh.clone(), vec![PatchSpec { side: long.side, patch: 0, faces, strips }]);
    let chain = run_layout(layout, &Options::default()).unwrap();
    let piece = &chain.fab.pieces[0];
    let c = piece.checks.ribs.as_ref().unwrap();
    assert!(c.ok() && c.hanging == 0 && c.not_started > 0, "{c:?}");
    let (started, not_started): (Vec<_>, Vec<_>) =
        piece.ribs.iter().partition(|r| r.rungs.iter().any(|&(k, _)| k == 0));
    assert!(!started.is_empty() && !not_started.is_empty());
    assert!(started.iter().all(|r| r.excursions > 0), "{started:?}");
    assert!(not_started.iter().all(|r| r.excursions == 0), "{not_started:?}");

    // Take one excursion out of a second layer: the rib's layers above it now hang, and the
    // check says so.
    let mut broken = chain.fab.clone();
    let path = broken.pieces[0]
        .paths
        .iter_mut()
        .find(|p| p.kind == PathKind::Wall && p.strip == Some(0) && p.layer == 2)
        .unwrap();
    let i = path.points.iter().position(|p| p.segment == SegmentType::Rib).expect("an excursion");
    let (pa, pb) = (path.points[i - 1], path.points[i + 2]);
    let back = fab::PrintPoint { position: 0.5 * (pa.position + pb.position), segment: pa.segment, ..pb };
    path.points.splice(i - 1..=i + 2, [back]);
    let c = &shellflow_nodes::fab::check_ribs(&broken)[0];
    assert!(c.missing_excursions == 1 && c.hanging > 0 && !c.ok(), "{c:?}");
}

#[test]
fn a_seam_printed_by_two_pieces_of_one_side_fails_both_and_the_other_side_does_not_count() {
    let (_, mesh) = enneper_d6();
    let chain = run_layout(cut(mesh, 120.0), &Options::default()).unwrap();
    let pieces = &chain.fab.pieces;
    // As made: each seam has one owner.
    for (p, c) in pieces.iter().zip(checks::check_seams(pieces, 0.5)) {
        assert!(c.ok(), "{}: {c:?}", p.name());
        assert_eq!(p.checks.seams.as_ref(), Some(&c), "Ribs stores the same check");
    }
    // A second copy of a piece prints every bead of it again: both fail, naming each other.
    let mut twice = pieces.clone();
    let mut copy = pieces[0].clone();
    copy.patch = 999;
    twice.push(copy.clone());
    let seams = checks::check_seams(&twice, 0.5);
    let (first, last) = (&seams[0], &seams[twice.len() - 1]);
    assert!(!first.ok() && !last.ok());
    assert!(first.overlap_mm > 100.0, "{first:?}");
    assert_eq!(last.with, [pieces[0].name()]);
    assert!(seams[1..twice.len() - 1].iter().all(|c| c.ok()), "the other pieces are untouched");
    // The same beads on the other side's piece are the double shell's other wall's business.
    let mut other = pieces.clone();
    copy.side = copy.side.other();
    other.push(copy);
    assert!(checks::check_seams(&other, 0.5).iter().all(|c| c.ok()));
}

#[test]
fn two_first_layers_resting_on_one_cut_from_either_side_share_no_bead_even_where_their_layer_height_jumps() {
    let (_, mesh) = enneper_d6();
    let chain = run_layout(cut(mesh, 120.0), &Options::default()).unwrap();
    // One piece's first layer alone, its height jumping from 1.3 to 2.5 mm between two points
    // (adaptive layers do that where a rung is much longer than its neighbour), and its mirror
    // image across the base it rests on: the first layer of the neighbour printed from the same
    // cut, on the other side.
    let mut mine = chain.fab.pieces[0].clone();
    let first = mine.first_wall_path().expect("a wall path");
    mine.paths = vec![mine.paths[first].clone()];
    let points = &mut mine.paths[0].points;
    let k = points.len() / 2;
    for (i, h) in [(k, 1.3), (k + 1, 2.5)] {
        let p = &mut points[i];
        let base = p.position - p.t * p.h;
        p.h = h;
        p.position = base + p.t * h;
    }
    let mut neighbour = mine.clone();
    neighbour.patch = 999;
    for p in &mut neighbour.paths[0].points {
        p.position -= p.t * (2.0 * p.h);
        p.t = -p.t;
    }
    // Each bead lies between its layer and the base: the two touch along the base, no more.
    let seams = checks::check_seams(&[mine.clone(), neighbour.clone()], 0.5);
    assert!(seams.iter().all(|c| c.ok()), "{seams:?}");
    // Printed by both, the same layer is found.
    neighbour.paths = mine.paths.clone();
    let seams = checks::check_seams(&[mine, neighbour], 0.5);
    assert!(seams.iter().all(|c| !c.ok() && c.overlap_mm > 10.0), "{seams:?}");
}

#[test]
fn stage_outputs_encode_deterministically_and_decode_to_the_same_value() {
    let saddle = build(generate::height_field(HeightShape::Saddle, 8, 8, 200.0, 40.0).unwrap());
    let chain = run_cut(saddle, 90.0, &Options::default());
    // The engine's canonical encoding (postcard) identifies a value: equal runs, equal hashes;
    // decoding gives the value back exactly.
    let a = Value::new(Wire(chain.fab.clone())).unwrap();
    let bytes = a.encode().unwrap();
    assert_eq!(shellflow_engine::Hash::of_bytes(&bytes), a.hash(), "the identity is the hash of the encoding");
    let again = run_cut(
        build(generate::height_field(HeightShape::Saddle, 8, 8, 200.0, 40.0).unwrap()),
        90.0,
        &Options::default(),
    );
    let b = Value::new(Wire(again.fab)).unwrap();
    assert_eq!(a.hash(), b.hash());
    let back = DataType::of::<Wire>().decode(&bytes).unwrap();
    let back = &back.get::<Wire>().unwrap().0;
    assert_eq!(back.pieces, chain.fab.pieces);
    assert_eq!(back.params, chain.fab.params);
    // JSON works too (for looking at it), with no maps anywhere: keys are field names only.
    let json = serde_json::to_value(&chain.fab.pieces[0]).unwrap();
    assert!(json.get("paths").unwrap().is_array());
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Wire(FabricatedPieces);

impl Data for Wire {
    const TYPE: &'static str = "TestFabricatedPieces";
}

#[test]
fn bad_parameters_and_broken_strips_are_refused_with_what_is_wrong() {
    let layout = grid_layout(3, 3, 10.0);
    let bad = PathOptions { min_layer_height_mm: Some(4.0), ..Default::default() };
    match fab::paths(&layout, &bad) {
        Err(FabError::InvalidParameter { parameter, .. }) => assert_eq!(parameter, "min_layer_height_mm"),
        other => panic!("{other:?}"),
    }
    let set = fab::paths(&layout, &PathOptions::default()).unwrap();
    let thin = OffsetOptions { thickness_mm: Some(4.0), ..Default::default() };
    let e = fab::offset(&set, &thin).unwrap_err();
    assert!(e.to_string().contains("thickness_mm"), "{e}");
    let shells = fab::offset(&set, &OffsetOptions::default()).unwrap();
    let e = fab::orient(&shells, &OrientOptions { box_mm: [0.0, 1.0, 1.0], ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("box_mm.x"), "{e}");
    let oriented = fab::orient(&shells, &OrientOptions::default()).unwrap();
    let e = fab::support(&oriented, &SupportOptions { hatch_spacing_mm: -1.0, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("hatch_spacing_mm"), "{e}");
    let supported = fab::support(&oriented, &SupportOptions::default()).unwrap();
    let e = fab::ribs(&supported, &RibOptions { every: 0, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("every"), "{e}");
    // A strip whose faces are not joined through rungs.
    let mesh: &SdqMesh = &layout.mesh;
    let broken = Layout::new(
        layout.mesh.clone(),
        vec![PatchSpec {
            side: Family::U,
            patch: 0,
            faces: vec![0, 8],
            strips: vec![StripSpec { faces: vec![0, 8], closed: false }],
        }],
    );
    assert_eq!(mesh.num_faces(), 9);
    match fab::paths(&broken, &PathOptions::default()) {
        Err(FabError::BrokenStrip { face, .. }) => assert_eq!(face, 8),
        other => panic!("{other:?}"),
    }
    let _ = common::repo_data();
}
