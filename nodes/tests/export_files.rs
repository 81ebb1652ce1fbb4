//! Every file of the robot export read back: the folder layout, the compas_slicer print points
//! JSON, the OBJ, the binary glTF (validated by the `gltf` crate's reader) and the assembly
//! sheet. On the Enneper D6 pieces (γ = 120°).
//!
//! `export_folder_is_written_where_shellflow_export_dir_says` writes the whole export to
//! `$SHELLFLOW_EXPORT_DIR` (default `<tmp>/shellflow-export/enneper`); the Python spec
//! `tests/python/test_compas_slicer.py` runs it and reads the print points with compas_slicer.

mod export_util;

use std::collections::BTreeSet;
use std::path::PathBuf;

use export_util::{enneper, tube};
use glam::DVec3;
use shellflow_nodes::export::{
    assembly_order, export, piece_name, ExportFile, ExportOptions, Format, RobotOptions, ToolAxis,
};
use shellflow_nodes::fab::{FabricatedPieces, PathKind, SegmentType};
use shellflow_nodes::mesh::Family;

/// A piece as the export prints it: with the points the motion rules add (split fast turns,
/// lifted travels).
fn as_exported(piece: &shellflow_nodes::fab::Piece) -> shellflow_nodes::fab::Piece {
    shellflow_nodes::export::motion::plan_moves(piece, &Default::default())
        .map_or_else(|| piece.clone(), |(planned, _)| planned)
}

fn all_files(stage: &FabricatedPieces) -> Vec<ExportFile> {
    export(stage, &ExportOptions::default()).expect("export").files
}

fn file<'a>(files: &'a [ExportFile], path: &str) -> &'a ExportFile {
    files.iter().find(|f| f.path == std::path::Path::new(path)).unwrap_or_else(|| panic!("no {path}"))
}

#[test]
fn export_folder_is_written_where_shellflow_export_dir_says() {
    let dir = std::env::var_os("SHELLFLOW_EXPORT_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shellflow-export").join("enneper"));
    let files = all_files(enneper());
    for f in &files {
        assert!(f.path.is_relative());
        let p = dir.join(&f.path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, &f.bytes).unwrap();
    }
    eprintln!("{} files in {}", files.len(), dir.display());
}

