//! One cache folder shared by programs built from different code, and by processes running at
//! the same time: a registry's build id is part of every node identity, so results of another
//! build are never reused; a run holds the folder's process lock shared, and sweeping or
//! evicting (which take it exclusively) waits for a time when no run is using the folder.

mod common;

use common::*;
use shellflow_engine::{Cache, DiskCache, Engine, Status};

const CHAIN: &str = r#"
        "a": Source(value: 1.0),
        "b": AddOne(x: "a"),
        "c": AddOne(x: "b"),
"#;

fn registry_of_build(counter: &Counter, build: &str) -> shellflow_engine::Registry {
    let mut registry = registry(counter);
    registry.set_build_id(build);
    registry
}

#[test]
fn results_of_another_build_are_never_reused_and_those_of_the_same_build_always_are() {
    let counter = Counter::default();
    let ws = Workspace::new();
    ws.write_graph(CHAIN);
    let old = registry_of_build(&counter, "shellflow-nodes 0.1.0+aaaa");
    let new = registry_of_build(&counter, "shellflow-nodes 0.1.0+bbbb");

    assert_eq!(ids_with(&run(&ws.disk_engine(), &ws.load(&old)), Status::Ran), ["a", "b", "c"]);
    // Same kinds, versions and parameters, other code: everything runs again, even the
    // nodes whose inputs come out equal (the execution key includes the build too).
    assert_eq!(ids_with(&run(&ws.disk_engine(), &ws.load(&new)), Status::Ran), ["a", "b", "c"]);
    // Each build finds its own results in the shared folder.
    assert_eq!(ids_with(&run(&ws.disk_engine(), &ws.load(&old)), Status::Cached), ["a", "b", "c"]);
    assert_eq!(ids_with(&run(&ws.disk_engine(), &ws.load(&new)), Status::Cached), ["a", "b", "c"]);
    assert_eq!(counter.total(), 6);
}

#[test]
fn a_loaded_graph_carries_its_registrys_build_id() {
    let counter = Counter::default();
    let ws = Workspace::new();
    ws.write_graph(CHAIN);
    assert_eq!(ws.load(&registry(&counter)).build_id, "");
    assert_eq!(ws.load(&registry_of_build(&counter, "b1")).build_id, "b1");
}

fn tiny_cache(ws: &Workspace) -> Engine {
    let folder = DiskCache::folder_for(&ws.graph_path());
    // Each entry is ~200 bytes: a bound of 300 keeps about one.
    Engine::new(Cache::with_disk(1 << 20, DiskCache::open(folder, 300).unwrap()))
}

fn entries(ws: &Workspace) -> usize {
    std::fs::read_dir(DiskCache::folder_for(&ws.graph_path()).join("entries")).unwrap().count()
}

#[test]
fn no_entry_is_evicted_while_another_process_holds_the_folder_for_a_run() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let ws = Workspace::new();
    ws.write_graph(CHAIN);
    let folder = DiskCache::folder_for(&ws.graph_path());
    std::fs::create_dir_all(&folder).unwrap();
    run(&tiny_cache(&ws), &ws.load(&registry));
    assert_eq!(entries(&ws), 3, "the latest run's entries are kept over the bound (it is soft)");

    // Another process in the middle of a run (a lock on its own open file, as a process has).
    let other = DiskCache::open(folder.clone(), 1 << 30).unwrap();
    let in_run = other.hold_shared().expect("the folder can be locked");
    // An edit: three new entries, and the first run's three are no run's latest any more.
    ws.write_graph(&CHAIN.replace("value: 1.0", "value: 10.0"));
    run(&tiny_cache(&ws), &ws.load(&registry));
    assert_eq!(entries(&ws), 6, "over the bound, but nothing is evicted under the other run");
    assert!(other.try_hold_exclusive().is_none(), "the other run still holds it");

    drop(in_run);
    let report = run(&tiny_cache(&ws), &ws.load(&registry));
    assert_eq!(ids_with(&report, Status::Cached), ["a", "b", "c"]);
    assert_eq!(entries(&ws), 3, "once alone, the run that ends evicts the entries no run pins");
}

#[test]
fn opening_the_folder_skips_the_sweep_while_another_process_is_in_a_run_and_does_it_later() {
    let ws = Workspace::new();
    let folder = DiskCache::folder_for(&ws.graph_path());
    let first = DiskCache::open(folder.clone(), 1 << 30).unwrap();
    let dead = folder.join("entries").join(".shellflow-dead01.tmp");
    std::fs::write(&dead, b"half an entry").unwrap();
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
    std::fs::File::options().write(true).open(&dead).unwrap().set_modified(old).unwrap();

    let in_run = first.hold_shared().unwrap();
    let opened = DiskCache::open(folder.clone(), 1 << 30).unwrap();
    assert!(opened.swept().files.is_empty() && dead.exists(), "not swept under a running process");
    drop(in_run);
    let opened = DiskCache::open(folder.clone(), 1 << 30).unwrap();
    assert_eq!(opened.swept().files, std::slice::from_ref(&dead));
    assert!(!dead.exists());
}

#[test]
fn runs_share_the_folder_at_once_while_a_sweep_or_eviction_holds_it_alone() {
    let ws = Workspace::new();
    let folder = DiskCache::folder_for(&ws.graph_path());
    let a = DiskCache::open(folder.clone(), 1 << 30).unwrap();
    let b = DiskCache::open(folder.clone(), 1 << 30).unwrap();
    let run_a = a.hold_shared().unwrap();
    let run_b = b.hold_shared().expect("two runs at once");
    assert!(a.try_hold_exclusive().is_none());
    drop((run_a, run_b));
    let alone = a.try_hold_exclusive().expect("no run: a sweep may start");
    // A run that starts meanwhile waits for it (moments), then goes on.
    let waiter = std::thread::spawn(move || b.hold_shared().is_some());
    std::thread::sleep(std::time::Duration::from_millis(100));
    assert!(!waiter.is_finished(), "the run waits for the sweep");
    drop(alone);
    assert!(waiter.join().unwrap());
}
