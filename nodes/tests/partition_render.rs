//! Pictures of the topological cut: for each mesh, one sheet with side U on the top row and
//! side V below, each from the iso and the top view (faces coloured by patch, cuts thick red,
//! edges cut on both sides cyan). Always renders the Enneper D6 partition and checks the PNG is
//! a real picture; keeps the files for a person to look at when `SHELLFLOW_RENDER_DIR` names a
//! folder, and then renders every mesh of the partition specs (and, per real mesh, a sheet with
//! faces shaded by print order: dark first, light last).

mod common;

use std::path::Path;
use std::sync::Arc;

use shellflow_nodes::generate::{catenoid, ellipsoid_umbilic, enneper, torus};
use shellflow_nodes::mesh::{BuildOptions, Family, ImportOptions, SdqMesh, UChoice};
use shellflow_nodes::partition::{side_scene, topological_cut, Partition, TopoOptions};
use shellflow_nodes::render::{palette, render, Camera, View};
use tiny_skia::{Pixmap, PixmapPaint, Transform};

const W: u32 = 640;
const H: u32 = 520;

/// The 2 × 2 sheet of `p`: rows U, V; columns iso, top.
fn sheet(p: &Partition, views: &[View]) -> Vec<u8> {
    let mut sheet = Pixmap::new(W * views.len() as u32, 2 * H).unwrap();
    sheet.fill(tiny_skia::Color::WHITE);
    for (row, family) in Family::BOTH.into_iter().enumerate() {
        let scene = side_scene(p, family);
        let bbox = scene.bbox().unwrap();
        for (col, &view) in views.iter().enumerate() {
            let png = render(&scene, &Camera::view(bbox, view), W, H).unwrap();
            let tile = Pixmap::decode_png(&png).unwrap();
            sheet.draw_pixmap(
                (col as u32 * W) as i32,
                (row as u32 * H) as i32,
                tile.as_ref(),
                &PixmapPaint::default(),
                Transform::identity(),
                None,
            );
        }
    }
    sheet.encode_png().unwrap()
}

