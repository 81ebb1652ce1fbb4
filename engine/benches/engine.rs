//! Engine benchmarks: loading and identifying generated graphs, fully cached reruns, and the
//! latency of `watch`.
//!
//! `cargo bench -p shellflow-engine` runs every measure with repetitions and prints markdown
//! tables (medians). Under `cargo test --all-targets` (no `--bench` argument) it runs each measure
//! once on small graphs, as a smoke test. Pass `load`, `rerun` or `watch` to run only some, and
//! `scaling` for larger graphs and other shapes (`shapes`: loads of up to 100,000 nodes, on one
//! line and as a star; `rerun-large`: cached reruns of 10,000 nodes).
//!
//! The kinds are tiny on purpose (`Source(value)`, `AddOne(x)`, `Sum(a, b)` on numbers), so the
//! times are the engine's own overhead, not node work.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use shellflow_engine::graph_file;
use shellflow_engine::identity::{self, NodeFiles};
use shellflow_engine::{
    watch, Cache, Data, DiskCache, Engine, Graph, KindSpec, NodeError, NodeKind, ParamSpec, ParamType, Registry,
    RunContext, RunOptions, RunReport, Status, Value, Watch, WatchEvent, WatchOptions,
};

// ---------------------------------------------------------------------------------------------
// Test kinds

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Num(f64);
impl Data for Num {
    const TYPE: &'static str = "Num";
}

type Body = fn(&RunContext<'_>) -> Result<Value, NodeError>;

struct Kind {
    spec: KindSpec,
    body: Body,
}

impl NodeKind for Kind {
    fn spec(&self) -> &KindSpec {
        &self.spec
    }
    fn run(&self, ctx: &RunContext<'_>) -> Result<Value, NodeError> {
        (self.body)(ctx)
    }
}

fn num(x: f64) -> Result<Value, NodeError> {
    Value::new(Num(x)).map_err(NodeError::new)
}

fn input(ctx: &RunContext<'_>, i: usize) -> Result<f64, NodeError> {
    Ok(ctx.input::<Num>(i)?.0)
}

fn registry() -> Registry {
    let mut r = Registry::new();
    let mut add = |spec: KindSpec, body: Body| {
        r.register(Kind { spec, body });
    };
    add(
        KindSpec::new::<Num>("Source", 1, "a number").param(ParamSpec::float("value", ParamType::FLOAT, 0.0, "")),
        |ctx| num(ctx.params.f64("value")),
    );
    add(KindSpec::new::<Num>("AddOne", 1, "x + 1").input("x", "Num", ""), |ctx| num(input(ctx, 0)? + 1.0));
    add(KindSpec::new::<Num>("Sum", 1, "a + b").input("a", "Num", "").input("b", "Num", ""), |ctx| {
        num(input(ctx, 0)? + input(ctx, 1)?)
    });
    r
}

// ---------------------------------------------------------------------------------------------
// Generated graphs

/// Nodes per layer of the generated graphs.
const WIDTH: usize = 4;

/// How the generated graphs look beyond their node count.
#[derive(Clone, Copy, PartialEq)]
enum Shape {
    /// The layered DAG of [`graph_text`], one node per line (as people write graphs).
    Layered,
    /// The same graph on a single line (as `ron::to_string` or a script might write it).
    OneLine,
    /// One `Source` read by every other node (`AddOne(x: "n0")`): one node with n − 1 dependants.
    Star,
}

impl Shape {
    fn name(self) -> &'static str {
        match self {
            Shape::Layered => "layered, one node per line",
            Shape::OneLine => "layered, all on one line",
            Shape::Star => "star (one source, n − 1 readers)",
        }
    }
}

fn shaped_text(n: usize, shape: Shape) -> String {
    match shape {
        Shape::Layered => graph_text(n, 0.0),
        Shape::OneLine => graph_text(n, 0.0).lines().map(str::trim).collect::<Vec<_>>().join(" "),
        Shape::Star => {
            let mut text = String::from("Graph(\n    version: 1,\n    nodes: {\n        \"n0\": Source(value: 0.0),\n");
            for i in 1..n {
                text.push_str(&format!("        \"n{i}\": AddOne(x: \"n0\"),\n"));
            }
            text.push_str("    },\n)\n");
            text
        }
    }
}

