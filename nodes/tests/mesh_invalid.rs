//! Specifications of what import refuses, and how it says so: every file of the shared
//! `invalid/` folder (and the project's copy of the MIT-licensed one), plus a small mesh
//! written in the test for each other defect. Each error must name the place and the defect.

mod common;

use glam::DVec3;
use shellflow_nodes::mesh::{
    import, BuildOptions, ImportOptions, Location, MeshError, MeshErrorKind, MeshFormat, RawMesh, SdqMesh,
};

fn off(text: &str) -> MeshError {
    import(text.as_bytes(), MeshFormat::Off, &ImportOptions::default()).expect_err("should be refused")
}

fn obj(text: &str) -> MeshError {
    import(text.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).expect_err("should be refused")
}

fn build(raw: RawMesh) -> MeshError {
    SdqMesh::build(raw, &BuildOptions::default()).expect_err("should be refused")
}

fn says(e: &MeshError, parts: &[&str]) {
    let msg = e.to_string();
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} should contain {p:?}");
    }
}

fn raw(positions: &[[f64; 3]], faces: &[&[u32]]) -> RawMesh {
    RawMesh {
        positions: positions.iter().map(|p| DVec3::from_array(*p)).collect(),
        faces: faces.iter().map(|f| f.to_vec()).collect(),
    }
}

// ---- the files of the shared invalid folder ----

fn shared_invalid(name: &str) -> Option<MeshError> {
    let path = common::shared_file(&format!("invalid/{name}"))?;
    Some(common::load(&path).expect_err("should be refused"))
}

#[test]
fn the_quadwild_remesher_output_is_refused_for_its_19_valence_3_and_27_valence_5_vertices() {
    let Some(e) = shared_invalid("quadwild_joint_odd_valence.obj") else { return };
    says(&e, &["interior vertices of odd valence", "19 interior vertices of valence 3 (", "27 of valence 5 ("]);
    assert!(matches!(e.kind, MeshErrorKind::OddValence { .. }));
}

#[test]
fn the_closed_box_torus_is_refused_for_its_valence_3_and_5_vertices() {
    let Some(e) = shared_invalid("boxtorus_odd_valence.off") else { return };
    says(&e, &["interior vertices of odd valence", "8 interior vertices of valence 3 (0, 3, 12,", "8 of valence 5 ("]);
}

#[test]
fn the_cylinder_is_refused_for_its_interior_20_gon_caps() {
    let Some(e) = shared_invalid("cylinder_ngon_caps.obj") else { return };
    says(&e, &["is a 20-gon (20 sides) inside the mesh", "2 of the 202 faces are not quads", "all-quad SDQ"]);
    assert!(matches!(e.location, Location::Face(_)));
}

#[test]
fn the_cross_vault_is_refused_for_its_interior_triangles() {
    let p = common::repo_data().join("invalid/crossvault_interior_triangles.obj");
    let e = common::load(&p).expect_err("should be refused");
    says(&e, &["face 4 is a triangle (3 sides) inside the mesh", "56 of the 224 faces are not quads"]);
    assert_eq!(e.location, Location::Face(4));
}

#[test]
fn the_enneper_triangle_mesh_is_refused_as_a_triangle_mesh_not_an_sdq_mesh() {
    let Some(e) = shared_invalid("enneper_triangles.obj") else { return };
    says(
        &e,
        &["is a triangle (3 sides)", "all 7516 faces are triangles: this is a triangle mesh", "not an SDQ quad mesh"],
    );
}

#[test]
fn every_file_in_the_shared_invalid_folder_is_refused_and_has_a_specification() {
    let Some(dir) = common::shared_dir("invalid") else { return };
    let known = [
        "quadwild_joint_odd_valence.obj",
        "cylinder_ngon_caps.obj",
        "boxtorus_odd_valence.off",
        "crossvault_interior_triangles.obj",
        "enneper_triangles.obj",
    ];
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(known.contains(&name.as_str()), "{name} has no test of its message yet");
        assert!(common::load(&p).is_err(), "{name} must be refused");
    }
}

// ---- reading ----

