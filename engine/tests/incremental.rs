//! What reruns and what does not: identities, early cut-off, the disk cache, parallelism and
//! failure isolation, each stated as a specification with counting nodes.

mod common;

use std::time::Duration;

use common::*;
use shellflow_engine::{Cache, DiskCache, Engine, RunOptions, Status};

const CHAIN: &str = r#"
        "a": Source(value: 1.0),
        "b": Source(value: 10.0),
        "a1": AddOne(x: "a"),
        "b1": AddOne(x: "b"),
        "sum": Sum(a: "a1", b: "b1"),
        "top": AddOne(x: "sum"),
"#;

#[test]
fn editing_a_leaf_parameter_reruns_exactly_that_node_and_its_dependants() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let engine = memory_engine();
    ws.write_graph(CHAIN);
    let first = run(&engine, &ws.load(&registry));
    assert_eq!(ids_with(&first, Status::Ran).len(), 6);

    counter.reset();
    ws.write_graph(&CHAIN.replace("value: 1.0", "value: 2.0"));
    let second = run(&engine, &ws.load(&registry));
    assert_eq!(ids_with(&second, Status::Ran), ["a", "a1", "sum", "top"]);
    assert_eq!(ids_with(&second, Status::Cached), ["b", "b1"]);
    assert_eq!(counter.total(), 4);
}

#[test]
fn an_edit_that_leaves_an_output_unchanged_stops_there() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let engine = memory_engine();
    let graph = |v: &str| format!("\"a\": Source(value: {v}),\n\"r\": Round(x: \"a\"),\n\"top\": AddOne(x: \"r\"),");
    ws.write_graph(&graph("1.2"));
    run(&engine, &ws.load(&registry));

    counter.reset();
    ws.write_graph(&graph("1.3"));
    let report = run(&engine, &ws.load(&registry));
    assert_eq!(ids_with(&report, Status::Ran), ["a", "r"], "Round still gives 1.0, so `top` is not rerun");
    assert_eq!(ids_with(&report, Status::Cached), ["top"]);
    assert_eq!(counter.count("top"), 0);
}

#[test]
fn a_second_run_of_an_unchanged_graph_executes_nothing() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(CHAIN);
    let graph = ws.load(&registry);
    run(&ws.disk_engine(), &graph);

    counter.reset();
    // A new engine, as a new `shellflow run` process would have: only the disk cache carries over.
    let report = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 0);
    assert_eq!(ids_with(&report, Status::Cached).len(), 6);
}

#[test]
fn a_rerun_after_a_parameter_edit_uses_the_disk_cache_for_the_rest() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(CHAIN);
    run(&ws.disk_engine(), &ws.load(&registry));
    counter.reset();
    ws.write_graph(&CHAIN.replace("value: 10.0", "value: 11.0"));
    let report = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(ids_with(&report, Status::Ran), ["b", "b1", "sum", "top"]);
    assert_eq!(counter.count("a1"), 0, "a1's value is loaded from disk, not recomputed");
}

#[test]
fn without_a_disk_cache_every_run_executes_everything() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(CHAIN);
    run(&memory_engine(), &ws.load(&registry));
    run(&memory_engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 12);
}

#[test]
fn results_are_identical_for_one_and_many_threads() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let mut nodes = String::from("\"s0\": Source(value: 0.5),\n");
    for i in 1..40 {
        nodes.push_str(&format!("\"s{i}\": Sum(a: \"s{}\", b: \"s{}\"),\n", i - 1, i / 2));
    }
    ws.write_graph(&nodes);
    let graph = ws.load(&registry);
    let outputs = |threads| {
        let report = memory_engine().run(&graph, &RunOptions { threads, ..RunOptions::default() });
        report.nodes.iter().map(|n| (n.id.clone(), n.output.clone())).collect::<Vec<_>>()
    };
    let one = outputs(1);
    assert_eq!(one, outputs(2));
    assert_eq!(one, outputs(8));
}

#[test]
fn two_independent_slow_nodes_overlap_in_time() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(
        r#""a": Source(value: 1.0),
           "slow1": Slow(x: "a", ms: 300),
           "slow2": Slow(x: "a", ms: 301),"#,
    );
    // (Two nodes of one definition would compute once: see the releasing run's spec below.)
    let graph = ws.load(&registry);
    memory_engine().run(&graph, &RunOptions { threads: 2, ..RunOptions::default() });
    let (start1, end1) = counter.span("slow1");
    let (start2, end2) = counter.span("slow2");
    assert!(start1 < end2 && start2 < end1, "the two slow nodes ran one after the other");
}