/// Both sides seen from above, zoomed on the faces within `rings` face rings of vertex `v`.
fn zoom(p: &Partition, v: u32, rings: usize) -> Vec<u8> {
    let mesh = &p.mesh;
    let mut near = vec![v];
    for _ in 0..rings {
        let mut next = near.clone();
        for f in &mesh.faces {
            if f.iter().any(|x| near.contains(x)) {
                next.extend_from_slice(f);
            }
        }
        next.sort_unstable();
        next.dedup();
        near = next;
    }
    let pts: Vec<_> = near.iter().map(|&x| mesh.positions[x as usize]).collect();
    let lo = pts.iter().fold(pts[0], |a, b| a.min(*b));
    let hi = pts.iter().fold(pts[0], |a, b| a.max(*b));
    let mut sheet = Pixmap::new(2 * W, H).unwrap();
    for (col, family) in Family::BOTH.into_iter().enumerate() {
        let png = render(&side_scene(p, family), &Camera::view((lo, hi), View::Top), W, H).unwrap();
        let tile = Pixmap::decode_png(&png).unwrap();
        sheet.draw_pixmap(
            (col as u32 * W) as i32,
            0,
            tile.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }
    sheet.encode_png().unwrap()
}

/// Both sides, faces shaded by their strip's place in the print order (dark: printed first,
/// light: last) over their patch's colour, from the iso, top and front views.
fn order_sheet(p: &Partition) -> Vec<u8> {
    let mesh = &p.mesh;
    let views = [View::Iso, View::Top, View::Front];
    let mut sheet = Pixmap::new(W * views.len() as u32, 2 * H).unwrap();
    for (row, family) in Family::BOTH.into_iter().enumerate() {
        let side = p.side(family);
        let mut rank = vec![0.0f64; mesh.num_faces()];
        for patch in &side.patches {
            let n = patch.strips.len().max(2) as f64 - 1.0;
            for (k, s) in patch.strips.iter().enumerate() {
                for &f in &s.faces {
                    rank[f as usize] = k as f64 / n;
                }
            }
        }
        let mut scene = side_scene(p, family);
        scene.triangles.clear();
        scene.add_faces(&mesh.positions, &mesh.faces, |f| {
            let c = palette::patch_color(side.face_patch[f] as usize);
            let k = 0.2 + 0.8 * rank[f];
            [(c[0] as f64 * k) as u8, (c[1] as f64 * k) as u8, (c[2] as f64 * k) as u8, 255]
        });
        let bbox = scene.bbox().unwrap();
        for (col, view) in views.into_iter().enumerate() {
            let png = render(&scene, &Camera::view(bbox, view), W, H).unwrap();
            let tile = Pixmap::decode_png(&png).unwrap();
            sheet.draw_pixmap(
                (col as u32 * W) as i32,
                (row as u32 * H) as i32,
                tile.as_ref(),
                &PixmapPaint::default(),
                Transform::identity(),
                None,
            );
        }
    }
    sheet.encode_png().unwrap()
}

fn cut(mesh: SdqMesh, d_q: u32) -> Partition {
    topological_cut(&Arc::new(mesh), &TopoOptions { d_q, ..Default::default() }).unwrap()
}

fn build(raw: shellflow_nodes::mesh::RawMesh, u: UChoice) -> SdqMesh {
    SdqMesh::build(raw, &BuildOptions { u }).unwrap()
}

fn keep(dir: &Path, name: &str, png: &[u8]) {
    std::fs::write(dir.join(format!("{name}.png")), png).unwrap();
}

#[test]
fn the_enneper_partition_renders_to_a_real_picture() {
    let p = cut(build(enneper(2, 300.0, 8).unwrap(), UChoice::First), 3);
    let png = sheet(&p, &[View::Iso, View::Top]);
    let pixmap = Pixmap::decode_png(&png).unwrap();
    let bg = pixmap.pixel(0, 0).unwrap();
    let drawn = pixmap.pixels().iter().filter(|px| **px != bg).count();
    assert!(drawn > pixmap.pixels().len() / 10, "only {drawn} pixels drawn");
    let Some(dir) = std::env::var_os("SHELLFLOW_RENDER_DIR") else { return };
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir).unwrap();
    keep(dir, "enneper2_generated", &png);

    let views = [View::Iso, View::Top];
    let e3 = cut(build(enneper(3, 300.0, 8).unwrap(), UChoice::First), 3);
    keep(dir, "enneper3_generated", &sheet(&e3, &views));
    for d_q in [1, 3, 5] {
        let raw = ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 16, 200.0).unwrap();
        let p = cut(build(raw, UChoice::First), d_q);
        keep(dir, &format!("ellipsoid_d2_dq{d_q}"), &sheet(&p, &views));
        keep(dir, &format!("ellipsoid_d2_dq{d_q}_zoom"), &zoom(&p, 0, d_q as usize + 2));
    }
    for (u, tag) in [(UChoice::First, "u1"), (UChoice::Second, "u2")] {
        let c = cut(build(catenoid(40.0, 120.0, 32, 12).unwrap(), u), 3);
        keep(dir, &format!("catenoid_{tag}"), &sheet(&c, &[View::Iso, View::Front]));
    }
    let t = cut(build(torus(100.0, 35.0, 36, 16).unwrap(), UChoice::First), 3);
    keep(dir, "torus", &sheet(&t, &views));

    let mut files = Vec::new();
    if let Some(shared) = common::shared_dir("sdq") {
        files.extend(std::fs::read_dir(shared).unwrap().map(|e| e.unwrap().path()));
    } else {
        files.extend(std::fs::read_dir(common::repo_data().join("sdq")).unwrap().map(|e| e.unwrap().path()));
    }
    files.sort();
    for path in files {
        let mesh = common::load_with(&path, &ImportOptions::default()).unwrap();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let p = cut(mesh, 3);
        keep(dir, &name, &sheet(&p, &[View::Iso, View::Top, View::Front]));
        keep(dir, &format!("{name}_order"), &order_sheet(&p));
    }
}