/// A layered DAG of `n` nodes, one per line: the first layer are `Source`s; in every later layer
/// node `j` is `AddOne` of node `j` of the layer before (even `j`) or `Sum` of nodes `j` and
/// `j + 1` of the layer before (odd `j`). Every node reads one or two earlier nodes and is read by
/// at most two, so the per-node work is the same at every size. `first` is the value of `n0`; the
/// other sources are multiples of π, so no two nodes compute the same thing (the engine would run
/// such twins once: equal execution keys) and a first run really runs every node.
fn graph_text(n: usize, first: f64) -> String {
    let mut text = String::from("Graph(\n    version: 1,\n    nodes: {\n");
    for i in 0..n {
        let (layer, j) = (i / WIDTH, i % WIDTH);
        let line = if layer == 0 {
            let value = if i == 0 { first } else { i as f64 * std::f64::consts::PI };
            format!("        \"n{i}\": Source(value: {value:?}),\n")
        } else {
            let up = |k: usize| (layer - 1) * WIDTH + k % WIDTH;
            if j % 2 == 0 {
                format!("        \"n{i}\": AddOne(x: \"n{}\"),\n", up(j))
            } else {
                format!("        \"n{i}\": Sum(a: \"n{}\", b: \"n{}\"),\n", up(j), up(j + 1))
            }
        };
        text.push_str(&line);
    }
    text.push_str("    },\n)\n");
    text
}

fn load(path: &Path, text: &str, registry: &Registry) -> Graph {
    shellflow_engine::load_str(path, text, registry, &[]).unwrap_or_else(|d| panic!("generated graph: {d}"))
}

fn all_identities(graph: &Graph) -> usize {
    let files: Vec<NodeFiles> = graph.nodes.iter().map(|node| identity::read_files(graph, node)).collect();
    let ids = identity::definition_ids(graph, &files);
    assert!(ids.iter().all(Option::is_some), "every node has an identity");
    ids.len()
}

// ---------------------------------------------------------------------------------------------
// Timing

struct Config {
    /// Real benchmark (`cargo bench`) or a single smoke pass (`cargo test --all-targets`).
    bench: bool,
    min_reps: usize,
    max_reps: usize,
    /// Keep repeating (between `min_reps` and `max_reps`) until this much time is spent.
    budget: Duration,
}

struct Stats {
    min: Duration,
    median: Duration,
    p90: Duration,
    max: Duration,
    reps: usize,
}

fn stats(mut samples: Vec<Duration>) -> Stats {
    assert!(!samples.is_empty());
    samples.sort();
    let n = samples.len();
    let median = if n % 2 == 1 { samples[n / 2] } else { (samples[n / 2 - 1] + samples[n / 2]) / 2 };
    let p90 = samples[(n * 9).div_ceil(10) - 1];
    Stats { min: samples[0], median, p90, max: samples[n - 1], reps: n }
}

/// Calls `f` (which returns the time of the part it measures) repeatedly.
fn repeat(cfg: &Config, mut f: impl FnMut() -> Duration) -> Stats {
    let start = Instant::now();
    let mut samples = Vec::new();
    while samples.len() < cfg.min_reps || (samples.len() < cfg.max_reps && start.elapsed() < cfg.budget) {
        samples.push(f());
    }
    stats(samples)
}

fn fmt(d: Duration) -> String {
    let us = d.as_secs_f64() * 1e6;
    if us < 1_000.0 {
        format!("{us:.1} µs")
    } else if us < 1_000_000.0 {
        format!("{:.2} ms", us / 1e3)
    } else {
        format!("{:.2} s", us / 1e6)
    }
}

fn per_node(d: Duration, n: usize) -> String {
    format!("{:.2} µs", d.as_secs_f64() * 1e6 / n as f64)
}

