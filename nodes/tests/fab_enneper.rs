//! The Enneper D6 surface (`enneper_d6.obj` fitted to 300 mm, γ = 120°: no geometric cut) through
//! every fabrication stage: 3 + 3 pieces, a summary per piece to set beside the paper's Table 1,
//! and pictures of paths, walls, support and ribs in `/tmp/shellflow-renders/fab/`.

mod fab_util;

use fab_util::{enneper_d6, run, run_cut, Options};
use shellflow_nodes::fab::summary::fab_summary;

#[test]
fn enneper_d6_gives_three_plus_three_pieces_with_a_table_one_summary() {
    let (name, mesh) = enneper_d6();
    let chain = run_cut(mesh, 120.0, &Options::default());
    let s = fab_summary(&chain.fab);
    eprintln!("{name}\n{}", s.table());
    for (i, p) in chain.fab.pieces.iter().enumerate() {
        eprintln!("piece {i}: {:?}", p.checks);
    }
    assert_eq!(s.pieces, [3, 3]);
}

use fab_util::{build, render_dir};
use shellflow_nodes::fab::view::{assembly_scene, piece_scene, ViewOptions};
use shellflow_nodes::fab::PieceStage;
use shellflow_nodes::mesh::Family;
use shellflow_nodes::render::{render_sheet, Scene, View};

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
