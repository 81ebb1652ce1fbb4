//! Specifications of how the engine shows text that came from the user (graph file text, node
//! ids, `--set` values, file contents quoted in a node's error): control characters are written
//! out as escapes wherever a message is shown, so a hostile graph or file cannot drive the
//! terminal.

mod common;

use std::path::Path;

use common::*;
use shellflow_engine::{load_str, NodeError, Override};

const HOSTILE: &str = "\u{1b}[2J\u{1b}]0;owned\u{7}\r\u{9b}31m\u{202e}";
const SHOWN: &str = "\\u{1b}[2J\\u{1b}]0;owned\\u{7}\\r\\u{9b}31m\\u{202e}";

fn assert_safe(text: &str) {
    assert!(
        !text.chars().any(|c| (c.is_control() && c != '\n' && c != '\t') || c == '\u{202e}'),
        "{text:?} carries control characters"
    );
    assert!(text.contains(SHOWN), "{text:?} should show the escapes");
}

#[test]
fn diagnostics_write_out_control_characters_of_the_graph_file() {
    let registry = registry(&Counter::default());
    // A node id, an unknown kind's neighbour text and a mistyped value, all with escapes.
    let text = graph_text(&format!(
        "\"{HOSTILE}\": Source(value: \"{HOSTILE}\"),\n\"b\": AddOne(x: \"{HOSTILE}\", colour: 1),"
    ));
    let diagnostics = load_str(Path::new("g.ron"), &text, &registry, &[]).unwrap_err();
    let shown = diagnostics.to_string();
    assert_safe(&shown);
    assert!(shown.contains("error[mistyped-param]"), "{shown}");
}

#[test]
fn overrides_and_paths_with_control_characters_are_shown_escaped() {
    let registry = registry(&Counter::default());
    let text = graph_text("\"a\": Source(value: 1.0),");
    let set = Override::parse(&format!("a.value={HOSTILE}")).unwrap();
    let path = format!("graphs/{HOSTILE}.ron");
    let diagnostics = load_str(Path::new(&path), &text, &registry, &[set]).unwrap_err();
    assert_safe(&diagnostics.to_string());
}

#[test]
fn node_errors_and_run_reports_write_out_control_characters() {
    let error = NodeError::new(format!("mesh.obj: line 3: cannot read `{HOSTILE}`"));
    assert_safe(&error.to_string());
    assert_eq!(error.message, format!("mesh.obj: line 3: cannot read `{HOSTILE}`"), "the message itself is kept");

    let counter = Counter::default();
    let registry = registry(&counter);
    let id = "bad\u{1b}[2J";
    let text = graph_text(&format!("\"a\": Source(value: 1.0),\n\"{id}\": Fail(x: \"a\"),"));
    let graph = load_str(Path::new("g.ron"), &text, &registry, &[]).unwrap();
    let report = run(&memory_engine(), &graph);
    for shown in [report.summary(), report.errors()] {
        assert!(!shown.contains('\u{1b}'), "{shown:?}");
        assert!(shown.contains("bad\\u{1b}[2J"), "{shown:?}");
    }
}
