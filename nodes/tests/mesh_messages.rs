//! Specifications of messages that quote a file's own bytes: control characters in them
//! (terminal escape sequences, carriage returns, bells, bidirectional overrides) are written out
//! as escapes, so a hostile file cannot clear the screen or hide part of the message.

mod common;

use std::sync::Arc;

use shellflow_nodes::generate::enneper;
use shellflow_nodes::mesh::{import, BuildOptions, ImportOptions, MeshFormat, SdqMesh};
use shellflow_nodes::partition::read_partition_json;

/// Clears the screen, retitles the window, rings, backspaces, an 8-bit CSI, a right-to-left
/// override.
const HOSTILE: &str = "\u{1b}[2J\u{1b}]0;owned\u{7}\u{8}\u{9b}31m\u{202e}";

fn assert_shows_no_control_character(message: &str) {
    let bad: Vec<char> = message
        .chars()
        .filter(|&c| (c.is_control() && c != '\n' && c != '\t') || ('\u{202a}'..='\u{202e}').contains(&c))
        .collect();
    assert!(bad.is_empty(), "{message:?} shows {bad:?}");
    assert!(message.contains("\\u{1b}[2J\\u{1b}]0;owned\\u{7}\\u{8}\\u{9b}31m\\u{202e}"), "{message:?}");
}

#[test]
fn an_obj_line_with_terminal_escapes_is_quoted_with_them_written_out() {
    let obj = format!("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4{HOSTILE}\r\n");
    let e = import(obj.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).unwrap_err();
    let message = e.to_string();
    assert!(message.starts_with("line 5: cannot read `4"), "{message:?}");
    assert_shows_no_control_character(&message);
}

#[test]
fn an_off_line_with_terminal_escapes_is_quoted_with_them_written_out() {
    let off = format!("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1{HOSTILE} 0\n4 0 1 2 3\n");
    let e = import(off.as_bytes(), MeshFormat::Off, &ImportOptions::default()).unwrap_err();
    let message = e.to_string();
    assert!(message.starts_with("line 6: vertex 3: cannot read `1"), "{message:?}");
    assert_shows_no_control_character(&message);
    // A header word, too.
    let off = format!("OFF{HOSTILE}\n4 1 0\n");
    assert_shows_no_control_character(
        &import(off.as_bytes(), MeshFormat::Off, &ImportOptions::default()).unwrap_err().to_string(),
    );
}

#[test]
fn a_partition_file_with_terminal_escapes_is_quoted_with_them_written_out() {
    let mesh = Arc::new(SdqMesh::build(enneper(2, 300.0, 4).unwrap(), &BuildOptions::default()).unwrap());
    // JSON strings carry control characters as escapes; the reader decodes them.
    let file = serde_json::json!({
        "format": format!("x{HOSTILE}"),
        "mesh": {"vertices": 1, "faces": 1},
        "sides": {"U": {"cuts": []}, "V": {"cuts": []}},
    })
    .to_string();
    let e = read_partition_json(&mesh, file.as_bytes(), 3).unwrap_err();
    assert_shows_no_control_character(&e.to_string());
    let broken = format!("{{\"format\": 1{HOSTILE}");
    let e = read_partition_json(&mesh, broken.as_bytes(), 3).unwrap_err();
    assert!(e.to_string().starts_with("line 1, column "), "{e}");
}
