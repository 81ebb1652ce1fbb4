//! Specifications of `partition.json` (the design brief's `shellflow.partition/1` contract):
//! parsed back, it has the contract's keys, every index is in range of the input file as read,
//! every face is in exactly one patch per side, strips cover their patch, and cuts are edges of
//! the file's faces, with welded vertices named by their first occurrence.

mod common;

use std::collections::BTreeSet;
use std::sync::Arc;

use serde_json::Value;
use shellflow_nodes::generate::{ellipsoid_umbilic, enneper};
use shellflow_nodes::mesh::{import, BuildOptions, ImportOptions, MeshFormat, SdqMesh};
use shellflow_nodes::partition::{
    to_partition_json, topological_cut, write_partition_json, Partition, TopoOptions, PARTITION_FORMAT,
};

/// The undirected edges of faces given as file vertex lists, with `canon` mapping each file
/// vertex to the one it is named by.
fn file_edges(faces: &[Vec<u32>], canon: impl Fn(u32) -> u32) -> BTreeSet<[u32; 2]> {
    let mut out = BTreeSet::new();
    for f in faces {
        for k in 0..f.len() {
            let (a, b) = (canon(f[k]), canon(f[(k + 1) % f.len()]));
            out.insert([a.min(b), a.max(b)]);
        }
    }
    out
}

fn u32s(v: &Value) -> Vec<u32> {
    v.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as u32).collect()
}

/// Checks `json` against the contract for a file of `vertices` vertices whose faces are
/// `faces` (file numbering, welded copies already mapped to their first occurrence).
fn check_contract(json: &Value, vertices: usize, faces: &[Vec<u32>], singular: &[(u32, u32)]) {
    assert_eq!(json["format"], PARTITION_FORMAT);
    assert_eq!(json["mesh"]["vertices"].as_u64().unwrap() as usize, vertices);
    assert_eq!(json["mesh"]["faces"].as_u64().unwrap() as usize, faces.len());
    let sing: Vec<(u32, u32)> = json["singularities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| (s["vertex"].as_u64().unwrap() as u32, s["valence"].as_u64().unwrap() as u32))
        .collect();
    assert_eq!(sing, singular);
    let edges = file_edges(faces, |v| v);
    for side in ["U", "V"] {
        let s = &json["sides"][side];
        let cuts = s["cuts"].as_array().unwrap();
        let mut seen = BTreeSet::new();
        for c in cuts {
            let [a, b]: [u32; 2] = u32s(c).try_into().unwrap();
            assert!(a < b && (b as usize) < vertices, "{side}: cut [{a}, {b}]");
            assert!(edges.contains(&[a, b]), "{side}: cut [{a}, {b}] is not an edge of the file's faces");
            assert!(seen.insert([a, b]), "{side}: cut [{a}, {b}] listed twice");
        }
        let mut count = vec![0u32; faces.len()];
        for patch in s["patches"].as_array().unwrap() {
            let pf = u32s(&patch["faces"]);
            for &f in &pf {
                count[f as usize] += 1;
            }
            let mut from_strips: Vec<u32> = patch["strips"].as_array().unwrap().iter().flat_map(u32s).collect();
            from_strips.sort_unstable();
            assert_eq!(from_strips, pf, "{side}: the strips cover their patch once");
            assert!(patch["strips"].as_array().unwrap().iter().all(|st| !st.as_array().unwrap().is_empty()));
        }
        assert!(count.iter().all(|&c| c == 1), "{side}: every face in exactly one patch");
    }
}

fn partition(mesh: SdqMesh) -> Partition {
    topological_cut(&Arc::new(mesh), &TopoOptions::default()).unwrap()
}

#[test]
fn the_json_of_a_generated_surface_follows_the_contract() {
    let raw = enneper(2, 300.0, 6).unwrap();
    let faces = raw.faces.clone();
    let n = raw.positions.len();
    let p = partition(SdqMesh::build(raw, &BuildOptions::default()).unwrap());
    let json = to_partition_json(&p);
    check_contract(&json, n, &faces, &[(0, 6)]);
    assert_eq!(json["sides"]["U"]["patches"].as_array().unwrap().len(), 3);
    // Strips are listed in print order, as in the partition.
    let first = &p.sides[0].patches[0].strips[0].faces;
    assert_eq!(u32s(&json["sides"]["U"]["patches"][0]["strips"][0]), *first);
}

#[test]
fn the_json_reports_the_d2_overlap() {
    let raw = ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 8, 200.0).unwrap();
    let faces = raw.faces.clone();
    let n = raw.positions.len();
    let p = partition(SdqMesh::build(raw, &BuildOptions::default()).unwrap());
    let json = to_partition_json(&p);
    check_contract(&json, n, &faces, &[(0, 2)]);
    let o = &json["d2_overlaps"][0];
    assert_eq!(o["vertex"], 0);
    assert_eq!(o["edges"].as_array().unwrap().len(), 6);
    assert_eq!(o["per_separatrix"]["U"], 3);
    assert_eq!(json["shared_edges"].as_array().unwrap().len(), 6);
}