/// How the per-node time changes from the smallest to the largest size beyond the first (10-node
/// graphs are dominated by fixed costs).
fn growth_note(label: &str, rows: &[(usize, Duration)]) {
    let per = |&(n, d): &(usize, Duration)| d.as_secs_f64() / n as f64;
    if rows.len() < 3 {
        return;
    }
    let (a, b) = (&rows[1], &rows[rows.len() - 1]);
    let ratio = per(b) / per(a);
    let verdict = if ratio < 1.5 { "linear" } else { "SUPERLINEAR" };
    println!("- {label}: per-node time at {} nodes is {ratio:.2}× that at {} nodes → {verdict}", b.0, a.0);
}

// ---------------------------------------------------------------------------------------------
// 1. load + check + identity

fn bench_load(cfg: &Config, registry: &Registry, sizes: &[usize], shape: Shape, title: &str) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("graph.ron");
    println!("### {title}: {}\n", shape.name());
    println!("| nodes | graph text | load + check (median) | of which RON parse | identity (median) | total (median) | total p90 | total per node | reps |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let (mut load_rows, mut parse_rows, mut id_rows, mut total_rows) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &n in sizes {
        let text = shaped_text(n, shape);
        std::fs::write(&path, &text).expect("write the graph");
        let graph = load(&path, &text, registry);
        assert_eq!(graph.nodes.len(), n);
        drop(graph);
        let (mut parses, mut loads, mut ids) = (Vec::new(), Vec::new(), Vec::new());
        let total = repeat(cfg, || {
            // The syntax pass alone (`load_str` starts with it), timed on its own.
            let clock = Instant::now();
            let decl = black_box(graph_file::parse(black_box(&text)).expect("generated graph parses"));
            parses.push(clock.elapsed());
            drop(decl);
            let clock = Instant::now();
            let graph = black_box(load(&path, black_box(&text), registry));
            let loaded = clock.elapsed();
            let id_clock = Instant::now();
            black_box(all_identities(&graph));
            let identified = id_clock.elapsed();
            let total = clock.elapsed();
            drop(graph);
            loads.push(loaded);
            ids.push(identified);
            total
        });
        let (parses, loads, ids) = (stats(parses), stats(loads), stats(ids));
        println!(
            "| {n} | {} KiB | {} | {} | {} | {} | {} | {} | {} |",
            text.len().div_ceil(1024),
            fmt(loads.median),
            fmt(parses.median),
            fmt(ids.median),
            fmt(total.median),
            fmt(total.p90),
            per_node(total.median, n),
            total.reps
        );
        load_rows.push((n, loads.median));
        parse_rows.push((n, parses.median));
        id_rows.push((n, ids.median));
        total_rows.push((n, total.median));
    }
    println!();
    growth_note("load + check", &load_rows);
    growth_note("of which RON parse", &parse_rows);
    growth_note("identity", &id_rows);
    growth_note("total", &total_rows);
    println!();
}

// ---------------------------------------------------------------------------------------------
// 2. fully cached reruns

const CACHE_LIMIT: usize = 1 << 30;

fn disk_engine(folder: &Path) -> Engine {
    let disk = DiskCache::open(folder.to_path_buf(), CACHE_LIMIT as u64).expect("open the disk cache");
    Engine::new(Cache::with_disk(CACHE_LIMIT, disk))
}

fn run_options() -> RunOptions {
    RunOptions { threads: 2, progress: false, targets: None, release_values: false }
}

fn expect_all(report: &RunReport, status: Status, n: usize) {
    let count = report.nodes.iter().filter(|r| r.status == status).count();
    assert_eq!(count, n, "expected every node {status:?}: {:?}", report.nodes.iter().find(|r| r.status != status));
}

