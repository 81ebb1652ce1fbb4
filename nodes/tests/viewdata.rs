//! Specs of the viewer's scenes (`viewdata`): a scene carries exactly what the stage output
//! holds — every vertex, face and edge of the mesh with its family, each side's patches and cuts
//! as the partition has them, every piece's paths point for point — in a frame the page can put
//! back on the mesh.

#[path = "fab_util/mod.rs"]
mod fab_util;

use std::collections::HashSet;
use std::sync::Arc;

use fab_util::{build, load_fit, mesh_files, run_layout, Options};
use glam::DVec3;
use shellflow_engine::Value;
use shellflow_nodes::fab::{Layout, PieceStage};
use shellflow_nodes::generate;
use shellflow_nodes::geometric::{angle_cut, size_cut, AngleOptions, SizeOptions};
use shellflow_nodes::mesh::{Family, SdqMesh};
use shellflow_nodes::partition::{topological_cut, Partition, TopoOptions};
use shellflow_nodes::viewdata::{scene_of, scene_within, SceneData, SCENE_FORMAT};

fn partition(mesh: SdqMesh, gamma_deg: f64) -> Partition {
    let mesh = Arc::new(mesh);
    let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    let (p, _) = size_cut(&p, &SizeOptions::default()).unwrap();
    angle_cut(&p, &AngleOptions { gamma_deg, ..Default::default() }).unwrap().0
}

/// The unordered vertex pairs of a flat pair list.
fn pairs(flat: &[u32]) -> HashSet<(u32, u32)> {
    flat.chunks(2).map(|p| (p[0].min(p[1]), p[0].max(p[1]))).collect()
}

fn edge_pairs(mesh: &SdqMesh, edges: impl IntoIterator<Item = u32>) -> HashSet<(u32, u32)> {
    edges
        .into_iter()
        .map(|e| {
            let [a, b] = mesh.edges[e as usize];
            (a.min(b), a.max(b))
        })
        .collect()
}

fn assert_mesh_layer(name: &str, scene: &SceneData, mesh: &SdqMesh) {
    let m = &scene.mesh;
    assert_eq!(m.positions.len(), 3 * mesh.num_vertices(), "{name}");
    assert_eq!(m.quads.len(), 4 * mesh.num_faces(), "{name}");
    for (f, face) in mesh.faces.iter().enumerate() {
        assert_eq!(&m.quads[4 * f..4 * f + 4], face, "{name}: face {f}");
    }
    for (v, p) in mesh.positions.iter().enumerate() {
        let q = DVec3::new(m.positions[3 * v] as f64, m.positions[3 * v + 1] as f64, m.positions[3 * v + 2] as f64);
        assert!(q.distance(*p) < 1e-3, "{name}: vertex {v} at {q} not {p}");
    }
    let of_family =
        |f: Family| edge_pairs(mesh, (0..mesh.num_edges() as u32).filter(|&e| mesh.edge_family[e as usize] == f));
    assert_eq!(pairs(&m.edges_u), of_family(Family::U), "{name}: U edges");
    assert_eq!(pairs(&m.edges_v), of_family(Family::V), "{name}: V edges");
    assert_eq!(m.edges_u.len() + m.edges_v.len(), 2 * mesh.num_edges(), "{name}: every edge once");
    let marks: Vec<(u32, u32)> = m.singularities.iter().map(|s| (s.vertex, s.valence)).collect();
    let expected: Vec<(u32, u32)> = mesh.singularities.iter().map(|s| (s.vertex, s.valence)).collect();
    assert_eq!(marks, expected, "{name}: singularities");
}

#[test]
fn a_mesh_scene_has_every_vertex_face_and_edge_with_its_family() {
    let mesh = build(generate::enneper(2, 300.0, 6).unwrap());
    let scene = scene_of(&Value::new(mesh.clone()).unwrap()).unwrap();
    assert_eq!(scene.format, SCENE_FORMAT);
    assert_eq!(scene.data_type, "Mesh");
    assert!(scene.partition.is_none() && scene.pieces.is_empty());
    assert_mesh_layer("enneper", &scene, &mesh);
    assert_eq!(scene.mesh.singularities.iter().filter(|s| s.valence == 6).count(), 1);
}