#[test]
fn the_folder_has_a_folder_per_piece_with_scripts_print_points_obj_and_glb_and_the_assembly_files() {
    let stage = enneper();
    let files = all_files(stage);
    let paths: BTreeSet<String> = files.iter().map(|f| f.path.to_string_lossy().replace('\\', "/")).collect();
    for p in &stage.pieces {
        let n = piece_name(p);
        for f in [
            format!("{n}/{n}_part01.script"),
            format!("{n}/{n}_printpoints.json"),
            format!("{n}/{n}.obj"),
            format!("{n}/{n}.glb"),
        ] {
            assert!(paths.contains(&f), "no {f}");
        }
    }
    for f in ["assembly.md", "assembly.json", "assembly.glb", "manifest.json"] {
        assert!(paths.contains(f), "no {f}");
    }
    eprintln!("{}", paths.iter().cloned().collect::<Vec<_>>().join("\n"));
    let manifest: serde_json::Value = serde_json::from_slice(&file(&files, "manifest.json").bytes).unwrap();
    assert_eq!(manifest["format"], "shellflow.export/1");
    assert_eq!(manifest["pieces"].as_array().unwrap().len(), stage.pieces.len());
    let listed: BTreeSet<String> =
        manifest["files"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
    assert_eq!(listed.len() + 1, paths.len(), "the manifest lists every other file");
    // Only what is asked for.
    let only = export(stage, &ExportOptions::only(&[Format::Gltf])).unwrap().files;
    assert!(only
        .iter()
        .all(|f| f.path.extension().is_some_and(|e| e == "glb") || f.path == std::path::Path::new("manifest.json")));
    // The same pieces give the same bytes.
    assert_eq!(files, all_files(stage));
}

#[test]
fn print_points_json_is_compas_slicers_flat_layout_with_every_key() {
    let stage = enneper();
    let files = all_files(stage);
    for piece in &stage.pieces {
        let n = piece_name(piece);
        let piece = &as_exported(piece);
        let doc: serde_json::Value =
            serde_json::from_slice(&file(&files, &format!("{n}/{n}_printpoints.json")).bytes).unwrap();
        let obj = doc.as_object().unwrap();
        let pts: Vec<_> = piece.points().collect();
        assert_eq!(obj.len(), pts.len());
        for (i, p) in pts.iter().enumerate() {
            let v = &obj[&i.to_string()];
            for key in [
                "point",
                "pt",
                "layer_height",
                "mesh_normal",
                "up_vector",
                "frame",
                "extruder_toggle",
                "velocity",
                "wait_time",
                "blend_radius",
                "closest_support_pt",
                "distance_to_support",
                "is_feasible",
                "attributes",
            ] {
                assert!(v.get(key).is_some(), "{n} point {i}: no {key}");
            }
            let v3 = |x: &serde_json::Value| {
                DVec3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap())
            };
            assert!((v3(&v["pt"]) - p.position).length() < 1e-9);
            assert_eq!(v["point"], v["pt"]);
            assert!(v["layer_height"].as_f64().unwrap() > 0.0);
            // The piece's speed, or slower where the export slows a move that turns the tool
            // too fast (down to a quarter of it).
            let velocity = v["velocity"].as_f64().unwrap();
            assert!(
                velocity <= p.speed && velocity >= 0.25 * p.speed - 1e-9,
                "{n} point {i}: {velocity} for {}",
                p.speed
            );
            if p.segment != SegmentType::Start {
                assert_eq!(p.speed, if p.segment.is_support() { 23.0 } else { 15.0 });
            }
            let (x, y) = (v3(&v["frame"]["xaxis"]), v3(&v["frame"]["yaxis"]));
            // Frame z = −up, or the tool leaned from it where its body would touch the print.
            let z = x.cross(y);
            let lean = z.angle_between(-p.t.normalize()).to_degrees();
            assert!(
                (z + p.t.normalize()).length() < 1e-9 || lean <= 45.0 + 1e-9,
                "{n} point {i}: frame z = −up (or leaned at most 45°), {lean}° off"
            );
            assert!((v3(&v["closest_support_pt"]) - (p.position - p.t.normalize() * p.h)).length() < 1e-9);
            let toggle = pts.get(i + 1).is_some_and(|q| q.segment.extrudes());
            assert_eq!(v["extruder_toggle"].as_bool().unwrap(), toggle, "{n} point {i}: the move leaving it");
            let a = &v["attributes"];
            assert_eq!(a["segment_type"], p.segment.name());
            // Slowed with the speed, so the bead keeps its h·w per mm.
            assert!((a["flow"].as_f64().unwrap() - p.flow * velocity / p.speed).abs() < 1e-9);
            assert!((a["width"].as_f64().unwrap() - p.w).abs() < 1e-12);
        }
    }
}

/// The `o` objects of an OBJ with their vertex and face counts; checks every face index.
fn read_obj(text: &str) -> Vec<(String, usize, usize, Vec<DVec3>)> {
    let mut objects: Vec<(String, usize, usize, Vec<DVec3>)> = Vec::new();
    let mut vertices = 0usize;
    let mut all: Vec<DVec3> = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("o") => objects.push((it.next().unwrap().to_string(), 0, 0, Vec::new())),
            Some("v") => {
                let c: Vec<f64> = it.map(|x| x.parse().unwrap()).collect();
                assert_eq!(c.len(), 3);
                vertices += 1;
                all.push(DVec3::new(c[0], c[1], c[2]));
                let o = objects.last_mut().expect("a vertex inside an object");
                o.1 += 1;
                o.3.push(*all.last().unwrap());
            }
            Some("f") => {
                let idx: Vec<usize> = it.map(|x| x.parse().unwrap()).collect();
                assert_eq!(idx.len(), 4, "quads");
                assert!(idx.iter().all(|&i| i >= 1 && i <= vertices), "face index out of range: {line}");
                objects.last_mut().unwrap().2 += 1;
            }
            Some("#") | None => {}
            Some(other) => panic!("unexpected OBJ statement {other}"),
        }
    }
    objects
}

