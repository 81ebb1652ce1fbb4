//! A node's artifact folder holds what its latest run wrote and nothing that only looks like
//! it: files of earlier runs that the new one does not have are removed (only when their
//! content is still what the engine wrote), in an order a crash cannot spoil, and a node
//! without a current result (failed, or blocked by a failed input) leaves none of its earlier
//! files behind. The record the engine keeps in the folder is read here as plain JSON: its
//! format (`shellflow.written/1`) is what other tools rely on.

mod common;

use std::path::{Path, PathBuf};

use common::{graph_text, Workspace};
use serde_json::{json, Value as Json};
use shellflow_engine::{
    Artifact, Cache, Data, DiskCache, Engine, FnKind, KindSpec, NodeError, ParamSpec, ParamType, Params, PathRole,
    Registry, RunOptions, RunReport, Status, Value,
};

/// The engine's record in an artifact folder.
const RECORD_FILE: &str = ".shellflow-written.json";

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Listing(Vec<String>);
impl Data for Listing {
    const TYPE: &'static str = "Listing";
}

/// `Files(count, fail, dir)`: files `part0.txt … part{count-1}.txt`, every third one in a
/// subfolder `sub{k}/`, and `index.txt`; fails when `fail` is true. `Gate(fail)` feeds it and
/// may fail too, to block it.
fn registry() -> Registry {
    fn run(ctx: &shellflow_engine::RunContext<'_>) -> Result<Value, NodeError> {
        if ctx.params.bool("fail") {
            return Err(NodeError::new("refused on purpose"));
        }
        let names = (0..ctx.params.i64("count"))
            .map(|k| if k % 3 == 2 { format!("sub{k}/part{k}.txt") } else { format!("part{k}.txt") })
            .chain(["index.txt".to_string()])
            .collect();
        Value::new(Listing(names)).map_err(NodeError::new)
    }
    fn artifacts<'v>(value: &'v Value, params: &Params) -> Result<Vec<Artifact<'v>>, NodeError> {
        let listing = value.get::<Listing>().unwrap();
        let dir = PathBuf::from(params.text("dir"));
        let index = listing.0.join("\n");
        Ok(listing
            .0
            .iter()
            .map(|name| {
                let bytes = if name == "index.txt" { index.clone() } else { format!("this is {name}\n") };
                Artifact::new(dir.join(name), bytes.into_bytes())
            })
            .collect())
    }
    let mut registry = Registry::new();
    let fail = || ParamSpec::bool("fail", false, "");
    registry.register(FnKind::new(KindSpec::new::<Listing>("Gate", 1, "").param(fail()), |ctx| {
        if ctx.params.bool("fail") {
            Err(NodeError::new("the gate is closed"))
        } else {
            Value::new(Listing(Vec::new())).map_err(NodeError::new)
        }
    }));
    registry.register(
        FnKind::new(
            KindSpec::new::<Listing>("Files", 1, "")
                .input("gate", "Listing", "")
                .param(ParamSpec::int("count", ParamType::NATURAL, 3, ""))
                .param(fail())
                .param(ParamSpec::required("dir", ParamType::Path(PathRole::Write), "")),
            run,
        )
        .with_artifacts(artifacts),
    );
    registry
}

fn graph(count: usize, fail: bool, gate_fails: bool) -> String {
    graph_text(&format!(
        "        \"gate\": Gate(fail: {gate_fails}),\n        \"files\": Files(gate: \"gate\", count: {count}, fail: {fail}, dir: \"out/files\"),"
    ))
}

struct Setup {
    ws: Workspace,
    registry: Registry,
}

impl Setup {
    fn new() -> Setup {
        Setup { ws: Workspace::new(), registry: registry() }
    }
    fn folder(&self) -> PathBuf {
        self.ws.path("out/files")
    }
    /// Runs `text` in a new engine on the graph's disk cache, as a new `shellflow run` would.
    fn run(&self, text: &str) -> RunReport {
        self.ws.write("graph.ron", text);
        let graph = self.ws.load(&self.registry);
        let disk = DiskCache::open(DiskCache::folder_for(&self.ws.graph_path()), 1 << 30).unwrap();
        Engine::new(Cache::with_disk(1 << 30, disk)).run(&graph, &RunOptions { threads: 2, ..RunOptions::default() })
    }
    /// Every file in the folder but the record, relative and sorted.
    fn files(&self) -> Vec<String> {
        let mut found = Vec::new();
        let mut dirs = vec![self.folder()];
        while let Some(dir) = dirs.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    dirs.push(path);
                } else if path.file_name().unwrap() != RECORD_FILE {
                    found.push(path.strip_prefix(self.folder()).unwrap().to_string_lossy().replace('\\', "/"));
                }
            }
        }
        found.sort();
        found
    }
    fn record(&self) -> Json {
        let path = self.folder().join(RECORD_FILE);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("no record `{}`: {e}", path.display()));
        serde_json::from_slice(&bytes).unwrap()
    }
    fn write_record(&self, record: &Json) {
        std::fs::write(self.folder().join(RECORD_FILE), serde_json::to_vec(record).unwrap()).unwrap();
    }
}

fn relative(report: &RunReport, folder: &Path) -> Vec<String> {
    let node = report.node("files").unwrap();
    let mut removed: Vec<String> =
        node.removed.iter().map(|p| p.strip_prefix(folder).unwrap().to_string_lossy().replace('\\', "/")).collect();
    removed.sort();
    removed
}

