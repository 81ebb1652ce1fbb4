//! The Enneper D6 surface (`enneper_d6.obj` fitted to 300 mm, γ = 120°: no geometric cut) through
//! every fabrication stage: 3 + 3 pieces, a summary per piece to set beside the paper's Table 1,
//! and pictures of paths, walls, support and ribs in `shellflow-renders/fab/` in the system temp folder.

mod fab_util;

use fab_util::{enneper_d6, run, run_cut, Options};
use shellflow_nodes::fab::summary::fab_summary;
use shellflow_nodes::fab::{checks, PathOptions};

#[test]
fn enneper_d6_gives_three_plus_three_pieces_with_a_table_one_summary() {
    let (name, mesh) = enneper_d6();
    let chain = run_cut(mesh.clone(), 120.0, &Options::default());
    let s = fab_summary(&chain.fab);
    eprintln!("{name}, gamma 120°, layer height 2 mm (bounds 1–3 mm)\n{}", s.table());
    assert_eq!(s.pieces, [3, 3]);
    assert!(checks::failures(&chain.fab).is_empty(), "{:?}", checks::failures(&chain.fab));
    for r in &s.rows {
        assert!(r.wall_paths > 0 && r.support_paths > 0);
        assert!(r.time_h > 0.1 && r.time_h < 5.0, "{r:?}");
        assert!(r.support_share_pct > 5.0 && r.support_share_pct < 70.0, "{r:?}");
        assert!(r.extent_mm.iter().all(|&e| e <= 500.0), "{r:?}");
    }
    // The paper's Table 1 lists 9.6 h and 52 % support for a 30 × 6 × 30 cm prototype with
    // 3 + 3 pieces; its layer height is not given. At half the layer height the walls take
    // about twice as long:
    let fine = Options {
        paths: PathOptions {
            layer_height_mm: 1.0,
            min_layer_height_mm: Some(0.5),
            max_layer_height_mm: Some(1.5),
            ..Default::default()
        },
        ..Default::default()
    };
    let chain = run_cut(mesh, 120.0, &fine);
    let f = fab_summary(&chain.fab);
    eprintln!("{name}, gamma 120°, layer height 1 mm (bounds 0.5–1.5 mm)\n{}", f.table());
    assert_eq!(f.pieces, [3, 3]);
    assert!(f.print_time_h > 1.5 * s.print_time_h);
}

use fab_util::{build, render_dir};
use glam::DVec3;
use shellflow_nodes::fab::view::{assembly_scene, piece_scene, section_scene, ViewOptions};
use shellflow_nodes::fab::PieceStage;
use shellflow_nodes::mesh::Family;
use shellflow_nodes::render::{render, render_sheet, Camera, Scene, View};

/// Writes a 2 × 2 sheet of `scene` and checks it is a real picture.
fn save(scene: &Scene, name: &str) {
    let png = render_sheet(scene, &View::ALL, 2, 640, 520).unwrap();
    let pixmap = tiny_skia::Pixmap::decode_png(&png).unwrap();
    let bg = pixmap.pixel(0, 0).unwrap();
    let drawn = pixmap.pixels().iter().filter(|p| **p != bg).count();
    assert!(drawn > pixmap.pixels().len() / 50, "{name}: only {drawn} pixels drawn");
    std::fs::write(render_dir().join(format!("{name}.png")), png).unwrap();
}

fn pictures(stage: &impl PieceStage, prefix: &str) {
    let opts = ViewOptions::default();
    for i in 0..stage.pieces().len() {
        let p = &stage.pieces()[i];
        save(&piece_scene(stage, i, &opts), &format!("{prefix}_piece{i}_{}", p.side.name()));
    }
    let paths_only = ViewOptions { walls: false, support: false, ..opts };
    save(&assembly_scene(stage, &[Family::U], &paths_only), &format!("{prefix}_assembly_U_paths"));
    save(&assembly_scene(stage, &[Family::V], &paths_only), &format!("{prefix}_assembly_V_paths"));
    let walls = ViewOptions { paths: false, support: false, ..opts };
    save(&assembly_scene(stage, &[Family::U, Family::V], &walls), &format!("{prefix}_assembly_walls_ribs"));
}

#[test]
fn pictures_of_the_enneper_pieces_and_a_tube() {
    let (_, mesh) = enneper_d6();
    let chain = run(mesh, &Options::default());
    pictures(&chain.fab, "enneper");
    let tube = build(shellflow_nodes::generate::cylinder(60.0, 200.0, 360.0, 32, 16).unwrap());
    let chain = run(tube, &Options::default());
    pictures(&chain.fab, "tube");
    eprintln!("pictures in {}", render_dir().display());
}

/// A section of the assembly seen along the plane's normal, zoomed on `window` mm around
/// `focus` (all of it when `None`).
fn save_section(stage: &impl PieceStage, origin: DVec3, normal: DVec3, focus: Option<(DVec3, f64)>, name: &str) {
    let mut scene = section_scene(stage, origin, normal, 2.0, 2.0);
    if let Some((c, r)) = focus {
        let keep = |p: DVec3| (p - c).length() <= r;
        scene.lines.retain(|l| keep(l.a) && keep(l.b));
    }
    assert!(!scene.lines.is_empty(), "{name}: nothing in the section");
    let bbox = scene.bbox().unwrap();
    let png = render(&scene, &Camera::fit(bbox, normal), 1000, 800).unwrap();
    std::fs::write(render_dir().join(format!("{name}.png")), png).unwrap();
}

#[test]
fn sections_show_the_u_wall_in_front_the_v_wall_behind_and_ribs_between() {
    let (_, mesh) = enneper_d6();
    let chain = run_cut(mesh, 120.0, &Options::default());
    let fab = &chain.fab;
    // Through the centre (the D6), across the x axis, and zoomed near a screw point.
    let centre = fab.mesh.positions[fab.mesh.singularities[0].vertex as usize];
    save_section(fab, centre, DVec3::Y, None, "enneper_section_y");
    let s = fab.screws[fab.screws.len() / 2];
    let across = s.axis.cross(DVec3::Z).normalize_or(DVec3::X);
    save_section(fab, s.position, across, Some((s.position, 40.0)), "enneper_section_screw");
    let tube = build(shellflow_nodes::generate::cylinder(60.0, 200.0, 360.0, 32, 16).unwrap());
    let chain = run(tube, &Options::default());
    save_section(&chain.fab, DVec3::ZERO, DVec3::X, None, "tube_section_x");
}