fn bench_rerun(cfg: &Config, registry: &Registry, sizes: &[usize], title: &str) {
    println!("### {title}\n");
    println!("| nodes | first run (disk cache, all ran) | new engine on the disk cache (median) | per node | same engine, disk-backed (median) | per node | of which eviction scan | same engine, memory only (median) | per node |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let (mut disk_rows, mut same_rows, mut evict_rows, mut mem_rows) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &n in sizes {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join("graph.ron");
        let text = graph_text(n, 0.0);
        std::fs::write(&path, &text).expect("write the graph");
        let graph = load(&path, &text, registry);
        let folder = DiskCache::folder_for(&path);

        // The first `shellflow run`: every node runs and is stored.
        let clock = Instant::now();
        let first_engine = disk_engine(&folder);
        let first = first_engine.run(&graph, &run_options());
        let first_time = clock.elapsed();
        expect_all(&first, Status::Ran, n);

        // A second `shellflow run`: a new process, so a new engine with an empty memory cache.
        let fresh = repeat(cfg, || {
            let clock = Instant::now();
            let engine = disk_engine(&folder);
            let report = engine.run(&graph, &run_options());
            let elapsed = clock.elapsed();
            expect_all(&report, Status::Cached, n);
            elapsed
        });

        // `watch` after a save that changed nothing the graph depends on: same engine.
        let same = repeat(cfg, || {
            let clock = Instant::now();
            let report = first_engine.run(&graph, &run_options());
            let elapsed = clock.elapsed();
            expect_all(&report, Status::Cached, n);
            elapsed
        });

        // Every run ends by pinning its keys and applying the disk bound (which lists the cache
        // folder when it may be over it); on its own, with no keys to pin:
        let evict = repeat(cfg, || {
            let clock = Instant::now();
            black_box(first_engine.cache().finish_run(&graph.path, &[]));
            clock.elapsed()
        });

        // The same with `--no-cache` (memory only): the engine's bookkeeping alone.
        let memory = Engine::new(Cache::in_memory(CACHE_LIMIT));
        expect_all(&memory.run(&graph, &run_options()), Status::Ran, n);
        let mem = repeat(cfg, || {
            let clock = Instant::now();
            let report = memory.run(&graph, &run_options());
            let elapsed = clock.elapsed();
            expect_all(&report, Status::Cached, n);
            elapsed
        });

        println!(
            "| {n} | {} | {} | {} | {} | {} | {} | {} | {} |",
            fmt(first_time),
            fmt(fresh.median),
            per_node(fresh.median, n),
            fmt(same.median),
            per_node(same.median, n),
            fmt(evict.median),
            fmt(mem.median),
            per_node(mem.median, n),
        );
        disk_rows.push((n, fresh.median));
        same_rows.push((n, same.median));
        evict_rows.push((n, evict.median));
        mem_rows.push((n, mem.median));
    }
    println!();
    growth_note("new engine on the disk cache", &disk_rows);
    growth_note("same engine, disk-backed", &same_rows);
    growth_note("of which eviction scan", &evict_rows);
    growth_note("same engine, memory only", &mem_rows);
    println!();
}

// ---------------------------------------------------------------------------------------------
// 3. watch latency

