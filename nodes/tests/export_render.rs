//! Pictures of the robot export as a viewer would show it: the OBJ and GLB files of the Enneper
//! D6 pieces (γ = 120°) are read back from their bytes (not from the pieces) and drawn with the
//! PNG renderer into `shellflow-renders/export/` in the system temp folder (or `$SHELLFLOW_RENDER_DIR/export`):
//!
//! - `enneper_<piece>_obj.png`: the OBJ's wall (side colour), support ribbons (grey) and rib
//!   ribbons (red), print frame;
//! - `enneper_<piece>_glb.png`: the GLB's wall and its LINE_STRIP paths coloured by their
//!   `_LAYER_HEIGHT` (blue 1 mm → red 3 mm), support paths grey;
//! - `enneper_assembly_glb.png`: `assembly.glb`, every wall back in model coordinates with the
//!   screw points.

mod export_util;

use export_util::{enneper, render_dir};
use glam::DVec3;
use shellflow_nodes::export::{export, piece_name, ExportFile, ExportOptions, Format};
use shellflow_nodes::fab::view::ramp;
use shellflow_nodes::render::{palette, render_sheet, Scene, View};

fn save(scene: &Scene, name: &str) {
    let png = render_sheet(scene, &View::ALL, 2, 700, 560).unwrap();
    let pixmap = tiny_skia::Pixmap::decode_png(&png).unwrap();
    let bg = pixmap.pixel(0, 0).unwrap();
    let drawn = pixmap.pixels().iter().filter(|p| **p != bg).count();
    assert!(drawn > pixmap.pixels().len() / 50, "{name}: only {drawn} pixels drawn");
    std::fs::write(render_dir().join(format!("{name}.png")), png).unwrap();
}

/// The quads of each `o` object of an OBJ.
fn obj_objects(text: &str) -> Vec<(String, Vec<[DVec3; 4]>)> {
    let mut v: Vec<DVec3> = Vec::new();
    let mut out: Vec<(String, Vec<[DVec3; 4]>)> = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("o") => out.push((it.next().unwrap().into(), Vec::new())),
            Some("v") => {
                let c: Vec<f64> = it.map(|x| x.parse().unwrap()).collect();
                v.push(DVec3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let q: Vec<usize> = it.map(|x| x.parse::<usize>().unwrap() - 1).collect();
                out.last_mut().unwrap().1.push([v[q[0]], v[q[1]], v[q[2]], v[q[3]]]);
            }
            _ => {}
        }
    }
    out
}

/// glTF (m, Y up) → millimetres, z up.
fn from_gltf(p: [f32; 3]) -> DVec3 {
    DVec3::new(p[0] as f64, -p[2] as f64, p[1] as f64) * 1000.0
}

/// A GLB's triangles, lines (with the layer height of their end, mm) and points.
fn glb_scene(bytes: &[u8], wall_color: impl Fn(&str) -> [u8; 4]) -> Scene {
    let g = gltf::Gltf::from_slice(bytes).unwrap();
    let blob = g.blob.as_deref().unwrap();
    let mut scene = Scene::new();
    scene.dim_back_faces = false;
    for node in g.nodes() {
        let name = node.name().unwrap_or_default().to_string();
        let Some(mesh) = node.mesh() else { continue };
        for prim in mesh.primitives() {
            let r = prim.reader(|_| Some(blob));
            let pos: Vec<DVec3> = r.read_positions().unwrap().map(from_gltf).collect();
            match prim.mode() {
                gltf::mesh::Mode::Triangles => {
                    let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
                    let faces: Vec<[u32; 3]> = idx.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
                    let c = wall_color(&name);
                    scene.add_faces(&pos, &faces, |_| c);
                }
                gltf::mesh::Mode::LineStrip => {
                    let acc =
                        prim.attributes().find(|(s, _)| *s == gltf::Semantic::Extras("LAYER_HEIGHT".into())).unwrap().1;
                    let view = acc.view().unwrap();
                    let h: Vec<f64> = blob[view.offset()..view.offset() + view.length()]
                        .chunks(4)
                        .map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64 * 1000.0)
                        .collect();
                    let support = prim.material().name() == Some("support paths");
                    for k in 1..pos.len() {
                        let c = if support { [0x70, 0x70, 0x70, 255] } else { ramp((h[k] - 1.0) / 2.0) };
                        scene.add_line(pos[k - 1], pos[k], c, 1.0);
                    }
                }
                gltf::mesh::Mode::Points => {
                    for p in pos {
                        scene.add_point(p, [0x10, 0x10, 0x10, 255], 4.0);
                    }
                }
                other => panic!("unexpected mode {other:?}"),
            }
        }
    }
    scene
}

fn light(c: [u8; 4]) -> [u8; 4] {
    let l = |x: u8| (x as f64 + (255.0 - x as f64) * 0.6) as u8;
    [l(c[0]), l(c[1]), l(c[2]), 255]
}

fn bytes<'a>(files: &'a [ExportFile], path: &str) -> &'a [u8] {
    &files.iter().find(|f| f.path.to_string_lossy().replace('\\', "/") == path).unwrap().bytes
}

#[test]
fn pictures_of_the_exported_obj_and_glb_files() {
    let stage = enneper();
    let files = export(stage, &ExportOptions::only(&[Format::Obj, Format::Gltf])).unwrap().files;
    for piece in &stage.pieces {
        let n = piece_name(piece);
        let side = palette::family_color(piece.side);
        // OBJ.
        let mut scene = Scene::new();
        scene.dim_back_faces = false;
        for (object, quads) in obj_objects(std::str::from_utf8(bytes(&files, &format!("{n}/{n}.obj"))).unwrap()) {
            let c = match object.as_str() {
                "wall" => light(side),
                "support" => [0x9A, 0x9A, 0x9A, 255],
                _ => palette::CUT,
            };
            let pos: Vec<DVec3> = quads.iter().flatten().copied().collect();
            let faces: Vec<[u32; 4]> =
                (0..quads.len() as u32).map(|i| [4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3]).collect();
            scene.add_faces(&pos, &faces, |_| c);
        }
        save(&scene, &format!("enneper_{n}_obj"));
        // GLB.
        let scene = glb_scene(bytes(&files, &format!("{n}/{n}.glb")), |_| light(side));
        assert!(!scene.lines.is_empty() && !scene.triangles.is_empty());
        save(&scene, &format!("enneper_{n}_glb"));
    }
    let scene = glb_scene(bytes(&files, "assembly.glb"), |name| {
        light(palette::family_color(if name.starts_with('U') {
            shellflow_nodes::mesh::Family::U
        } else {
            shellflow_nodes::mesh::Family::V
        }))
    });
    assert_eq!(scene.points.len(), stage.screws.len());
    save(&scene, "enneper_assembly_glb");
    eprintln!("pictures in {}", render_dir().display());
}