#[test]
fn a_failing_node_blocks_only_its_dependants() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(
        r#""a": Source(value: 1.0),
           "bad": Fail(x: "a"),
           "after": AddOne(x: "bad"),
           "after2": AddOne(x: "after"),
           "other": AddOne(x: "a"),"#,
    );
    let report = run(&memory_engine(), &ws.load(&registry));
    assert_eq!(ids_with(&report, Status::Failed), ["bad"]);
    assert_eq!(ids_with(&report, Status::Blocked), ["after", "after2"]);
    assert_eq!(ids_with(&report, Status::Ran), ["a", "other"]);
    assert_eq!(report.node("bad").unwrap().error.as_deref(), Some("the input was not acceptable"));
    assert!(report.failed());
}

#[test]
fn a_cached_failure_shows_its_error_again() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph("\"a\": Source(value: 1.0),\n\"bad\": Fail(x: \"a\"),\n\"after\": AddOne(x: \"bad\"),");
    run(&ws.disk_engine(), &ws.load(&registry));
    counter.reset();
    let report = run(&ws.disk_engine(), &ws.load(&registry));
    let bad = report.node("bad").unwrap();
    assert_eq!(bad.status, Status::Failed);
    assert!(bad.from_cache);
    assert_eq!(bad.error.as_deref(), Some("the input was not acceptable"));
    assert_eq!(report.node("after").unwrap().status, Status::Blocked);
    assert_eq!(counter.total(), 0, "the failure came from the cache, nothing ran");
}

#[test]
fn a_panicking_node_fails_alone_with_its_message_and_location() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(
        "\"a\": Source(value: 1.0),\n\"p\": Panic(x: \"a\"),\n\"q\": AddOne(x: \"p\"),\n\"r\": AddOne(x: \"a\"),",
    );
    let report = run(&memory_engine(), &ws.load(&registry));
    let p = report.node("p").unwrap();
    assert_eq!(p.status, Status::Failed);
    let error = p.error.as_deref().unwrap();
    assert!(error.contains("index out of bounds in a test node"), "{error}");
    assert!(error.contains("common/mod.rs"), "the location is named: {error}");
    assert_eq!(report.node("q").unwrap().status, Status::Blocked);
    assert_eq!(report.node("r").unwrap().status, Status::Ran);
}

/// Flips the last payload byte of every entry: the header still parses and the size is right,
/// only the content differs from what the header's hash names.
fn flip_every_payload(entries: &std::path::Path) {
    for entry in std::fs::read_dir(entries).unwrap() {
        let path = entry.unwrap().path();
        let mut bytes = std::fs::read(&path).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 0x55;
        std::fs::write(&path, bytes).unwrap();
    }
}

#[test]
fn a_cache_hit_is_trusted_by_its_header_and_size_and_a_changed_payload_is_caught_when_loaded() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph("\"a\": Source(value: 1.0),\n\"b\": AddOne(x: \"a\"),\n\"c\": AddOne(x: \"b\"),");
    let first = run(&ws.disk_engine(), &ws.load(&registry));
    flip_every_payload(&DiskCache::folder_for(&ws.graph_path()).join("entries"));

    // A fully cached rerun reads headers only: the payloads were hashed when they were written.
    counter.reset();
    let cached = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 0, "no payload was read, so none was found changed");
    assert_eq!(ids_with(&cached, Status::Cached).len(), 3);

    // A node that needs `c`'s value loads it, and loading hashes it: `c`, and the inputs it
    // needs to run again, are recomputed rather than trusted.
    ws.write_graph(
        "\"a\": Source(value: 1.0),\n\"b\": AddOne(x: \"a\"),\n\"c\": AddOne(x: \"b\"),\n\"d\": AddOne(x: \"c\"),",
    );
    counter.reset();
    let extended = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!((counter.count("a"), counter.count("b"), counter.count("c"), counter.count("d")), (1, 1, 1, 1));
    for id in ["a", "b", "c"] {
        assert_eq!(extended.node(id).unwrap().output, first.node(id).unwrap().output, "{id} has its true value");
    }
    let c = extended.node("c").unwrap();
    assert!(c.notes.iter().any(|n| n.contains("could not be loaded")), "{:?}", c.notes);
}

