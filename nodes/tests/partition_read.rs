//! Specifications of reading a `partition.json` back (`read_partition_json`, the
//! `ImportPartition` node): a file written for a mesh reads as the same partition of that mesh;
//! its cuts are what counts (patches are derived again); a file for another mesh, a cut that is
//! not an edge, a vertex that names nothing and broken JSON are refused with the side, the cut
//! and the vertices, or the line and column.

mod common;

use std::sync::Arc;

use shellflow_nodes::generate::{ellipsoid_umbilic, enneper};
use shellflow_nodes::mesh::{import, BuildOptions, Family, ImportOptions, MeshFormat, SdqMesh};
use shellflow_nodes::partition::{
    check_feasibility, read_partition_json, to_partition_json, topological_cut, Partition, PartitionFileError,
    TopoOptions,
};

fn generated(raw: shellflow_nodes::mesh::RawMesh) -> Arc<SdqMesh> {
    Arc::new(SdqMesh::build(raw, &BuildOptions::default()).unwrap())
}

fn written(p: &Partition) -> Vec<u8> {
    serde_json::to_vec(&to_partition_json(p)).unwrap()
}

fn assert_same_sides(name: &str, a: &Partition, b: &Partition) {
    for k in 0..2 {
        assert_eq!(a.sides[k].cut, b.sides[k].cut, "{name}: cuts of side {k}");
        assert_eq!(a.sides[k].face_patch, b.sides[k].face_patch, "{name}: patches of side {k}");
        assert_eq!(a.sides[k].patches, b.sides[k].patches, "{name}: strips of side {k}");
    }
    assert_eq!(a.shared_edges, b.shared_edges, "{name}");
}

#[test]
fn a_written_partition_reads_back_as_the_same_partition() {
    let mut meshes = vec![
        ("enneper".to_string(), generated(enneper(2, 300.0, 6).unwrap())),
        ("ellipsoid D2".to_string(), generated(ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 10, 200.0).unwrap())),
        ("D8 with four holes".to_string(), generated(common::d8_four_holes())),
    ];
    for entry in std::fs::read_dir(common::repo_data().join("sdq")).unwrap() {
        let path = entry.unwrap().path();
        meshes.push((path.display().to_string(), Arc::new(common::load(&path).unwrap())));
    }
    for (name, mesh) in &meshes {
        let p = topological_cut(mesh, &TopoOptions::default()).unwrap();
        let q = read_partition_json(mesh, &written(&p), 3).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_same_sides(name, &p, &q);
        assert_eq!(q.d2_overlaps, p.d2_overlaps, "{name}: the D2 overlaps are found again");
        assert!(check_feasibility(&q, 3).is_feasible(), "{name}");
    }
}

#[test]
fn welded_vertices_are_read_by_the_name_the_file_gives_them() {
    // The OBJ repeats every vertex of its second quad: welding keeps the first occurrences,
    // and partition.json names vertices by them.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 1 0 0\nv 1 1 0\n\
               f 1 2 3 4\nf 7 5 6 8\n";
    let mesh = Arc::new(import(obj.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).unwrap());
    assert_eq!(mesh.num_vertices(), 6);
    let shared_side = mesh.edge_between(1, 2).unwrap();
    let p = Partition::from_cuts(&mesh, [vec![shared_side], Vec::new()]).unwrap();
    let q = read_partition_json(&mesh, &written(&p), 3).unwrap();
    assert_same_sides("two quads", &p, &q);
    // File vertex 6 (0-based) was welded into 1: it names nothing.
    let file = br#"{"format": "shellflow.partition/1", "mesh": {"vertices": 8, "faces": 2},
                    "sides": {"U": {"cuts": [[6, 7]]}, "V": {"cuts": []}}}"#;
    let e = read_partition_json(&mesh, file, 3).unwrap_err();
    assert!(matches!(e, PartitionFileError::NoSuchVertex { side: "U", index: 0, vertex: 6, .. }), "{e:?}");
    assert!(e.to_string().contains("welded into an earlier one"), "{e}");
}

#[test]
fn a_file_for_another_mesh_or_with_bad_cuts_is_refused_with_the_place() {
    let mesh = generated(enneper(2, 300.0, 4).unwrap());
    let n = mesh.source_vertices;
    let f = mesh.num_faces();
    let doc = |vertices: usize, u: &str, v: &str| {
        format!(
            r#"{{"format": "shellflow.partition/1", "mesh": {{"vertices": {vertices}, "faces": {f}}},
                 "sides": {{"U": {{"cuts": {u}, "patches": [{{"faces": [1, 2]}}]}}, "V": {{"cuts": {v}}}}}}}"#
        )
    };
    let refused = |text: String| read_partition_json(&mesh, text.as_bytes(), 3).unwrap_err().to_string();

    assert_eq!(
        refused(doc(n + 1, "[]", "[]")),
        format!(
            "the file partitions a mesh of {} vertices and {f} faces, but this mesh has {n} vertices and {f} faces \
             (as read from its file)",
            n + 1
        )
    );
    let e = refused(doc(n, "[]", &format!("[[0, 1], [0, {n}]]")));
    assert_eq!(
        e,
        format!("side V, cut 1 ([0, {n}]): vertex {n} does not exist (the mesh has {n} vertices, 0..{})", n - 1)
    );
    // Two vertices of one face, but diagonally opposite: no edge.
    let [a, _, c, _] = mesh.faces[0].map(|v| mesh.file_vertex(v));
    let e = refused(doc(n, &format!("[[{a}, {c}]]"), "[]"));
    assert_eq!(e, format!("side U, cut 0 ([{a}, {c}]): vertices {a} and {c} are not joined by an edge of the mesh"));
    assert!(refused(doc(n, "[[1, 1]]", "[]")).contains("are not joined by an edge"));
    // Not this format, not JSON, not the right shape.
    assert!(refused(doc(n, "[]", "[]").replace("partition/1", "partition/2")).contains("is `shellflow.partition/2`"));
    assert_eq!(
        refused("{\n  \"format\": 12\n}".into()),
        "line 2, column 14: invalid type: integer `12`, expected a string"
    );
    assert!(refused(doc(n, "[[1, 2, 3]]", "[]")).starts_with("line 2, column"));
    assert!(refused(doc(n, "[[-1, 2]]", "[]")).starts_with("line 2, column"));
}

#[test]
fn a_hand_edited_file_reads_as_its_cuts_say() {
    // Remove side U's cuts: the listed patches are stale, the cuts decide.
    let mesh = generated(enneper(2, 300.0, 4).unwrap());
    let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    let mut json = to_partition_json(&p);
    json["sides"]["U"]["cuts"] = serde_json::json!([]);
    let q = read_partition_json(&mesh, json.to_string().as_bytes(), 3).unwrap();
    assert!(q.side(Family::U).cut.is_empty());
    assert_eq!(q.side(Family::U).patches.len(), 1);
    assert_eq!(q.side(Family::V), p.side(Family::V));
    // One patch around a D6 is not printable, and the check says so.
    assert!(!check_feasibility(&q, 3).is_feasible());
}
