//! Every load-time problem is reported with its code, file:line:column, node and a message that
//! says what was expected and what was found; all problems of a file come back at once.

mod common;

use std::path::Path;

use common::*;
use shellflow_engine::{load_str, Code, Diagnostic, Diagnostics, Override};

fn problems(text: &str) -> Diagnostics {
    problems_with(text, &[])
}

fn problems_with(text: &str, overrides: &[Override]) -> Diagnostics {
    let registry = registry(&Counter::default());
    match load_str(Path::new("graphs/test.ron"), text, &registry, overrides) {
        Ok(_) => panic!("the graph loaded, but problems were expected:\n{text}"),
        Err(d) => d,
    }
}

fn only(diagnostics: &Diagnostics, code: Code) -> &Diagnostic {
    let found: Vec<&Diagnostic> = diagnostics.with_code(code).collect();
    assert_eq!(found.len(), 1, "expected one {code:?}, got:\n{diagnostics}");
    found[0]
}

fn assert_at(d: &Diagnostic, line: usize, column: usize, node: Option<&str>, words: &[&str]) {
    assert_eq!((d.line, d.column), (line, column), "position of: {d}");
    assert_eq!(d.node.as_deref(), node, "node of: {d}");
    for word in words {
        assert!(d.to_string().contains(word), "`{word}` missing from: {d}");
    }
    assert!(d.to_string().starts_with(&format!("graphs/test.ron:{line}:{column}: error[")), "{d}");
}

#[test]
fn a_ron_syntax_error_names_its_line_and_column() {
    let d = problems("Graph(\n    version: 1,\n    nodes: {\n        \"a\": Source(value: 1.0,, ),\n    },\n)");
    let syntax = only(&d, Code::Syntax);
    assert_at(syntax, 4, 32, None, &["Expected"]);
}

#[test]
fn an_unsupported_version_is_refused() {
    let d = problems("Graph(\n    version: 7,\n    nodes: {},\n)");
    assert_at(only(&d, Code::UnsupportedVersion), 2, 14, None, &["version 7 is not supported", "expected version: 1"]);
}

