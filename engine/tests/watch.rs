//! `watch` against real file operations in a temporary folder: the save patterns editors use,
//! bursts, broken edits, and saves that change nothing.

mod common;

use std::fs::OpenOptions;
use std::io::Write;
use std::time::{Duration, Instant};

use common::*;
use shellflow_engine::{RunOptions, RunReport, Status, Watch, WatchEvent, WatchOptions};

const BASE: &str =
    "\"a\": Source(value: 1.0),\n\"b\": Source(value: 5.0),\n\"a1\": AddOne(x: \"a\"),\n\"b1\": AddOne(x: \"b\"),";

fn options() -> WatchOptions {
    WatchOptions {
        debounce: Duration::from_millis(50),
        run: RunOptions { threads: 2, ..RunOptions::default() },
        ..WatchOptions::default()
    }
}

fn start<'r>(ws: &Workspace, registry: &'r shellflow_engine::Registry) -> Watch<'r> {
    let mut watch = Watch::new(&ws.graph_path(), registry, memory_engine(), options()).unwrap();
    match watch.evaluate() {
        WatchEvent::Ran(report) => assert!(!report.failed()),
        other => panic!("first evaluation: {other:?}"),
    }
    watch
}

/// The next run, skipping "unchanged" notices; panics after a few seconds.
fn next_run(watch: &mut Watch<'_>) -> RunReport {
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        match watch.next(Duration::from_millis(200)) {
            Some(WatchEvent::Ran(report)) => return report,
            Some(WatchEvent::LoadFailed(d)) => panic!("unexpected load failure: {d}"),
            Some(WatchEvent::WatchError(e)) => panic!("watch error: {e}"),
            Some(WatchEvent::Unchanged) | None => {}
        }
    }
    panic!("no rerun within 10 s");
}

/// Waits until events stop; returns every run that happened.
fn settle(watch: &mut Watch<'_>) -> Vec<RunReport> {
    let mut runs = Vec::new();
    while let Some(event) = watch.next(Duration::from_millis(600)) {
        if let WatchEvent::Ran(report) = event {
            runs.push(report);
        }
    }
    runs
}

#[test]
fn a_plain_save_reruns_only_the_changed_nodes() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(BASE);
    let mut watch = start(&ws, &registry);
    ws.write_graph(&BASE.replace("value: 1.0", "value: 2.0"));
    let report = next_run(&mut watch);
    assert_eq!(ids_with(&report, Status::Ran), ["a", "a1"]);
    assert_eq!(ids_with(&report, Status::Cached), ["b", "b1"]);
}

#[test]
fn a_save_by_writing_a_temporary_file_and_renaming_it_is_seen() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(BASE);
    let mut watch = start(&ws, &registry);
    ws.write(".graph.ron.swp", &graph_text(&BASE.replace("value: 5.0", "value: 6.0")));
    std::fs::rename(ws.path(".graph.ron.swp"), ws.graph_path()).unwrap();
    let report = next_run(&mut watch);
    assert_eq!(ids_with(&report, Status::Ran), ["b", "b1"]);
}

#[test]
fn a_save_by_truncating_then_writing_is_seen() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(BASE);
    let mut watch = start(&ws, &registry);
    let text = graph_text(&BASE.replace("value: 5.0", "value: 7.0"));
    let mut file = OpenOptions::new().write(true).truncate(true).open(ws.graph_path()).unwrap();
    file.flush().unwrap();
    std::thread::sleep(Duration::from_millis(10));
    let (head, tail) = text.split_at(text.len() / 2);
    file.write_all(head.as_bytes()).unwrap();
    file.flush().unwrap();
    file.write_all(tail.as_bytes()).unwrap();
    drop(file);
    let runs = settle(&mut watch);
    let last = runs.last().expect("at least one rerun");
    assert_eq!(ids_with(last, Status::Ran), ["b", "b1"]);
}

#[test]
fn a_save_by_deleting_then_creating_is_seen() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(BASE);
    let mut watch = start(&ws, &registry);
    std::fs::remove_file(ws.graph_path()).unwrap();
    std::thread::sleep(Duration::from_millis(120)); // longer than the debounce window
    ws.write_graph(&BASE.replace("value: 1.0", "value: 3.0"));
    let report = next_run(&mut watch);
    assert_eq!(ids_with(&report, Status::Ran), ["a", "a1"]);
}

#[test]
fn a_burst_of_fifty_saves_ends_with_the_last_content_and_few_reruns() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(BASE);
    let mut watch = start(&ws, &registry);
    for i in 0..50 {
        ws.write_graph(&BASE.replace("value: 1.0", &format!("value: {}.0", 100 + i)));
        std::thread::sleep(Duration::from_millis(2));
    }
    let runs = settle(&mut watch);
    assert!(!runs.is_empty() && runs.len() < 10, "{} reruns for one burst", runs.len());
    let graph = watch.graph().unwrap();
    assert_eq!(graph.node("a").unwrap().params.f64("value"), 149.0, "the last save is what ran");
    assert!(counter.count("b1") == 1, "b1 never reran during the burst");
}

#[test]
fn a_broken_edit_keeps_the_last_good_graph_and_the_fix_reruns_only_what_changed() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(BASE);
    let mut watch = start(&ws, &registry);
    ws.write_graph(&BASE.replace("value: 1.0),", "value: 1.0,,"));
    let failed = loop {
        match watch.next(Duration::from_secs(10)) {
            Some(WatchEvent::LoadFailed(d)) => break d,
            Some(WatchEvent::Unchanged) => continue,
            other => panic!("expected a load failure, got {other:?}"),
        }
    };
    assert!(failed.to_string().contains("graph.ron:"), "{failed}");
    assert_eq!(watch.graph().unwrap().node("a").unwrap().params.f64("value"), 1.0, "the last good graph is kept");
    counter.reset();
    ws.write_graph(&BASE.replace("value: 5.0", "value: 8.0"));
    let report = next_run(&mut watch);
    assert_eq!(ids_with(&report, Status::Ran), ["b", "b1"]);
    assert_eq!(counter.total(), 2);
}

#[test]
fn a_save_that_does_not_change_content_reruns_nothing() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(BASE);
    let mut watch = start(&ws, &registry);
    counter.reset();
    ws.write_graph(BASE); // same bytes, new mtime
    ws.write("notes.txt", "an unrelated file in the same folder");
    let runs = settle(&mut watch);
    assert!(runs.is_empty(), "{} reruns", runs.len());
    assert_eq!(counter.total(), 0);
}

#[test]
fn editing_a_file_the_graph_reads_in_another_folder_reruns_its_reader() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    std::fs::create_dir(ws.path("data")).unwrap();
    ws.write("data/n.txt", "10");
    ws.write_graph("\"n\": Read(path: \"data/n.txt\"),\n\"m\": AddOne(x: \"n\"),\n\"k\": Source(value: 1.0),");
    let mut watch = start(&ws, &registry);
    ws.write("data/n.txt", "11");
    let report = next_run(&mut watch);
    assert_eq!(ids_with(&report, Status::Ran), ["m", "n"]);
    assert_eq!(ids_with(&report, Status::Cached), ["k"]);
}