#[test]
fn cache_verify_hashes_every_entry_and_deletes_those_whose_payload_changed() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph("\"a\": Source(value: 1.0),\n\"b\": AddOne(x: \"a\"),\n\"c\": AddOne(x: \"b\"),");
    let first = run(&ws.disk_engine(), &ws.load(&registry));
    let folder = DiskCache::folder_for(&ws.graph_path());
    let disk = DiskCache::open(folder.clone(), 1 << 30).unwrap();
    let clean = disk.verify();
    assert_eq!((clean.entries, clean.removed.len()), (3, 0), "{clean:?}");

    flip_every_payload(&folder.join("entries"));
    let found = disk.verify();
    assert_eq!(found.entries, 3);
    assert_eq!(found.removed.len(), 3, "{found:?}");
    assert!(found.removed.iter().all(|(_, why)| why.contains("does not hash")), "{found:?}");

    counter.reset();
    let second = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 3, "every deleted entry was recomputed");
    assert_eq!(
        first.nodes.iter().map(|n| &n.output).collect::<Vec<_>>(),
        second.nodes.iter().map(|n| &n.output).collect::<Vec<_>>()
    );
}

#[test]
fn a_truncated_or_garbage_entry_is_refused_at_lookup_and_recomputed() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph("\"a\": Source(value: 1.0),\n\"b\": AddOne(x: \"a\"),\n\"c\": AddOne(x: \"b\"),");
    run(&ws.disk_engine(), &ws.load(&registry));
    let entries = DiskCache::folder_for(&ws.graph_path()).join("entries");
    let paths: Vec<_> = std::fs::read_dir(&entries).unwrap().map(|e| e.unwrap().path()).collect();
    // One truncated by a byte (the header promises more payload), one garbage, one of an older layout.
    let bytes = std::fs::read(&paths[0]).unwrap();
    std::fs::write(&paths[0], &bytes[..bytes.len() - 1]).unwrap();
    std::fs::write(&paths[1], b"SFCACHE2\xff\xff").unwrap();
    std::fs::write(&paths[2], b"SFCACHE1\x02\x00\x00\x00{}").unwrap();
    counter.reset();
    run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 3);
}

#[test]
fn the_disk_cache_evicts_least_recently_used_entries_past_its_bound() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    // Each entry is ~200 bytes; a 1000-byte bound keeps only a few.
    let engine = || ws.disk_engine_bounded(1000);
    run_values_in_turn(&ws, &registry, &engine);
    let disk = DiskCache::open(DiskCache::folder_for(&ws.graph_path()), 1000).unwrap();
    assert!(disk.size() <= 1000, "cache folder holds {} bytes", disk.size());
    // The most recent value survived; the oldest did not.
    counter.reset();
    ws.write_graph("\"a\": Source(value: 19.0),");
    run(&engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 0);
    ws.write_graph("\"a\": Source(value: 0.0),");
    run(&engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 1);
}

