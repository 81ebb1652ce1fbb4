//! Specifications of the OBJ and OFF readers and of the transforms before validation (scale,
//! fit, weld): what they accept, and that vertex numbers stay those of the file.

mod common;

use glam::DVec3;
use shellflow_nodes::mesh::{
    import, read_obj, read_off, BuildOptions, ImportOptions, MeshFormat, RawMesh, SdqMesh, DEFAULT_WELD,
};

const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

#[test]
fn obj_faces_keep_file_order_and_vertices_keep_file_numbers_across_objects_and_groups() {
    // object b uses vertices in an order different from the file's, and vertex 4 is unused
    let text = "o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\ng g1\nf 1 2 3 4\no b\nv 2 0 0\nv 2 1 0\n\
                usemtl m\nf 2 6 7 3\ng g2\nf 7 6 2 3\n";
    let m = read_obj(text.as_bytes()).unwrap();
    assert_eq!(m.positions.len(), 7);
    assert_eq!(m.positions[4], DVec3::splat(5.0));
    assert_eq!(m.positions[5], DVec3::new(2.0, 0.0, 0.0));
    assert_eq!(m.faces, vec![vec![0, 1, 2, 3], vec![1, 5, 6, 2], vec![6, 5, 1, 2]]);
}

#[test]
fn obj_negative_indices_are_relative_to_the_vertices_read_so_far() {
    let text = format!("{SQUARE}f -4 -3 -2 -1\nv 2 0 0\nv 2 1 0\nf -5 -2 -1 -4\n");
    let m = read_obj(text.as_bytes()).unwrap();
    assert_eq!(m.faces, vec![vec![0, 1, 2, 3], vec![1, 4, 5, 2]]);
}

#[test]
fn obj_texture_and_normal_references_are_accepted_and_ignored() {
    let text = format!("{SQUARE}vt 0 0\nvt 1 0\nvn 0 0 1\nf 1/1/1 2/2/1 3//1 4/1\n");
    let m = read_obj(text.as_bytes()).unwrap();
    assert_eq!(m.faces, vec![vec![0, 1, 2, 3]]);
}

#[test]
fn obj_polylines_are_ignored_and_do_not_count_as_faces() {
    let text = format!("{SQUARE}l 1 2 3\nf 1 2 3 4\nl 3 4\n");
    let m = read_obj(text.as_bytes()).unwrap();
    assert_eq!(m.faces, vec![vec![0, 1, 2, 3]]);
}

#[test]
fn obj_homogeneous_coordinates_are_divided_by_w_and_unicode_spaces_are_whitespace() {
    let text = "v 0 0 0\nv 2 0 0 2\nv\u{a0}1 1 0\nv 0 1 0\nf 1 2 3\u{a0}4\n";
    let m = read_obj(text.as_bytes()).unwrap();
    assert_eq!(m.positions[1], DVec3::new(1.0, 0.0, 0.0));
    assert_eq!(m.positions[2], DVec3::new(1.0, 1.0, 0.0));
    assert_eq!(m.faces, vec![vec![0, 1, 2, 3]]);
}

#[test]
fn obj_coordinates_are_read_in_double_precision() {
    let text = "v 0.1234567890123 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
    let m = read_obj(text.as_bytes()).unwrap();
    assert_eq!(m.positions[0].x, 0.1234567890123);
}

#[test]
fn off_header_variants_and_counts_on_the_header_line_are_accepted() {
    let body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
    for header in
        ["OFF\n4 1 0\n", "OFF 4 1 0\n", "COFF\n4 1 0\n", "NOFF\n4 1 0\n", "CNOFF 4 1\n", "4 1 0\n", "OFF\r\n4 1 0\r\n"]
    {
        let m = read_off(format!("{header}{body}").as_bytes()).unwrap_or_else(|e| panic!("{header:?}: {e}"));
        assert_eq!(m.faces, vec![vec![0, 1, 2, 3]], "{header:?}");
    }
}

#[test]
fn off_comments_blank_lines_and_colour_columns_are_skipped() {
    let text = "# made by hand\nOFF\n\n# counts\n4 1 0\n0 0 0 255 0 0 255\n1 0 0 # a comment\n\n1 1 0\n0 1 0\n\
                4 0 1 2 3 0.5 0.5 0.5 1.0\n";
    let m = read_off(text.as_bytes()).unwrap();
    assert_eq!(m.positions[1], DVec3::new(1.0, 0.0, 0.0));
    assert_eq!(m.faces, vec![vec![0, 1, 2, 3]]);
}