#[test]
fn an_empty_file_or_one_without_faces_is_refused() {
    for text in ["", "  \n\n"] {
        assert_eq!(obj(text).kind, MeshErrorKind::Empty, "{text:?}");
        assert_eq!(obj(text).to_string(), "the file is empty");
    }
    says(&obj("# only a comment\n"), &["no vertices and no faces"]);
    assert_eq!(off("").kind, MeshErrorKind::Empty);
    says(&obj("v 0 0 0\nv 1 0 0\n"), &["no faces", "2 vertices"]);
    says(&off("OFF\n2 0 0\n0 0 0\n1 0 0\n"), &["no faces", "2 vertices"]);
}

#[test]
fn an_off_file_that_fits_neither_numbering_is_refused() {
    // Index 0 and index 6 (the vertex count) both used: neither 0-based nor 1-based. (A file
    // that fits only a 1-based reading is read as one: see mesh_one_based.)
    let e = off("OFF\n6 2 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n4 0 1 4 3\n4 2 3 6 5\n");
    assert_eq!(e.location, Location::Face(1));
    assert_eq!(e.to_string(), "face 1 (line 10) refers to vertex 6, but the file has 6 vertices (indices 0..5)");
}

#[test]
fn an_out_of_range_index_in_a_0_based_off_file_gets_no_1_based_hint() {
    let e = off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 7\n");
    assert_eq!(e.to_string(), "face 0 (line 7) refers to vertex 7, but the file has 4 vertices (indices 0..3)");
    says(&off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 -2 3\n"), &["vertex -2", "cannot be negative"]);
}

#[test]
fn obj_indices_out_of_range_are_refused_with_their_line() {
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    let e = obj(&format!("{quad}f 1 2 3 9\n"));
    assert_eq!(e.location, Location::Face(0));
    says(&e, &["face 0 (line 5) refers to vertex 9", "the file has 4 vertices (1..4)"]);
    says(&obj(&format!("{quad}f 0 1 2 3\n")), &["face 0 (line 5)", "vertex index 0, which OBJ does not allow"]);
    says(&obj(&format!("{quad}f -1 -2 -3 -7\n")), &["face 0 (line 5) refers to vertex -7", "before the first vertex"]);
    says(&obj(&format!("{quad}vt 0 0\nf 1/1 2/5 3/1 4/1\n")), &["line 6", "texture coordinates number 5"]);
    says(&obj(&format!("{quad}f 1 2 3 x\n")), &["line 5", "cannot read `x`"]);
    says(&obj(&format!("{quad}f 1 2\n")), &["face 0 (line 5) has only 2 vertices"]);
}

#[test]
fn a_non_finite_coordinate_is_refused_naming_the_vertex_and_its_line() {
    let e = obj("v 0 0 0\n# comment\nv nan 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    assert_eq!(e.location, Location::Vertex(1));
    says(&e, &["vertex 1 (line 3) has a non-finite coordinate (NaN, 0, 0)"]);
    let e = off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 inf 0\n0 1 0\n4 0 1 2 3\n");
    says(&e, &["vertex 2 (line 5) has a non-finite coordinate (1, inf, 0)"]);
    let e = build(raw(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, f64::NAN], [0.0, 1.0, 0.0]], &[&[0, 1, 2, 3]]));
    says(&e, &["vertex 2 has a non-finite coordinate"]);
}

#[test]
fn malformed_records_are_refused_with_their_line() {
    says(&obj("v 0 0 0\nv 1 0\nv 1 1 0\nf 1 2 3\n"), &["line 2", "cannot read the vertex record `v 1 0`"]);
    says(&off("OFF\n3 1 0\n0 0 0\n1 zero 0\n1 1 0\n3 0 1 2\n"), &["line 4", "vertex 1", "`zero`"]);
    says(&off("OFF\n3 2 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n"), &["header promises 2 faces", "ends after 1"]);
    says(&off("OFF\n4 1 0\n0 0 0\n1 0 0\n"), &["header promises 4 vertices", "ends after 2"]);
    says(&off("PLY\n"), &["line 1", "expected an OFF header", "`PLY`"]);
}

#[test]
fn binary_and_homogeneous_off_files_are_refused_as_unsupported() {
    says(&off("OFF BINARY\n"), &["not supported", "binary OFF"]);
    says(&off("4OFF\n1 1 0\n0 0 0 1\n"), &["not supported", "homogeneous"]);
}