/// Runs the graph with one source of value 0, 1, … 19 in turn (twenty entries of a couple of
/// hundred bytes, the oldest least recently used).
fn run_values_in_turn(ws: &Workspace, registry: &shellflow_engine::Registry, engine: &dyn Fn() -> Engine) {
    for v in 0..20 {
        ws.write_graph(&format!("\"a\": Source(value: {v}.0),"));
        run(&engine(), &ws.load(registry));
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Twenty sources: twenty entries of a couple of hundred bytes each, several kilobytes in all.
fn twenty_sources(offset: usize) -> String {
    (0..20).map(|i| format!("\"s{i}\": Source(value: {}.0),\n", i + offset)).collect()
}

#[test]
fn the_latest_run_is_never_evicted_so_the_bound_is_soft_and_the_report_says_so() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let engine = || ws.disk_engine_bounded(1000);
    ws.write_graph(&twenty_sources(0));
    let first = run(&engine(), &ws.load(&registry));
    let disk = first.cache.disk.clone().unwrap();
    assert!(disk.exceeded() && disk.bytes > 1000, "{disk:?}");
    assert_eq!(disk.evicted, 0, "nothing but the latest run is there to evict");
    let note = first.disk_cache_note().expect("the report says the bound is exceeded");
    assert!(note.contains("soft") && note.contains("--cache-size-mb"), "{note}");

    counter.reset();
    let again = run(&engine(), &ws.load(&registry));
    assert_eq!(counter.total(), 0, "the whole latest run is still cached");
    assert_eq!(ids_with(&again, Status::Cached).len(), 20);
}

#[test]
fn another_graphs_latest_run_is_kept_while_its_file_exists() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let engine = || ws.disk_engine_bounded(1000);
    let other = ws.path("other.ron");
    std::fs::write(&other, graph_text(&twenty_sources(100))).unwrap();
    let load_other = || shellflow_engine::load_file(&other, &registry, &[]).unwrap();
    run(&engine(), &load_other());
    ws.write_graph(&twenty_sources(0));
    let mine = run(&engine(), &ws.load(&registry));
    assert_eq!(mine.cache.disk.as_ref().unwrap().evicted, 0, "the other graph's run is pinned too");
    counter.reset();
    run(&engine(), &load_other());
    assert_eq!(counter.total(), 0);

    // Once its graph file is gone, its entries are what the bound evicts.
    std::fs::remove_file(&other).unwrap();
    let after = run(&engine(), &ws.load(&registry));
    assert_eq!(after.cache.disk.as_ref().unwrap().evicted, 20);
}

#[test]
fn a_node_that_runs_again_because_its_entry_was_evicted_says_so() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let engine = || ws.disk_engine_bounded(1000);
    run_values_in_turn(&ws, &registry, &engine);
    ws.write_graph("\"a\": Source(value: 0.0),");
    let report = run(&engine(), &ws.load(&registry));
    let a = report.node("a").unwrap();
    assert_eq!(a.status, Status::Ran);
    assert!(a.recomputed_after_eviction);
    assert!(a.notes.iter().any(|n| n.contains("evicted")), "{:?}", a.notes);

    // A node that runs for the first time was not evicted.
    ws.write_graph("\"a\": Source(value: 0.0),\n\"b\": AddOne(x: \"a\"),");
    let b = run(&engine(), &ws.load(&registry)).node("b").unwrap().clone();
    assert_eq!(b.status, Status::Ran);
    assert!(!b.recomputed_after_eviction && b.notes.is_empty(), "{:?}", b.notes);
}

#[test]
fn the_memory_cache_keeps_the_latest_run_past_its_bound_for_the_next_rerun() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let engine = Engine::new(Cache::in_memory(64));
    ws.write_graph(&twenty_sources(0));
    let first = run(&engine, &ws.load(&registry));
    assert!(first.cache.memory.exceeded(), "{:?}", first.cache.memory);
    assert!(first.memory_cache_note().unwrap().contains("--memory-cache-mb"));
    counter.reset();
    run(&engine, &ws.load(&registry));
    assert_eq!(counter.total(), 0);

    // The run after the next one may evict what only the earlier run used.
    ws.write_graph(&twenty_sources(50));
    let third = run(&engine, &ws.load(&registry));
    assert_eq!(third.cache.memory.evicted, 20, "{:?}", third.cache.memory);
}

#[test]
fn a_cached_run_checks_saved_files_against_their_recorded_size_and_time_not_their_content() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph("\"a\": Source(value: 1.0, save: \"out/a.txt\"),");
    run(&ws.disk_engine(), &ws.load(&registry));
    let saved = ws.path("out/a.txt");
    let stamp = filetime::FileTime::from_last_modification_time(&std::fs::metadata(&saved).unwrap());

    // Other bytes of the same length, the time stamp put back: a cached run does not read it.
    std::fs::write(&saved, "7\n").unwrap();
    filetime::set_file_mtime(&saved, stamp).unwrap();
    let trusted = run(&ws.disk_engine(), &ws.load(&registry));
    assert!(trusted.node("a").unwrap().wrote.is_empty());
    assert_eq!(std::fs::read_to_string(&saved).unwrap(), "7\n");

    // `cache verify` reads it, finds it changed and drops the record: the next run rewrites it.
    let disk = DiskCache::open(DiskCache::folder_for(&ws.graph_path()), 1 << 30).unwrap();
    let found = disk.verify();
    assert_eq!((found.files, found.records_removed.len()), (1, 1), "{found:?}");
    let rewritten = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(rewritten.node("a").unwrap().wrote, std::slice::from_ref(&saved));
    assert_eq!(std::fs::read_to_string(&saved).unwrap(), "1\n");

    // A file touched since (same content, new time) is read and, being the same, not rewritten.
    std::thread::sleep(Duration::from_millis(20));
    std::fs::write(&saved, "1\n").unwrap();
    let touched = run(&ws.disk_engine(), &ws.load(&registry));
    assert!(touched.node("a").unwrap().wrote.is_empty());
    // Changed content of another length is rewritten without anything read.
    std::fs::write(&saved, "12\n").unwrap();
    let changed = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(changed.node("a").unwrap().wrote, std::slice::from_ref(&saved));
    assert_eq!(counter.count("a"), 1, "the node itself ran once");
}

