//! Specifications of OFF files that number their vertices from 1: read as such when that is the
//! only reading (no face uses index 0 and the largest index is the vertex count), with a note
//! for the caller, and then judged like any file: its real defects are reported with the file's
//! own numbering and the line of the record. Outputs (partition.json) still count from 0. The
//! shared OFF files are renumbered to 1-based here, in the test.

mod common;

use std::sync::Arc;

use shellflow_nodes::mesh::{
    import, import_with_notes, read_off_numbered, ImportNote, ImportOptions, Location, MeshErrorKind, MeshFormat,
    Numbering,
};
use shellflow_nodes::partition::{to_partition_json, topological_cut, TopoOptions};

/// The OFF text with every face index plus one (records may span lines; colour columns after a
/// face's indices and extra vertex columns stay as they are).
fn renumber_from_one(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    let mut lines = text.split_inclusive('\n');
    // Header and counts (the files here have them on the first two lines).
    let header = lines.next().unwrap();
    out.push_str(header);
    let counts = lines.next().unwrap();
    out.push_str(counts);
    let mut numbers = counts.split_whitespace().map(|w| w.parse::<usize>().unwrap());
    let (vertices, faces) = (numbers.next().unwrap(), numbers.next().unwrap());
    let mut vertex_numbers = 0;
    while vertex_numbers < 3 * vertices {
        let line = lines.next().unwrap();
        out.push_str(line);
        vertex_numbers += line.split_whitespace().count().min(3);
    }
    let (mut faces_done, mut left) = (0, 0usize);
    for line in lines {
        let mut words: Vec<String> = Vec::new();
        // after a face's last index, the rest of its line is its colour
        let mut colour = false;
        for w in line.split_whitespace() {
            if colour || faces_done == faces {
                words.push(w.to_string());
            } else if left == 0 {
                left = w.parse().unwrap();
                words.push(w.to_string());
            } else {
                words.push((w.parse::<u64>().unwrap() + 1).to_string());
                left -= 1;
                if left == 0 {
                    faces_done += 1;
                    colour = true;
                }
            }
        }
        out.push_str(&words.join(" "));
        out.push('\n');
    }
    out
}

fn shared_off(name: &str) -> Option<String> {
    Some(std::fs::read_to_string(common::shared_file(name)?).unwrap())
}

#[test]
fn every_shared_off_file_renumbered_from_one_reads_as_the_same_mesh_with_a_note() {
    for name in ["sdq/bar2d_flat.off", "sdq/inspired_conjugate.off", "sdq/six_2xd6.off"] {
        let Some(text) = shared_off(name) else { continue };
        let one_based = renumber_from_one(&text);
        assert_ne!(one_based, text);
        let (_, numbering) = read_off_numbered(one_based.as_bytes()).unwrap();
        assert_eq!(numbering, Numbering::OneBased, "{name}");
        let opts = ImportOptions::default();
        let zero = import(text.as_bytes(), MeshFormat::Off, &opts).unwrap();
        let one =
            import_with_notes(one_based.as_bytes(), MeshFormat::Off, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(one.mesh, zero, "{name}: the 1-based file is the same mesh");
        let vertices = zero.source_vertices;
        assert_eq!(one.notes, [ImportNote::OneBasedOff { vertices }], "{name}");
        let note = one.notes[0].to_string();
        assert!(note.contains("numbers its vertices from 1") && note.contains(&vertices.to_string()), "{note}");
        // partition.json counts from 0 either way.
        let json = |m| to_partition_json(&topological_cut(&Arc::new(m), &TopoOptions::default()).unwrap());
        assert_eq!(json(one.mesh), json(zero), "{name}");
    }
}

#[test]
fn a_one_based_file_with_odd_valences_reports_them_in_its_own_numbering_and_line() {
    let Some(text) = shared_off("invalid/boxtorus_odd_valence.off") else { return };
    let zero = import(text.as_bytes(), MeshFormat::Off, &ImportOptions::default()).unwrap_err();
    let one = import(renumber_from_one(&text).as_bytes(), MeshFormat::Off, &ImportOptions::default()).unwrap_err();
    // The defect is the same, found at the same (0-based) place.
    assert_eq!(one.kind, zero.kind);
    assert_eq!(one.location, zero.location);
    let MeshErrorKind::OddValence { groups } = &zero.kind else { panic!("{zero}") };
    let Location::Vertex(first) = zero.location else { panic!("{zero}") };
    // The 0-based file says vertex 0 (its first record, line 3); the 1-based one calls it 1.
    assert_eq!((first, groups[0].1[..3].to_vec()), (0, vec![0, 3, 12]));
    let zero_text = zero.to_string();
    assert!(zero_text.starts_with("line 3 (vertex 0): the mesh has interior vertices of odd valence"), "{zero_text}");
    assert!(zero_text.contains("8 interior vertices of valence 3 (0, 3, 12,"), "{zero_text}");
    let text = one.to_string();
    assert!(text.starts_with("line 3 (vertex 1): the mesh has interior vertices of odd valence"), "{text}");
    assert!(text.contains("8 interior vertices of valence 3 (1, 4, 13,"), "{text}");
    assert!(text.ends_with("(vertices numbered from 1, as in the file; faces counted from 0 in file order)"), "{text}");
    assert!(!text.contains("1-based (no face uses vertex 0)"), "{text}");
}

#[test]
fn defects_of_a_small_one_based_file_name_the_file_vertex_and_the_line() {
    // Face 1 (line 10) uses file vertex 6 twice.
    let off = "OFF\n6 2 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n4 1 2 5 4\n4 2 3 6 6\n";
    let e = import(off.as_bytes(), MeshFormat::Off, &ImportOptions::default()).unwrap_err();
    assert_eq!(e.location, Location::Face(1));
    assert_eq!(e.kind, MeshErrorKind::RepeatedVertex { face: 1, vertex: 5 }, "0-based as read");
    assert_eq!(
        e.to_string(),
        "line 10 (face 1): face 1 uses vertex 6 twice (a degenerate face) (vertices numbered from 1, as in the \
         file; faces counted from 0 in file order)"
    );
}

#[test]
fn only_an_unambiguous_file_is_read_from_one() {
    // Never index 0, but the last vertex unused either: a valid 0-based reading exists.
    let off = "OFF\n5 1 0\n0 0 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 1 2 3 4\n";
    assert_eq!(read_off_numbered(off.as_bytes()).unwrap().1, Numbering::ZeroBased);
    // Index 0 and the vertex count both used: neither reading fits.
    let off = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 2 3 4\n";
    let e = import(off.as_bytes(), MeshFormat::Off, &ImportOptions::default()).unwrap_err();
    assert!(matches!(e.kind, MeshErrorKind::IndexOutOfRange { index: 4, .. }), "{e}");
}