#[test]
fn a_partition_scene_shows_each_sides_patches_and_cuts_as_the_partition_has_them_on_every_mesh() {
    let mut checked = Vec::new();
    let mut meshes: Vec<(String, SdqMesh)> = mesh_files()
        .iter()
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), load_fit(p, 300.0)))
        .collect();
    meshes.push(("ellipsoid (D2)".into(), build(generate::ellipsoid_umbilic([3.0, 2.0, 1.0], 0.7, 8, 250.0).unwrap())));
    for (name, mesh) in meshes {
        let p = partition(mesh, 90.0);
        let scene = scene_of(&Value::new(p.clone()).unwrap()).unwrap();
        assert_eq!(scene.data_type, "Partition");
        assert_mesh_layer(&name, &scene, &p.mesh);
        let layer = scene.partition.as_ref().unwrap();
        assert_eq!(layer.d2_overlaps, p.d2_overlaps.len(), "{name}");
        for (k, family) in Family::BOTH.iter().enumerate() {
            let (side, shown) = (p.side(*family), &layer.sides[k]);
            assert_eq!(shown.family, family.name());
            assert_eq!(shown.patches, side.patches.len(), "{name} {family:?}");
            assert_eq!(shown.face_patch, side.face_patch, "{name} {family:?}: every face in its patch");
            let shared: HashSet<u32> = p.shared_edges.iter().copied().collect();
            let only = side.cut.iter().copied().filter(|e| !shared.contains(e));
            let both = side.cut.iter().copied().filter(|e| shared.contains(e));
            assert_eq!(pairs(&shown.cut), edge_pairs(&p.mesh, only), "{name} {family:?}: cut on this side only");
            assert_eq!(pairs(&shown.shared), edge_pairs(&p.mesh, both), "{name} {family:?}: cut on both sides");
            let unsupported: usize = side.patches.iter().map(|q| q.unsupported.len()).sum();
            assert_eq!(shown.unsupported_faces.len(), unsupported, "{name} {family:?}");
        }
        checked.push(format!("{name}: {}+{} patches", layer.sides[0].patches, layer.sides[1].patches));
    }
    eprintln!("{}", checked.join("\n"));
}

#[test]
fn piece_scenes_carry_every_path_point_and_put_each_piece_back_on_the_mesh() {
    let mesh = build(generate::enneper(2, 300.0, 6).unwrap());
    let p = partition(mesh, 90.0);
    let chain = run_layout(Layout::from_partition(&p), &Options::default()).unwrap();
    let stages: Vec<(&str, Value, &[shellflow_nodes::fab::Piece])> = vec![
        ("Paths", Value::new(chain.paths.clone()).unwrap(), chain.paths.pieces()),
        ("Shells", Value::new(chain.gaps.clone()).unwrap(), chain.gaps.pieces()),
        ("OrientedPieces", Value::new(chain.oriented.clone()).unwrap(), chain.oriented.pieces()),
        ("SupportedPieces", Value::new(chain.supported.clone()).unwrap(), chain.supported.pieces()),
        ("Pieces", Value::new(chain.fab.clone()).unwrap(), chain.fab.pieces()),
    ];
    for (data_type, value, pieces) in stages {
        let scene = scene_of(&value).unwrap();
        assert_eq!(scene.data_type, data_type);
        assert_eq!(scene.pieces.len(), pieces.len(), "{data_type}");
        assert!(scene.decimated.is_none());
        for (shown, piece) in scene.pieces.iter().zip(pieces) {
            let what = format!("{data_type} {}", shown.name);
            assert_eq!(shown.side, piece.side.name());
            assert_eq!(shown.paths.len(), piece.paths.len(), "{what}");
            for (a, b) in shown.paths.iter().zip(&piece.paths) {
                assert_eq!(a.points.len(), 3 * b.points.len(), "{what}");
                assert_eq!(a.h.len(), b.points.len());
                assert_eq!(
                    a.segment.iter().map(|&s| s as usize).collect::<Vec<_>>(),
                    b.points.iter().map(|q| q.segment.index()).collect::<Vec<_>>(),
                    "{what}: move types"
                );
            }
            // `to_mesh` takes the piece's frame back to the mesh: its first point lands where
            // the inverse transform puts it.
            let q = piece.paths[0].points[0].position;
            let m = glam::Mat4::from_cols_array(&shown.to_mesh).as_dmat4();
            let back = m.transform_point3(q);
            assert!(back.distance(piece.transform.inverse().apply(q)) < 1e-3, "{what}");
            assert_eq!(shown.on_plate, piece.checks.orient.is_some(), "{what}");
            assert_eq!(shown.wall.is_some(), piece.wall.is_some(), "{what}");
            assert!(shown.failures.is_empty(), "{what}: {:?}", shown.failures);
        }
        // Read back from the pieces, each face is in the patch of the piece holding it, and
        // every edge shown as cut is cut in the partition.
        let layer = scene.partition.as_ref().unwrap();
        for (k, family) in Family::BOTH.iter().enumerate() {
            let side = p.side(*family);
            for piece in pieces.iter().filter(|q| q.side == *family) {
                for &f in &piece.faces {
                    assert_eq!(layer.sides[k].face_patch[f as usize], side.face_patch[f as usize], "{data_type}");
                }
            }
            let cut = edge_pairs(&p.mesh, side.cut.iter().copied());
            let shown: HashSet<(u32, u32)> =
                pairs(&layer.sides[k].cut).union(&pairs(&layer.sides[k].shared)).copied().collect();
            assert!(shown.is_subset(&cut), "{data_type} {family:?}: {:?}", shown.difference(&cut).collect::<Vec<_>>());
            assert!(!shown.is_empty() || side.patches.len() == 1, "{data_type} {family:?}: the cuts between pieces");
        }
    }
    let fab = scene_of(&Value::new(chain.fab.clone()).unwrap()).unwrap();
    assert_eq!(fab.screws.len(), 3 * chain.fab.screws.len());
    assert!(fab.ranges.h[0] > 0.0 && fab.ranges.h[0] <= fab.ranges.h[1], "{:?}", fab.ranges);
}