#[test]
fn a_file_is_identified_by_its_content_not_its_time_stamp() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write("n.txt", "41\n");
    ws.write_graph("\"n\": Read(path: \"n.txt\"),\n\"m\": AddOne(x: \"n\"),");
    let engine = memory_engine();
    run(&engine, &ws.load(&registry));
    counter.reset();
    std::thread::sleep(Duration::from_millis(20));
    ws.write("n.txt", "41\n"); // rewritten, same bytes
    let same = run(&engine, &ws.load(&registry));
    assert_eq!(counter.total(), 0);
    assert_eq!(ids_with(&same, Status::Cached), ["m", "n"]);
    ws.write("n.txt", "42\n");
    let changed = run(&engine, &ws.load(&registry));
    assert_eq!(ids_with(&changed, Status::Ran), ["m", "n"]);
}

#[test]
fn a_missing_input_file_fails_its_node_with_the_path() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph("\"n\": Read(path: \"missing.txt\"),\n\"m\": AddOne(x: \"n\"),\n\"k\": Source(value: 1.0),");
    let report = run(&memory_engine(), &ws.load(&registry));
    let error = report.node("n").unwrap().error.clone().unwrap();
    assert!(error.contains("missing.txt"), "{error}");
    assert_eq!(report.node("m").unwrap().status, Status::Blocked);
    assert_eq!(report.node("k").unwrap().status, Status::Ran);
}

#[test]
fn saves_are_written_atomically_and_not_rewritten_when_unchanged() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let graph = |v: &str| {
        format!("\"a\": Source(value: {v}, save: \"out/a.txt\"),\n\"r\": Round(x: \"a\", save: \"out/r.txt\"),")
    };
    ws.write_graph(&graph("1.2"));
    let first = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(std::fs::read_to_string(ws.path("out/r.txt")).unwrap(), "1\n");
    assert_eq!(first.node("r").unwrap().wrote, [ws.path("out/r.txt")]);
    let modified = std::fs::metadata(ws.path("out/r.txt")).unwrap().modified().unwrap();

    std::thread::sleep(Duration::from_millis(20));
    ws.write_graph(&graph("1.3"));
    let second = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(second.node("a").unwrap().wrote, [ws.path("out/a.txt")]);
    assert!(second.node("r").unwrap().wrote.is_empty(), "r.txt has the same content");
    assert_eq!(std::fs::metadata(ws.path("out/r.txt")).unwrap().modified().unwrap(), modified);

    // A deleted save is written again even though the node is cached.
    std::fs::remove_file(ws.path("out/r.txt")).unwrap();
    let third = run(&ws.disk_engine(), &ws.load(&registry));
    assert_eq!(third.node("r").unwrap().status, Status::Cached);
    assert_eq!(third.node("r").unwrap().wrote, [ws.path("out/r.txt")]);
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(ws.path("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn running_one_node_evaluates_only_what_it_needs() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(CHAIN);
    let report = memory_engine()
        .run(&ws.load(&registry), &RunOptions { targets: Some(vec!["a1".into()]), ..RunOptions::default() });
    assert_eq!(ids_with(&report, Status::Ran), ["a", "a1"]);
    assert_eq!(ids_with(&report, Status::Skipped), ["b", "b1", "sum", "top"]);
}

#[test]
fn variants_of_one_graph_share_their_common_upstream() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    let engine = memory_engine();
    ws.write_graph(CHAIN);
    for v in [20.0, 30.0, 40.0] {
        let graph = shellflow_engine::load_file(
            &ws.graph_path(),
            &registry,
            &[shellflow_engine::Override::parse(&format!("b.value={v}")).unwrap()],
        )
        .unwrap();
        run(&engine, &graph);
    }
    assert_eq!(counter.count("a1"), 1, "the branch not touched by the sweep ran once");
    assert_eq!(counter.count("b1"), 3);
}