// ---- degenerate faces ----

#[test]
fn a_face_using_a_vertex_twice_is_refused() {
    let e = off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 1 2\n");
    assert_eq!(e.location, Location::Face(0));
    says(&e, &["face 0 uses vertex 1 twice (a degenerate face)"]);
}

#[test]
fn a_face_of_zero_area_is_refused() {
    let e = off("OFF\n4 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 0\n4 0 1 2 3\n");
    says(&e, &["face 0 has zero area", "a degenerate face"]);
}

#[test]
fn welding_that_collapses_a_face_is_refused_naming_the_two_vertices() {
    let e = off("OFF\n5 1 0\n0 0 0\n1 0 0\n1 1e-12 0\n1 1 0\n0 1 0\n5 0 1 2 3 4\n");
    says(&e, &["face 0 collapses when duplicate vertices are welded", "vertices 1 and 2", "set it to 0"]);
}

// ---- topology ----

fn grid_positions(nx: u32, ny: u32) -> Vec<[f64; 3]> {
    common::grid(nx, ny).positions.iter().map(|p| p.to_array()).collect()
}

#[test]
fn an_edge_with_three_faces_is_refused_naming_the_edge_and_the_faces() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
    ];
    let e = build(raw(&p, &[&[0, 1, 2, 3], &[1, 0, 5, 4], &[0, 1, 6, 7]]));
    assert_eq!(e.location, Location::Edge(0, 1));
    says(&e, &["edge (0, 1) is shared by 3 faces (0, 1, 2)", "at most two"]);
}

#[test]
fn a_flipped_face_is_refused_naming_the_edge_and_both_faces() {
    let mut m = common::grid(2, 2);
    m.faces[3].reverse();
    let e = build(m);
    let MeshErrorKind::InconsistentOrientation { face_a, face_b, a, b } = e.kind.clone() else {
        panic!("expected an orientation error, got {e}")
    };
    assert!(face_b == 3 && (face_a == 1 || face_a == 2), "{e}");
    says(&e, &[&format!("faces {face_a} and 3 both run along edge ({a}, {b}) in the same direction"), "flipped"]);
    assert!(matches!(e.location, Location::Edge(..)));
}

#[test]
fn a_moebius_strip_is_refused_as_a_surface_that_cannot_be_oriented() {
    // a ring of 6 quads whose last one joins the first with a half twist
    let n = 6u32;
    let mut m = common::ring(n);
    let last = m.faces.len() - 1;
    m.faces[last] = vec![2 * (n - 1), 1, 0, 2 * (n - 1) + 1];
    says(&build(m), &["same direction", "cannot be oriented"]);
}

#[test]
fn a_vertex_where_two_fans_touch_is_refused_as_non_manifold() {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 1.0, 0.0],
        [2.0, 2.0, 0.0],
        [1.0, 2.0, 0.0],
    ];
    let e = build(raw(&p, &[&[0, 1, 2, 3], &[2, 4, 5, 6]]));
    assert_eq!(e.location, Location::Vertex(2));
    says(&e, &["vertex 2 is non-manifold", "2 faces form 2 separate fans"]);
}

#[test]
fn an_interior_triangle_is_refused_naming_the_face_and_its_side_count() {
    // a 3 × 3 grid whose middle quad is split into two triangles
    let mut m = common::grid(3, 3);
    let q = m.faces[4].clone();
    m.faces[4] = vec![q[0], q[1], q[2]];
    m.faces.push(vec![q[0], q[2], q[3]]);
    let e = build(m);
    assert_eq!(e.location, Location::Face(4));
    says(&e, &["face 4 is a triangle (3 sides) inside the mesh", "2 of the 10 faces are not quads"]);
}

#[test]
fn a_boundary_triangle_is_refused_because_shellflow_needs_all_quads() {
    let mut p = grid_positions(2, 1);
    p.push([1.0, 2.0, 0.0]);
    let e = build(raw(&p, &[&[0, 1, 4, 3], &[1, 2, 5, 4], &[3, 4, 6]]));
    assert_eq!(e.location, Location::Face(2));
    says(&e, &["face 2 is a triangle (3 sides) on the boundary", "all-quad SDQ", "on the boundary too"]);
}