#[test]
fn obj_has_the_wall_support_and_ribs_of_each_piece_in_its_print_frame() {
    let stage = enneper();
    let files = all_files(stage);
    for piece in &stage.pieces {
        let n = piece_name(piece);
        let objects = read_obj(std::str::from_utf8(&file(&files, &format!("{n}/{n}.obj")).bytes).unwrap());
        let names: Vec<&str> = objects.iter().map(|o| o.0.as_str()).collect();
        assert_eq!(names, ["wall", "support", "ribs"], "{n}");
        let wall = piece.wall.as_ref().unwrap();
        assert_eq!((objects[0].1, objects[0].2), (wall.positions.len(), wall.faces.len()));
        let support_moves =
            piece.points().filter(|p| matches!(p.segment, SegmentType::Platform | SegmentType::Scaffold)).count();
        let rib_moves = piece.points().filter(|p| p.segment == SegmentType::Rib).count();
        assert_eq!(objects[1].2, support_moves, "{n}: a ribbon quad per support move");
        assert_eq!(objects[2].2, rib_moves, "{n}: a ribbon quad per rib move");
        // Print frame: the support stands on the plate at z = 0, the walls above it.
        let low = objects[1].3.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        assert!(low.abs() < 0.5, "{n}: the support's ribbons reach the plate (lowest z {low})");
        assert!(objects[0].3.iter().all(|p| p.z > 0.0));
    }
}