#[test]
fn an_unknown_kind_is_named_with_a_suggestion() {
    let d = problems(&graph_text(r#"        "a": Sorce(value: 1.0),"#));
    assert_at(only(&d, Code::UnknownKind), 4, 14, Some("a"), &["unknown node kind `Sorce`", "did you mean `Source`?"]);
}

#[test]
fn an_unknown_parameter_is_named_with_a_suggestion() {
    let d = problems(&graph_text(r#"        "a": Source(valeu: 1.0),"#));
    assert_at(
        only(&d, Code::UnknownParam),
        4,
        21,
        Some("a"),
        &["Source has no parameter or input `valeu`", "did you mean `value`?"],
    );
}

#[test]
fn a_mistyped_parameter_says_what_was_expected_and_found() {
    let d = problems(&graph_text(r#"        "a": Source(value: "ten"),"#));
    assert_at(only(&d, Code::MistypedParam), 4, 28, Some("a"), &["`value` expects a number", "found `\"ten\"`"]);
}

#[test]
fn a_parameter_out_of_range_says_the_range() {
    let d = problems(&graph_text("        \"a\": Source(value: 1.0),\n        \"s\": Slow(x: \"a\", ms: -5),"));
    assert_at(only(&d, Code::MistypedParam), 5, 31, Some("s"), &["`ms` must be an integer ≥ 0", "found -5"]);
}

#[test]
fn a_missing_required_parameter_is_named() {
    let d = problems(&graph_text(r#"        "r": Read(),"#));
    assert_at(only(&d, Code::MissingParam), 4, 14, Some("r"), &["Read needs parameter `path`", "a path to read"]);
}

#[test]
fn a_missing_input_is_named_with_its_type() {
    let d = problems(&graph_text(r#"        "x": AddOne(),"#));
    assert_at(only(&d, Code::MissingInput), 4, 14, Some("x"), &["AddOne needs input `x`", "producing a Num"]);
}

#[test]
fn an_input_naming_a_missing_node_is_refused() {
    let d = problems(&graph_text("        \"src\": Source(value: 1.0),\n        \"x\": AddOne(x: \"scr\"),"));
    assert_at(
        only(&d, Code::UnknownInput),
        5,
        24,
        Some("x"),
        &["names node \"scr\", which does not exist", "did you mean \"src\"?"],
    );
}

#[test]
fn an_input_of_the_wrong_type_says_both_types() {
    let d = problems(&graph_text("        \"n\": Name(text: \"abc\"),\n        \"x\": AddOne(x: \"n\"),"));
    assert_at(
        only(&d, Code::InputType),
        5,
        24,
        Some("x"),
        &["input `x` expects a Num", "node \"n\" (Name) produces a Label"],
    );
}

#[test]
fn an_input_that_is_not_a_node_id_is_refused() {
    let d = problems(&graph_text(r#"        "x": AddOne(x: 3),"#));
    assert_at(
        only(&d, Code::MistypedParam),
        4,
        24,
        Some("x"),
        &["expects the id of a node producing a Num", "found `3`"],
    );
}

#[test]
fn a_duplicate_id_points_at_both_uses() {
    let d = problems(&graph_text("        \"a\": Source(value: 1.0),\n        \"a\": Source(value: 2.0),"));
    assert_at(
        only(&d, Code::DuplicateId),
        5,
        9,
        Some("a"),
        &["node id \"a\" is used twice", "first use is at line 4, column 9"],
    );
}

#[test]
fn a_cycle_is_named_node_by_node() {
    let d = problems(&graph_text(
        "        \"p\": AddOne(x: \"r\"),\n        \"q\": AddOne(x: \"p\"),\n        \"r\": AddOne(x: \"q\"),",
    ));
    let cycle = only(&d, Code::Cycle);
    assert!(cycle.message.contains("\"p\" → \"q\" → \"r\" → \"p\""), "{cycle}");
    assert_eq!(cycle.node.as_deref(), Some("p"));
    assert_eq!((cycle.line, cycle.column), (4, 24));
}

#[test]
fn a_node_reading_itself_is_a_cycle() {
    let d = problems(&graph_text(r#"        "p": AddOne(x: "p"),"#));
    assert_at(only(&d, Code::Cycle), 4, 24, Some("p"), &["cycle: \"p\" → \"p\""]);
}

#[test]
fn every_problem_of_a_file_is_reported_at_once() {
    let d = problems(
        "Graph(\n    version: 1,\n    nodes: {\n        \"a\": Sorce(value: 1.0),\n        \"b\": Source(vale: 1.0),\n        \"c\": AddOne(x: \"zz\"),\n    },\n)",
    );
    let codes: Vec<Code> = d.iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::UnknownKind, Code::UnknownParam, Code::UnknownInput]);
    assert_eq!(d.iter().map(|d| d.line).collect::<Vec<_>>(), [4, 5, 6]);
}

#[test]
fn an_unknown_top_level_field_is_a_syntax_error() {
    let d = problems("Graph(\n    version: 1,\n    nodez: {},\n)");
    let syntax = only(&d, Code::Syntax);
    assert_eq!(syntax.line, 3);
    assert!(syntax.message.contains("nodez"), "{syntax}");
}

#[test]
fn overrides_are_checked_like_values_in_the_file() {
    let text = graph_text(r#"        "a": Source(value: 1.0),"#);
    let set = |s: &str| Override::parse(s).unwrap();
    let d = problems_with(&text, &[set("b.value=2"), set("a.vaule=2"), set("a.value=\"x\"")]);
    let messages: Vec<String> = d.with_code(Code::BadOverride).map(|d| d.message.clone()).collect();
    assert_eq!(messages.len(), 3, "{d}");
    assert!(messages[0].contains("no node \"b\""));
    assert!(messages[1].contains("Source has no parameter `vaule`"));
    assert!(messages[2].contains("`value` expects a number"));
}

#[test]
fn an_override_replaces_the_value_in_the_file() {
    let registry = registry(&Counter::default());
    let text = graph_text(r#"        "a": Source(value: 1.0),"#);
    let graph = load_str(Path::new("g.ron"), &text, &registry, &[Override::parse("a.value=2.5").unwrap()]).unwrap();
    assert_eq!(graph.node("a").unwrap().params.f64("value"), 2.5);
}

#[test]
fn integers_are_accepted_where_numbers_are_expected_and_defaults_fill_the_rest() {
    let registry = registry(&Counter::default());
    let text = graph_text("        \"a\": Source(value: 3),\n        \"b\": Source(),");
    let graph = load_str(Path::new("g.ron"), &text, &registry, &[]).unwrap();
    assert_eq!(graph.node("a").unwrap().params.f64("value"), 3.0);
    assert_eq!(graph.node("b").unwrap().params.f64("value"), 0.0);
}