#[test]
fn a_welded_vertex_is_named_by_its_first_occurrence_in_the_file() {
    // Six quads around a centre that the file repeats once per face (vertices 13..=18, 1-based),
    // after the spokes and rims: the weld makes one D6 named by file vertex 12 (0-based).
    let mut obj = String::new();
    for k in 0..6 {
        let a = std::f64::consts::TAU * k as f64 / 6.0;
        let b = a + std::f64::consts::PI / 6.0;
        obj += &format!("v {} {} 0\nv {} {} 0\n", a.cos(), a.sin(), 2.0 * b.cos(), 2.0 * b.sin());
    }
    for _ in 0..6 {
        obj += "v 0 0 0\n";
    }
    let mut faces = Vec::new();
    for k in 0..6u32 {
        let (s, r, s1, c) = (2 * k, 2 * k + 1, 2 * ((k + 1) % 6), 12 + k);
        obj += &format!("f {} {} {} {}\n", c + 1, s + 1, r + 1, s1 + 1);
        faces.push(vec![12, s, r, s1]); // the centre named by its first occurrence
    }
    let mesh = import(obj.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).unwrap();
    let p = partition(mesh);
    let mut bytes = Vec::new();
    write_partition_json(&p, &mut bytes).unwrap();
    let json: Value = serde_json::from_slice(&bytes).unwrap();
    check_contract(&json, 18, &faces, &[(12, 6)]);
    for side in ["U", "V"] {
        let cuts = json["sides"][side]["cuts"].as_array().unwrap();
        assert_eq!(cuts.len(), 3);
        assert!(cuts.iter().all(|c| u32s(c).contains(&12)), "{side}: every spoke cut starts at the centre");
    }
}

#[test]
fn the_json_of_every_real_mesh_follows_the_contract() {
    let mut files = Vec::new();
    if let Some(dir) = common::shared_dir("sdq") {
        files.extend(std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()));
    }
    files.extend(std::fs::read_dir(common::repo_data().join("sdq")).unwrap().map(|e| e.unwrap().path()));
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let format = MeshFormat::from_path(&path).unwrap();
        let raw = shellflow_nodes::mesh::read(&bytes, format).unwrap();
        let mesh = import(&bytes, format, &ImportOptions::default()).unwrap();
        // File faces with each vertex renamed to the first occurrence of its welded class.
        let first: std::collections::HashMap<u32, u32> =
            (0..mesh.num_vertices() as u32).map(|v| (v, mesh.file_vertex(v))).collect();
        let mut canon = vec![u32::MAX; raw.positions.len()];
        for (f, face) in raw.faces.iter().enumerate() {
            for (k, &v) in face.iter().enumerate() {
                canon[v as usize] = first[&mesh.faces[f][k]];
            }
        }
        let faces: Vec<Vec<u32>> = raw.faces.iter().map(|f| f.iter().map(|&v| canon[v as usize]).collect()).collect();
        let singular: Vec<(u32, u32)> =
            mesh.singularities.iter().map(|s| (mesh.file_vertex(s.vertex), s.valence)).collect();
        let n = mesh.source_vertices;
        let json = to_partition_json(&partition(mesh));
        check_contract(&json, n, &faces, &singular);
    }
}
