//! The command line shows a user's bytes safely: a mesh file whose bad line carries terminal
//! escape sequences and other control bytes, a graph whose node ids and values carry them, and
//! `--set` values with them all come out with the control characters written as escapes, in the
//! text output and in `--report json` (which still parses to the same values).

use std::path::Path;
use std::process::{Command, Output};

/// Clears the screen, retitles the window, rings, returns the carriage, an 8-bit CSI and a
/// right-to-left override.
const HOSTILE: &str = "\u{1b}[2J\u{1b}]0;owned\u{7}\r\u{9b}31m\u{202e}";

fn shellflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shellflow")).current_dir(dir).args(args).output().expect("run shellflow")
}

/// No control character (but line breaks and tabs) and no reordering character in `bytes`.
fn assert_terminal_safe(what: &str, bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    let bad: Vec<char> = text
        .chars()
        .filter(|&c| (c.is_control() && c != '\n' && c != '\t') || ('\u{202a}'..='\u{202e}').contains(&c))
        .collect();
    assert!(bad.is_empty(), "{what} sends {bad:?} to the terminal:\n{text}");
}

fn workspace(graph: &str, files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("g.ron"), graph).unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    dir
}

#[test]
fn a_mesh_line_with_terminal_escapes_is_shown_escaped_by_run() {
    let mesh = format!("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4{HOSTILE}\n");
    let graph = r#"Graph(version: 1, nodes: { "m": Import(path: "bad.obj") })"#;
    let dir = workspace(graph, &[("bad.obj", &mesh)]);

    let out = shellflow(dir.path(), &["run", "g.ron", "--no-cache"]);
    assert_eq!(out.status.code(), Some(1));
    assert_terminal_safe("run's stderr", &out.stderr);
    assert_terminal_safe("run's stdout", &out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // The carriage return ends the word (it is white space); the rest of the line is not quoted.
    assert!(stderr.contains("bad.obj: line 5: cannot read `4\\u{1b}[2J\\u{1b}]0;owned\\u{7}`"), "{stderr}");

    let out = shellflow(dir.path(), &["run", "g.ron", "--no-cache", "--report", "json"]);
    assert_terminal_safe("--report json", &out.stdout);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the report is JSON");
    let error = report["nodes"][0]["error"].as_str().unwrap();
    // The message was escaped where it was made (the mesh error), so the JSON carries it so.
    assert!(error.contains("cannot read `4\\u{1b}[2J\\u{1b}]0;owned\\u{7}`"), "{error:?}");
}

#[test]
fn graph_text_and_overrides_with_control_characters_are_shown_escaped_by_check() {
    let graph = format!("Graph(version: 1, nodes: {{ \"{HOSTILE}\": Enneper(order: \"{HOSTILE}\") }})");
    let dir = workspace(&graph, &[]);
    let out = shellflow(dir.path(), &["check", "g.ron", "--set", &format!("x{HOSTILE}.order=2")]);
    assert_eq!(out.status.code(), Some(2));
    assert_terminal_safe("check's stderr", &out.stderr);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("in node \"\\u{1b}[2J"), "{stderr}");
    assert!(stderr.contains("--set x\\u{1b}[2J"), "{stderr}");
}

#[test]
fn node_ids_with_control_characters_are_shown_escaped_in_the_run_table() {
    let graph = format!("Graph(version: 1, nodes: {{ \"a{HOSTILE}\": Constant(value: 1.0) }})");
    let dir = workspace(&graph, &[]);
    let out = shellflow(dir.path(), &["run", "g.ron", "--no-cache"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_terminal_safe("run's table", &out.stdout);
    assert!(String::from_utf8_lossy(&out.stdout).contains("a\\u{1b}[2J"));
}

#[test]
fn a_one_based_off_file_is_read_and_run_says_so_in_a_note_under_the_import_node() {
    let off = "OFF\n9 4 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n0 2 0\n1 2 0\n2 2 0\n\
               4 1 2 5 4\n4 2 3 6 5\n4 4 5 8 7\n4 5 6 9 8\n";
    let graph = r#"Graph(version: 1, nodes: { "m": Import(path: "grid.off") })"#;
    let dir = workspace(graph, &[("grid.off", off)]);
    let out = shellflow(dir.path(), &["run", "g.ron", "--no-cache"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}{}", String::from_utf8_lossy(&out.stderr));
    // The node table: `m  Import  ran …`, then `   note: grid.off: the file numbers its vertices from 1 …`.
    let note = text.lines().find(|l| l.trim_start().starts_with("note: ")).unwrap_or_default();
    assert!(note.contains("grid.off") && note.contains("numbers its vertices from 1"), "{text}");
}
