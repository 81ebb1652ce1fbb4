//! Renders every generator's output from every canonical view, checks each picture is a real
//! picture, and keeps the files for a person to look at when `SHELLFLOW_RENDER_DIR` names a
//! folder (otherwise they go to a temporary folder that is removed).

use shellflow_nodes::generate::{
    catenoid, cylinder, ellipsoid_umbilic, enneper, height_field, inspect, refine, torus, HeightShape,
};
use shellflow_nodes::mesh::{BuildOptions, Family, RawMesh, SdqMesh};
use shellflow_nodes::render::{palette, render, render_sheet, Camera, Scene, View};
use std::path::PathBuf;

/// A two-colouring of the faces in which faces sharing an edge differ (by a breadth-first walk;
/// it exists when every vertex has an even number of faces, as on these meshes).
fn checkerboard(raw: &RawMesh) -> Vec<bool> {
    use std::collections::{HashMap, VecDeque};
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (f, q) in raw.faces.iter().enumerate() {
        for k in 0..q.len() {
            let (a, b) = (q[k], q[(k + 1) % q.len()]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let mut colour: Vec<Option<bool>> = vec![None; raw.faces.len()];
    for seed in 0..raw.faces.len() {
        if colour[seed].is_some() {
            continue;
        }
        colour[seed] = Some(false);
        let mut queue = VecDeque::from([seed]);
        while let Some(f) = queue.pop_front() {
            let c = colour[f].unwrap();
            let q = &raw.faces[f];
            for k in 0..q.len() {
                let (a, b) = (q[k], q[(k + 1) % q.len()]);
                for &g in &by_edge[&(a.min(b), a.max(b))] {
                    if colour[g].is_none() {
                        colour[g] = Some(!c);
                        queue.push_back(g);
                    }
                }
            }
        }
    }
    colour.into_iter().map(|c| c.unwrap()).collect()
}

/// Faces in a checkerboard, edges thin and dark, singular vertices marked.
fn scene_of(raw: &RawMesh) -> Scene {
    let mut scene = Scene::new();
    let colour = checkerboard(raw);
    scene.add_raw_mesh(raw, |f| if colour[f] { palette::patch_color(1) } else { palette::patch_color(10) });
    scene.add_edges(&raw.positions, &raw.faces, [40, 40, 40, 160], 0.6);
    for (v, valence) in inspect(raw).singular {
        scene.add_point(raw.positions[v as usize], palette::singularity_color(valence), 5.0);
    }
    scene
}

fn gallery() -> Vec<(&'static str, RawMesh)> {
    vec![
        ("enneper1", enneper(1, 300.0, 10).unwrap()),
        ("enneper2", enneper(2, 300.0, 10).unwrap()),
        ("enneper3", enneper(3, 300.0, 10).unwrap()),
        ("ellipsoid_d2", ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 10, 200.0).unwrap()),
        ("ellipsoid_quarter", ellipsoid_umbilic([3.0, 2.0, 1.0], 1.0, 12, 200.0).unwrap()),
        ("catenoid", catenoid(40.0, 120.0, 32, 12).unwrap()),
        ("torus", torus(100.0, 35.0, 36, 16).unwrap()),
        ("half_cylinder", cylinder(80.0, 200.0, 180.0, 16, 10).unwrap()),
        ("tube", cylinder(50.0, 200.0, 360.0, 24, 10).unwrap()),
        ("saddle", height_field(HeightShape::Saddle, 12, 12, 200.0, 60.0).unwrap()),
        ("dome", height_field(HeightShape::Dome, 12, 12, 200.0, 60.0).unwrap()),
        ("wave", height_field(HeightShape::Wave, 20, 20, 200.0, 50.0).unwrap()),
        ("flat", height_field(HeightShape::Flat, 10, 6, 200.0, 0.0).unwrap()),
        ("enneper2_refined", refine(&enneper(2, 300.0, 5).unwrap()).unwrap()),
    ]
}

#[test]
fn every_generator_renders_to_a_non_blank_png_from_every_view() {
    let keep = std::env::var_os("SHELLFLOW_RENDER_DIR").map(PathBuf::from);
    let tmp = tempfile::tempdir().unwrap();
    let dir = keep.clone().unwrap_or_else(|| tmp.path().to_path_buf());
    std::fs::create_dir_all(&dir).unwrap();
    for (name, raw) in gallery() {
        let scene = scene_of(&raw);
        let bbox = scene.bbox().unwrap();
        // Each view alone must be a real picture...
        let (w, h) = (480u32, 360u32);
        for view in View::ALL {
            let png = render(&scene, &Camera::view(bbox, view), w, h).unwrap();
            let pixmap = tiny_skia::Pixmap::decode_png(&png).unwrap();
            assert_eq!((pixmap.width(), pixmap.height()), (w, h));
            let bg = pixmap.pixel(0, 0).unwrap();
            let drawn = pixmap.pixels().iter().filter(|p| **p != bg).count();
            assert!(drawn > pixmap.pixels().len() / 500, "{name} {}: only {drawn} pixels drawn", view.name());
        }
        // ...and the four side by side make one sheet per surface.
        let sheet = render_sheet(&scene, &View::ALL, 2, w, h).unwrap();
        let decoded = tiny_skia::Pixmap::decode_png(&sheet).unwrap();
        assert_eq!((decoded.width(), decoded.height()), (2 * w, 2 * h));
        std::fs::write(dir.join(format!("{name}.png")), &sheet).unwrap();

        // The U and V strips of the validated model, side by side in the iso view.
        let mesh = SdqMesh::build(raw.clone(), &BuildOptions::default()).unwrap();
        let mut sheet = tiny_skia::Pixmap::new(2 * w, h).unwrap();
        for (k, family) in Family::BOTH.into_iter().enumerate() {
            let mut scene = Scene::new();
            scene.add_strips(&mesh, family, 1.0);
            scene.add_singularities(&mesh, 5.0);
            let png = render(&scene, &Camera::view(bbox, View::Iso), w, h).unwrap();
            let pixmap = tiny_skia::Pixmap::decode_png(&png).unwrap();
            sheet.draw_pixmap(
                (k as u32 * w) as i32,
                0,
                pixmap.as_ref(),
                &tiny_skia::PixmapPaint::default(),
                tiny_skia::Transform::identity(),
                None,
            );
        }
        sheet.save_png(dir.join(format!("{name}_strips.png"))).unwrap();
    }
}