#[test]
fn odd_interior_valences_are_refused_with_the_list_of_vertices() {
    // a cube corner: three quads around vertex 0, which is interior of valence 3
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
    ];
    let e = build(raw(&p, &[&[0, 1, 2, 3], &[0, 3, 4, 5], &[0, 5, 6, 1]]));
    assert_eq!(e.location, Location::Vertex(0));
    says(&e, &["interior vertices of odd valence", "1 interior vertex of valence 3 (0)"]);

    // five quads around vertex 0: valence 5
    let mut p = vec![[0.0, 0.0, 0.0]];
    for k in 0..10 {
        let a = std::f64::consts::TAU * k as f64 / 10.0;
        let r = if k % 2 == 0 { 1.0 } else { 1.6 };
        p.push([r * a.cos(), r * a.sin(), 0.0]);
    }
    let faces: Vec<Vec<u32>> = (0..5).map(|k| vec![0, 1 + 2 * k, 2 + 2 * k, 1 + (2 * k + 2) % 10]).collect();
    let f: Vec<&[u32]> = faces.iter().map(|f| f.as_slice()).collect();
    says(&build(raw(&p, &f)), &["1 interior vertex of valence 5 (0)"]);
}

#[test]
fn odd_holonomy_around_a_hole_is_refused_naming_an_edge_of_the_conflict() {
    let m = common::pentagon_annulus();
    assert_eq!(m.faces.len(), 15);
    let e = build(m);
    let MeshErrorKind::OddHolonomy { a, b, ref holes, .. } = e.kind else { panic!("expected odd holonomy, got {e}") };
    assert_eq!(e.location, Location::Edge(a, b));
    says(
        &e,
        &[
            "cannot be two-coloured",
            "although every interior valence is even",
            &format!("through edge ({a}, {b})"),
            "comes back swapped",
            "quarter turn",
            "the loop of 10 edges (5 such vertices:",
        ],
    );
    assert_eq!(holes.len(), 2, "the hole and the outer boundary both have 5 odd corners");
}

#[test]
fn garbage_and_damaged_files_are_refused_without_panicking() {
    let mut seeds: Vec<(MeshFormat, Vec<u8>)> = vec![
        (MeshFormat::Obj, std::fs::read(common::repo_data().join("sdq/wave_cablenet.obj")).unwrap()),
        (MeshFormat::Off, b"OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n".to_vec()),
        (MeshFormat::Obj, b"v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 -1//1\n".to_vec()),
    ];
    if let Some(path) = common::shared_file("sdq/six_2xd6.off") {
        seeds.push((MeshFormat::Off, std::fs::read(path).unwrap()));
    }
    let alphabet = b" \n\t-+/0123456789.#eEfvlnaiOFx\xff";
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut rand = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    for (format, seed) in &seeds {
        for round in 0..150 {
            let mut bytes = seed.clone();
            match round % 3 {
                0 => bytes.truncate(rand(bytes.len() + 1)),
                1 => {
                    for _ in 0..1 + rand(4) {
                        let i = rand(bytes.len());
                        bytes[i] = alphabet[rand(alphabet.len())];
                    }
                }
                _ => {
                    let i = rand(bytes.len());
                    let j = (i + rand(40)).min(bytes.len());
                    bytes.drain(i..j);
                }
            }
            for fmt in [*format, MeshFormat::Obj, MeshFormat::Off] {
                let r = std::panic::catch_unwind(|| import(&bytes, fmt, &ImportOptions::default()));
                assert!(r.is_ok(), "import panicked on {:?}", String::from_utf8_lossy(&bytes));
            }
        }
    }
}

#[test]
fn bad_texture_and_normal_references_are_refused_with_their_line() {
    let tri = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\n";
    for (face, line_part) in [
        ("f 1/-3 2 3", "`1/-3` refers to texture coordinate -3"),
        ("f 1/0 2 3", "`1/0` refers to texture coordinate 0"),
        ("f 1//-9 2 3", "`1//-9` refers to normal -9"),
        ("f 1//4 2 3", "normals number 4"),
    ] {
        let e = obj(&format!("{tri}{face}\n"));
        says(&e, &["line 6", line_part]);
    }
}