#[test]
fn off_face_records_may_span_several_lines() {
    let text = "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4\n0 1\n2 3\n4 1 4\n 2 2 255 0 0\n";
    let m = read_off(text.as_bytes()).unwrap();
    assert_eq!(m.faces, vec![vec![0, 1, 2, 3], vec![1, 4, 2, 2]]);
}

#[test]
fn the_inspired_conjugate_mesh_with_split_face_records_reads_as_all_quads() {
    let Some(path) = common::shared_file("sdq/inspired_conjugate.off") else { return };
    let bytes = std::fs::read(path).unwrap();
    let m = read_off(&bytes).unwrap();
    assert_eq!((m.positions.len(), m.faces.len()), (1749, 1633));
    assert!(m.faces.iter().all(|f| f.len() == 4));
}

#[test]
fn format_is_found_from_the_extension_or_sniffed_from_the_content() {
    assert_eq!(MeshFormat::from_path(std::path::Path::new("a/b.OBJ")), Some(MeshFormat::Obj));
    assert_eq!(MeshFormat::from_extension("off"), Some(MeshFormat::Off));
    assert_eq!(MeshFormat::from_extension("ply"), None);
    assert_eq!(MeshFormat::sniff(b"# c\nCOFF\n"), MeshFormat::Off);
    assert_eq!(MeshFormat::sniff(SQUARE.as_bytes()), MeshFormat::Obj);
}

/// A 4 × 2 grid OBJ whose right half repeats the seam vertices (an unwelded cut at x = 2).
fn seamed_grid() -> String {
    let mut s = String::new();
    for j in 0..3 {
        for i in 0..5 {
            s += &format!("v {i} {j} 0\n");
        }
    }
    // duplicates of the seam column, 1e-9 off
    for j in 0..3 {
        s += &format!("v 2.000000001 {j} 0\n");
    }
    let id = |i: u32, j: u32| j * 5 + i + 1;
    let seam = |j: u32| 15 + j + 1;
    for j in 0..2 {
        for i in 0..4 {
            let (a, d) = if i == 2 { (seam(j), seam(j + 1)) } else { (id(i, j), id(i, j + 1)) };
            s += &format!("f {a} {} {} {d}\n", id(i + 1, j), id(i + 1, j + 1));
        }
    }
    s
}

#[test]
fn welding_closes_unwelded_seams_and_names_each_vertex_by_its_first_occurrence() {
    let text = seamed_grid();
    let welded = import(text.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).unwrap();
    assert_eq!(welded.source_vertices, 18);
    assert_eq!(welded.num_vertices(), 15);
    assert_eq!(welded.vertex_source, (0..15).collect::<Vec<u32>>(), "duplicates 15..17 merged into 2, 7, 12");
    assert_eq!((welded.components, welded.boundary_loops.len()), (1, 1));
    assert_eq!(welded.faces[2][0], 2, "face 2 now uses file vertex 2 instead of its duplicate 15");

    let apart = import(text.as_bytes(), MeshFormat::Obj, &ImportOptions { weld: 0.0, ..Default::default() }).unwrap();
    assert_eq!(apart.num_vertices(), 18);
    assert_eq!((apart.components, apart.boundary_loops.len()), (2, 2));
}

#[test]
fn weld_tolerance_is_relative_to_the_bounding_box_diagonal() {
    let mut raw = RawMesh {
        positions: vec![DVec3::ZERO, DVec3::new(1000.0, 0.0, 0.0), DVec3::new(1000.0, 1e-5, 0.0)],
        faces: vec![],
    };
    let w = raw.clone().weld(DEFAULT_WELD);
    assert_eq!(w.merged, 1, "1e-5 is below 1e-7 × 1000");
    assert!((w.tolerance - 1e-4).abs() < 1e-12);
    raw.scale(1e-3);
    assert_eq!(raw.weld(DEFAULT_WELD).merged, 1, "scaling does not change what welds");
}

#[test]
fn unused_vertices_are_dropped_and_the_rest_keep_their_file_numbers() {
    let text = "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 8 8 8\nv 1 1 0\nv 0 1 0\nf 2 3 5 6\n";
    let m = import(text.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).unwrap();
    assert_eq!(m.vertex_source, vec![1, 2, 4, 5]);
    assert_eq!(m.faces[0], [0, 1, 2, 3]);
    assert_eq!(m.positions[2], DVec3::new(1.0, 1.0, 0.0));
    assert_eq!(m.source_vertices, 6);
}

#[test]
fn raw_meshes_from_generators_build_without_any_file() {
    let m = SdqMesh::build(common::grid(4, 4), &BuildOptions::default()).unwrap();
    assert_eq!((m.num_vertices(), m.num_faces(), m.num_edges()), (25, 16, 40));
}