#[test]
fn files_an_earlier_run_wrote_that_the_new_one_does_not_are_removed() {
    let s = Setup::new();
    s.run(&graph(6, false, false));
    assert_eq!(
        s.files(),
        ["index.txt", "part0.txt", "part1.txt", "part3.txt", "part4.txt", "sub2/part2.txt", "sub5/part5.txt"]
    );
    let report = s.run(&graph(2, false, false));
    assert_eq!(report.node("files").unwrap().status, Status::Ran);
    assert_eq!(s.files(), ["index.txt", "part0.txt", "part1.txt"]);
    assert_eq!(relative(&report, &s.folder()), ["part3.txt", "part4.txt", "sub2/part2.txt", "sub5/part5.txt"]);
    assert!(!s.folder().join("sub2").exists(), "a folder the removals emptied goes too");
    let record = s.record();
    assert_eq!(record["format"], "shellflow.written/1");
    let listed: Vec<&str> = record["files"].as_array().unwrap().iter().map(|f| f["path"].as_str().unwrap()).collect();
    assert_eq!(listed, ["part0.txt", "part1.txt", "index.txt"]);
    assert_eq!(record["pending_removal"], json!([]));
    let part0 = &record["files"][0];
    assert_eq!(part0["size"], "this is part0.txt\n".len());
    assert_eq!(part0["blake3"], blake3::hash(b"this is part0.txt\n").to_hex().to_string());
    assert!(part0["modified_ns"].as_u64().unwrap() > 0);
}

#[test]
fn files_the_engine_did_not_write_or_that_changed_since_are_kept() {
    let s = Setup::new();
    s.run(&graph(5, false, false));
    std::fs::write(s.folder().join("notes.md"), "mine").unwrap();
    std::fs::write(s.folder().join("part4.txt"), "edited by hand\n").unwrap();
    let report = s.run(&graph(1, false, false));
    assert_eq!(s.files(), ["index.txt", "notes.md", "part0.txt", "part4.txt"]);
    assert_eq!(relative(&report, &s.folder()), ["part1.txt", "part3.txt", "sub2/part2.txt"]);
    let notes = &report.node("files").unwrap().notes;
    assert!(notes.iter().any(|n| n.contains("part4.txt") && n.contains("changed since")), "{notes:?}");
}

#[test]
fn a_failed_node_leaves_none_of_its_earlier_files_looking_current() {
    let s = Setup::new();
    s.run(&graph(4, false, false));
    let report = s.run(&graph(4, true, false));
    let node = report.node("files").unwrap();
    assert_eq!(node.status, Status::Failed);
    assert!(s.files().is_empty(), "{:?}", s.files());
    assert_eq!(node.removed.len(), 5);
    assert!(node.notes.iter().any(|n| n.contains("removed 5 files of an earlier run")), "{:?}", node.notes);
    assert_eq!(s.record()["files"], json!([]));

    // The cached failure shows again and finds nothing more to remove; a good run writes again.
    let again = s.run(&graph(4, true, false));
    assert!(again.node("files").unwrap().from_cache && again.node("files").unwrap().removed.is_empty());
    s.run(&graph(4, false, false));
    assert_eq!(s.files().len(), 5);
}

#[test]
fn a_node_blocked_by_a_failed_input_leaves_none_of_its_earlier_files_either() {
    let s = Setup::new();
    s.run(&graph(3, false, false));
    let report = s.run(&graph(3, false, true));
    assert_eq!(report.node("files").unwrap().status, Status::Blocked);
    assert!(s.files().is_empty(), "{:?}", s.files());
}

#[test]
fn a_removal_interrupted_by_a_crash_is_finished_by_the_next_run() {
    let s = Setup::new();
    s.run(&graph(5, false, false));
    // The state right after step 2 of a run with count 4: its files written, the new record with
    // part4.txt pending removal, then the process died.
    s.run(&graph(4, false, false));
    std::fs::write(s.folder().join("part4.txt"), "this is part4.txt\n").unwrap();
    let mut record = s.record();
    let part4 = json!({
        "path": "part4.txt",
        "size": 18,
        "blake3": blake3::hash(b"this is part4.txt\n").to_hex().to_string(),
        "modified_ns": 1,
    });
    record["pending_removal"].as_array_mut().unwrap().push(part4);
    s.write_record(&record);

    // The rerun has everything cached and writes nothing, but finishes the removal.
    let report = s.run(&graph(4, false, false));
    assert_eq!(report.node("files").unwrap().status, Status::Cached);
    assert_eq!(relative(&report, &s.folder()), ["part4.txt"]);
    assert!(!s.folder().join("part4.txt").exists());
    assert_eq!(s.record()["pending_removal"], json!([]));
}

#[test]
fn a_folder_another_graph_wrote_since_is_written_again_in_full() {
    let s = Setup::new();
    s.run(&graph(2, false, false));
    // Another graph's node (same kind, other parameters) writes the same folder.
    s.run(&graph(4, false, false));
    // Back to the first: everything is cached, but the folder holds the other run's files.
    let report = s.run(&graph(2, false, false));
    assert_eq!(report.node("files").unwrap().status, Status::Cached);
    assert_eq!(s.files(), ["index.txt", "part0.txt", "part1.txt"]);
}

#[test]
fn a_record_naming_files_outside_its_folder_never_removes_them() {
    let s = Setup::new();
    s.run(&graph(2, false, false));
    let outside = s.ws.path("precious.txt");
    std::fs::write(&outside, "keep me\n").unwrap();
    let mut record = s.record();
    let precious = json!({
        "path": "../../precious.txt",
        "size": 8,
        "blake3": blake3::hash(b"keep me\n").to_hex().to_string(),
        "modified_ns": 1,
    });
    record["files"].as_array_mut().unwrap().push(precious);
    s.write_record(&record);
    let report = s.run(&graph(1, false, false));
    assert!(outside.exists());
    assert!(report.node("files").unwrap().notes.iter().any(|n| n.contains("outside its folder")));
}