fn bench_watch(cfg: &Config, registry: &Registry) {
    const NODES: usize = 20;
    let saves = if cfg.bench { 20 } else { 2 };
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path: PathBuf = dir.path().join("graph.ron");
    std::fs::write(&path, graph_text(NODES, 0.0)).expect("write the graph");
    let options = WatchOptions { debounce: watch::DEFAULT_DEBOUNCE, run: run_options(), ..WatchOptions::default() };
    // As `shellflow watch` does: one engine with a disk cache beside the graph.
    let engine = disk_engine(&DiskCache::folder_for(&path));
    let mut watch = Watch::new(&path, registry, engine, options).expect("start watching");
    match watch.evaluate() {
        WatchEvent::Ran(report) => expect_all(&report, Status::Ran, NODES),
        other => panic!("first evaluation: {other:?}"),
    }
    settle(&mut watch);

    let mut latencies = Vec::new();
    let mut run_times = Vec::new();
    for save in 1..=saves {
        // Change one leaf parameter (`n0`'s value); its dependants rerun.
        let text = graph_text(NODES, save as f64 * 100.0);
        // The debouncer polls every quarter of its window; `settle` ends after a whole number of
        // polls, so without an offset every save would land at the same point of the polling
        // cycle. Spread the saves over one cycle instead.
        std::thread::sleep(watch::DEFAULT_DEBOUNCE / 4 * (save % 10) as u32 / 10);
        let clock = Instant::now();
        std::fs::write(&path, text).expect("save the graph");
        let deadline = clock + Duration::from_secs(10);
        let report = loop {
            match watch.next(deadline.saturating_duration_since(Instant::now())) {
                Some(WatchEvent::Ran(report)) => break report,
                Some(WatchEvent::Unchanged) => continue,
                Some(other) => panic!("save {save}: {other:?}"),
                None => panic!("save {save}: no rerun within 10 s"),
            }
        };
        latencies.push(clock.elapsed());
        assert!(report.nodes.iter().any(|r| r.status == Status::Ran), "save {save} reran something");
        assert!(report.nodes.iter().any(|r| r.status == Status::Cached), "save {save} kept something");
        run_times.push(Duration::from_secs_f64(report.total_ms / 1e3));
        // Let the tail of the save's events pass, so saves do not overlap.
        settle(&mut watch);
    }
    let (lat, runs) = (stats(latencies), stats(run_times));
    println!("### Watch latency ({NODES}-node graph, {saves} saves, 2 worker threads)\n");
    println!("| debounce window | save → `Ran` min | median | p90 | max | run part (median) | saves |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    println!(
        "| {} | {} | {} | {} | {} | {} | {} |",
        fmt(watch::DEFAULT_DEBOUNCE),
        fmt(lat.min),
        fmt(lat.median),
        fmt(lat.p90),
        fmt(lat.max),
        fmt(runs.median),
        lat.reps
    );
    println!();
}

/// Handles events until none arrive for a while.
fn settle(watch: &mut Watch<'_>) {
    while let Some(event) = watch.next(Duration::from_millis(300)) {
        if let WatchEvent::LoadFailed(d) = event {
            panic!("unexpected load failure: {d}");
        }
    }
}

// ---------------------------------------------------------------------------------------------

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let bench = args.iter().any(|a| a == "--bench");
    let cfg = if bench {
        Config { bench, min_reps: 11, max_reps: 1_000, budget: Duration::from_millis(1_500) }
    } else {
        Config { bench, min_reps: 1, max_reps: 1, budget: Duration::ZERO }
    };
    let selected: Vec<&str> = args.iter().map(String::as_str).filter(|a| !a.starts_with('-')).collect();
    let wanted = |name: &str| selected.is_empty() || selected.contains(&name);
    let registry = registry();
    if !bench {
        println!("(smoke pass: run `cargo bench -p shellflow-engine` for measurements)\n");
    }
    println!(
        "Engine benchmark, {} available cores, medians of repeated runs\n",
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    );
    if wanted("load") {
        let sizes: &[usize] = if bench { &[10, 100, 1_000, 10_000] } else { &[10, 100] };
        bench_load(&cfg, &registry, sizes, Shape::Layered, "Load + check + identity");
    }
    // Only on request (`cargo bench -p shellflow-engine -- scaling`, or `shapes` / `rerun-large`
    // alone): larger graphs and other shapes.
    let scaling = selected.contains(&"scaling");
    if scaling || selected.contains(&"shapes") {
        let title = "Load + check + identity, other shapes";
        bench_load(&cfg, &registry, &[1_000, 10_000, 30_000, 100_000], Shape::Layered, title);
        bench_load(&cfg, &registry, &[1_000, 3_000, 10_000, 30_000], Shape::OneLine, title);
        bench_load(&cfg, &registry, &[1_000, 10_000, 30_000, 100_000], Shape::Star, title);
    }
    if wanted("rerun") {
        let sizes: &[usize] = if bench { &[10, 100, 1_000] } else { &[10] };
        bench_rerun(&cfg, &registry, sizes, "Fully cached rerun (2 worker threads)");
    }
    if scaling || selected.contains(&"rerun-large") {
        bench_rerun(&cfg, &registry, &[100, 1_000, 10_000], "Fully cached rerun, larger graphs (2 worker threads)");
    }
    if wanted("watch") {
        bench_watch(&cfg, &registry);
    }
}