#[test]
fn bumping_a_kinds_version_invalidates_its_cached_results() {
    use shellflow_engine::{FnKind, KindSpec, NodeError, ParamSpec, ParamType, Registry, Value};
    fn registry_at(version: u32) -> Registry {
        let mut r = Registry::new();
        r.register(FnKind::new(
            KindSpec::new::<Num>("Versioned", version, "a number").param(ParamSpec::float(
                "value",
                ParamType::FLOAT,
                1.0,
                "",
            )),
            |ctx| Value::new(Num(ctx.params.f64("value"))).map_err(NodeError::new),
        ));
        r
    }
    let ws = Workspace::new();
    ws.write_graph("\"a\": Versioned(value: 2.0),");
    let v1 = registry_at(1);
    run(&ws.disk_engine(), &ws.load(&v1));
    assert_eq!(ids_with(&run(&ws.disk_engine(), &ws.load(&v1)), Status::Cached), ["a"]);
    let v2 = registry_at(2);
    assert_eq!(ids_with(&run(&ws.disk_engine(), &ws.load(&v2)), Status::Ran), ["a"]);
}

#[test]
fn two_nodes_doing_the_same_computation_on_equal_inputs_share_one_result() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph("\"a\": Source(value: 4.0),\n\"x\": AddOne(x: \"a\"),\n\"y\": AddOne(x: \"x\"),");
    let engine = memory_engine();
    run(&engine, &ws.load(&registry));
    counter.reset();
    // A second branch with the same definition as the first: nothing new to compute.
    ws.write_graph("\"a\": Source(value: 4.0),\n\"x\": AddOne(x: \"a\"),\n\"y\": AddOne(x: \"x\"),\n\"a2\": Source(value: 4.0),\n\"x2\": AddOne(x: \"a2\"),");
    let report = run(&engine, &ws.load(&registry));
    assert_eq!(ids_with(&report, Status::Cached), ["a", "a2", "x", "x2", "y"]);
    assert_eq!(counter.total(), 0);
}

#[test]
fn a_run_that_releases_values_holds_none_past_its_last_reader_and_computes_each_node_once() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    // `x` and `x2` have one definition, so one key and one memory entry, read by `y` both; on
    // four threads they may start together, and the second waits for the first's result.
    ws.write_graph(&format!(
        "{CHAIN}\"x\": AddOne(x: \"top\"),\n\"x2\": AddOne(x: \"top\"),\n\"y\": Sum(a: \"x\", b: \"x2\"),"
    ));
    let graph = ws.load(&registry);
    let y = graph.index_of("y").unwrap();
    let releasing = RunOptions { threads: 4, release_values: true, ..RunOptions::default() };
    let engine = memory_engine();
    let (report, outputs) = engine.run_with_outputs(&graph, &releasing, &[y]);
    assert!(report.nodes.iter().all(|n| n.notes.is_empty()), "nothing ran again: {:?}", report.nodes);
    assert!(graph.nodes.iter().all(|n| counter.count(&n.id) <= 1), "no node ran twice");
    assert_eq!(counter.count("x") + counter.count("x2"), 1, "one definition computed once");
    let y_value = outputs[0].clone().expect("the wanted value is kept");
    assert_eq!(report.cache.memory.bytes, y_value.encoded_len() as u64, "only the wanted value is left in memory");

    let (_, kept) = memory_engine().run_with_outputs(&graph, &RunOptions { threads: 1, ..RunOptions::default() }, &[y]);
    assert_eq!(kept[0].as_ref().map(|v| v.hash()), Some(y_value.hash()));

    // A rerun on the disk cache that releases gets everything back from the disk.
    let disk = ws.disk_engine();
    run(&disk, &graph);
    counter.reset();
    let cached = ws.disk_engine().run(&graph, &releasing);
    assert_eq!(counter.total(), 0);
    assert_eq!(ids_with(&cached, Status::Cached).len(), graph.nodes.len());
}