#[test]
fn glb_files_validate_with_the_gltf_reader_with_a_wall_and_a_line_strip_per_path() {
    let stage = enneper();
    let files = all_files(stage);
    for piece in &stage.pieces {
        let n = piece_name(piece);
        let bytes = &file(&files, &format!("{n}/{n}.glb")).bytes;
        let g = gltf::Gltf::from_slice(bytes).unwrap_or_else(|e| panic!("{n}.glb does not validate: {e}"));
        let blob = g.blob.as_deref().expect("a BIN chunk");
        let nodes: Vec<_> = g.nodes().map(|x| x.name().unwrap().to_string()).collect();
        assert_eq!(nodes, [format!("{n} wall"), format!("{n} paths")]);
        let meshes: Vec<_> = g.meshes().collect();
        // The wall: triangles, two per quad, every index within the positions.
        let wall = piece.wall.as_ref().unwrap();
        let tri = meshes[0].primitives().next().unwrap();
        assert_eq!(tri.mode(), gltf::mesh::Mode::Triangles);
        let r = tri.reader(|_| Some(blob));
        let positions: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
        let indices: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
        assert_eq!(positions.len(), wall.positions.len());
        assert_eq!(indices.len(), 6 * wall.faces.len());
        assert!(indices.iter().all(|&i| (i as usize) < positions.len()));
        let normals: Vec<[f32; 3]> = r.read_normals().unwrap().collect();
        assert!(normals.iter().all(|v| (DVec3::from_array(v.map(|x| x as f64)).length() - 1.0).abs() < 1e-5));
        // One LINE_STRIP per path, in print order, with positions in metres, Y up, and the
        // layer height in metres.
        let strips: Vec<_> = meshes[1].primitives().collect();
        let exported = as_exported(piece);
        let paths: Vec<_> = exported.paths.iter().filter(|p| p.points.len() >= 2).collect();
        assert_eq!(strips.len(), paths.len());
        for (prim, path) in strips.iter().zip(&paths) {
            assert_eq!(prim.mode(), gltf::mesh::Mode::LineStrip);
            let r = prim.reader(|_| Some(blob));
            let pos: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
            assert_eq!(pos.len(), path.points.len());
            let h_attr = prim
                .attributes()
                .find(|(s, _)| *s == gltf::Semantic::Extras("LAYER_HEIGHT".into()))
                .expect("_LAYER_HEIGHT")
                .1;
            assert_eq!(h_attr.data_type(), gltf::accessor::DataType::F32);
            assert_eq!(h_attr.dimensions(), gltf::accessor::Dimensions::Scalar);
            let view = h_attr.view().unwrap();
            let h: Vec<f32> = blob[view.offset()..view.offset() + view.length()]
                .chunks(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                .collect();
            assert!(prim.attributes().any(|(s, _)| s == gltf::Semantic::Colors(0)));
            let material = prim.material().name().unwrap().to_string();
            assert_eq!(material, if path.kind == PathKind::Wall { "wall paths" } else { "support paths" });
            for ((g, p), h) in pos.iter().zip(&path.points).zip(&h) {
                let want = [p.position.x / 1000.0, p.position.z / 1000.0, -p.position.y / 1000.0];
                for k in 0..3 {
                    assert!((g[k] as f64 - want[k]).abs() < 1e-6, "{n}: {g:?} vs {want:?}");
                }
                assert!((*h as f64 - p.h / 1000.0).abs() < 1e-8);
            }
        }
    }
    let g = gltf::Gltf::from_slice(&file(&files, "assembly.glb").bytes).expect("assembly.glb validates");
    assert_eq!(g.nodes().count(), stage.pieces.len() + 1, "a node per piece and the screws");
    let screws = g.meshes().last().unwrap().primitives().next().unwrap();
    assert_eq!(screws.mode(), gltf::mesh::Mode::Points);
    assert_eq!(screws.get(&gltf::Semantic::Positions).unwrap().count(), stage.screws.len());
}

#[test]
fn the_assembly_alternates_sides_and_each_new_piece_attaches_to_what_is_placed() {
    for stage in [enneper(), tube()] {
        let order = assembly_order(stage);
        let placed: Vec<usize> = order.steps.iter().map(|s| s.piece).collect();
        let mut sorted = placed.clone();
        sorted.sort();
        assert_eq!(sorted, (0..stage.pieces.len()).collect::<Vec<_>>(), "every piece once");
        let count = |side| stage.pieces.iter().filter(|p| p.side == side).count();
        let alternating = 2 * count(Family::U).min(count(Family::V));
        for w in order.steps[..alternating].windows(2) {
            assert_ne!(w[0].side, w[1].side, "one piece of each side per step");
        }
        for s in &order.steps {
            assert_eq!(s.step, s.position.div_ceil(2));
            if s.position > 1 {
                assert!(s.overlap_with_placed_mm2 > 0.0, "piece {} is attached to nothing placed", s.piece);
            }
            // The greedy rule: no other candidate of its side overlapped more with what was placed.
            let before: Vec<usize> = placed[..s.position - 1].to_vec();
            let mine: f64 = before.iter().map(|&q| order.overlap_mm2[s.piece][q]).sum();
            for c in placed[s.position..].iter().filter(|&&c| stage.pieces[c].side == s.side) {
                let theirs: f64 = before.iter().map(|&q| order.overlap_mm2[*c][q]).sum();
                assert!(mine >= theirs || s.position <= 2, "piece {c} overlapped more than {}", s.piece);
            }
        }
        let drilled: usize = order.steps.iter().map(|s| s.screws.len()).sum();
        assert_eq!(drilled, stage.screws.len(), "every screw drilled once");
        for st in &order.steps {
            for &i in &st.screws {
                assert!(
                    stage.screws[i as usize].pieces.contains(&(st.piece as u32)),
                    "drilled with the later of its pieces"
                );
            }
        }
    }
    let files = all_files(enneper());
    let md = String::from_utf8(file(&files, "assembly.md").bytes.clone()).unwrap();
    eprintln!("{md}");
    assert!(md.contains("| # | step | piece |"));
    let json: serde_json::Value = serde_json::from_slice(&file(&files, "assembly.json").bytes).unwrap();
    assert_eq!(json["format"], "shellflow.assembly/1");
    assert_eq!(json["screws"].as_array().unwrap().len(), enneper().screws.len());
}

#[test]
fn print_point_frames_follow_the_tool_axis_option() {
    let stage = tube();
    let opts = ExportOptions {
        formats: vec![Format::PrintPoints],
        robot: RobotOptions { tool_axis: ToolAxis::AlongT, ..Default::default() },
        // A tool pointing up, away from the overhead robot: the frames are what this is about.
        strict: false,
        ..Default::default()
    };
    let files = export(stage, &opts).unwrap().files;
    let piece = &stage.pieces[0];
    let n = piece_name(piece);
    let doc: serde_json::Value =
        serde_json::from_slice(&file(&files, &format!("{n}/{n}_printpoints.json")).bytes).unwrap();
    for (i, p) in piece.points().enumerate().step_by(97) {
        let f = &doc[i.to_string()]["frame"];
        let v3 =
            |x: &serde_json::Value| DVec3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap());
        assert!((v3(&f["xaxis"]).cross(v3(&f["yaxis"])) - p.t.normalize()).length() < 1e-9);
    }
}

#[test]
fn options_read_from_json_with_defaults_for_what_is_left_out() {
    let o: ExportOptions =
        serde_json::from_str(r#"{"formats": ["urscript", "printpoints"], "robot": {"tool_length_mm": 180.0}}"#)
            .unwrap();
    assert_eq!(o.formats, [Format::UrScript, Format::PrintPoints]);
    assert_eq!(o.robot.tool_length_mm, 180.0);
    assert_eq!(o.robot.max_moves_per_part, 2000);
    assert_eq!(serde_json::from_str::<ExportOptions>("{}").unwrap(), ExportOptions::default());
    assert_eq!(ExportOptions::default().formats, Format::ALL);
    for f in Format::ALL {
        assert_eq!(Format::from_name(f.name()), Some(f));
    }
}