#[test]
fn a_scene_over_its_point_budget_keeps_every_kth_wall_path_and_says_so() {
    let mesh = build(generate::enneper(2, 300.0, 6).unwrap());
    let chain = run_layout(Layout::from_partition(&partition(mesh, 90.0)), &Options::default()).unwrap();
    let value = Value::new(chain.fab.clone()).unwrap();
    let total: usize = chain.fab.pieces().iter().flat_map(|p| &p.paths).map(|p| p.points.len()).sum();
    let scene = scene_within(&value, total / 3).unwrap();
    let decimated = scene.decimated.as_ref().expect("decimated");
    assert_eq!(decimated.path_points, total);
    assert_eq!(decimated.wall_path_stride, total.div_ceil(total / 3));
    for (shown, piece) in scene.pieces.iter().zip(chain.fab.pieces()) {
        let walls = piece.wall_paths().count();
        let kept = shown.paths.iter().filter(|p| p.kind == "wall").count();
        assert_eq!(kept, walls.div_ceil(decimated.wall_path_stride), "{}", shown.name);
        assert_eq!(shown.paths.len() - kept, piece.paths.len() - walls, "support paths all kept");
    }
}

/// A packed scene read back as JSON: each `{"$buffer", "offset", "count"}` replaced by its values.
fn unpack(bytes: &[u8]) -> serde_json::Value {
    let length = u32::from_le_bytes(bytes[..4].try_into().unwrap()) as usize;
    let mut header: serde_json::Value = serde_json::from_slice(&bytes[4..4 + length]).unwrap();
    let binary = &bytes[(4 + length).next_multiple_of(4)..];
    fn revive(v: &mut serde_json::Value, binary: &[u8]) {
        match v {
            serde_json::Value::Array(items) => items.iter_mut().for_each(|x| revive(x, binary)),
            serde_json::Value::Object(map) if map.contains_key("$buffer") => {
                let (offset, count) =
                    (map["offset"].as_u64().unwrap() as usize, map["count"].as_u64().unwrap() as usize);
                assert_eq!(offset % 4, 0, "every array starts at a multiple of 4 bytes");
                let word = |i: usize| <[u8; 4]>::try_from(&binary[offset + 4 * i..offset + 4 * i + 4]).unwrap();
                let values: Vec<serde_json::Value> = match map["$buffer"].as_str().unwrap() {
                    "f32" => (0..count).map(|i| f32::from_le_bytes(word(i)).into()).collect(),
                    "u32" => (0..count).map(|i| u32::from_le_bytes(word(i)).into()).collect(),
                    "u16" => (0..count)
                        .map(|i| u16::from_le_bytes([binary[offset + 2 * i], binary[offset + 2 * i + 1]]).into())
                        .collect(),
                    "u8" => binary[offset..offset + count].iter().map(|&b| b.into()).collect(),
                    other => panic!("unknown array type {other}"),
                };
                *v = values.into();
            }
            serde_json::Value::Object(map) => map.values_mut().for_each(|x| revive(x, binary)),
            _ => {}
        }
    }
    revive(&mut header, binary);
    header
}

/// Equal as the page reads them: numbers compared as `f32`.
fn same(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => assert_eq!(x.as_f64().unwrap() as f32, y.as_f64().unwrap() as f32, "{at}"),
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            x.iter().zip(y).enumerate().for_each(|(i, (x, y))| same(x, y, &format!("{at}[{i}]")));
        }
        (Object(x), Object(y)) => {
            assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>(), "{at}");
            x.iter().for_each(|(k, v)| same(v, &y[k], &format!("{at}.{k}")));
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn a_packed_scene_holds_the_same_scene_as_its_json_in_fewer_bytes() {
    use shellflow_nodes::viewdata::{encode_json, encode_packed};
    let mesh = build(generate::enneper(2, 600.0, 24).unwrap());
    let p = partition(mesh.clone(), 90.0);
    let chain = run_layout(Layout::from_partition(&p), &Options::default()).unwrap();
    for value in [Value::new(mesh).unwrap(), Value::new(p).unwrap(), Value::new(chain.fab).unwrap()] {
        let scene = scene_of(&value).unwrap();
        let (json, packed) = (encode_json(&scene), encode_packed(&scene));
        same(&unpack(&packed), &serde_json::from_slice(&json).unwrap(), value.type_name());
        eprintln!("{}: {} bytes packed, {} as JSON", value.type_name(), packed.len(), json.len());
        assert!(
            packed.len() * 5 < json.len() * 4,
            "{}: {} bytes packed, {} as JSON",
            value.type_name(),
            packed.len(),
            json.len()
        );
    }
}
