//! The `shellflow` command line: argument parsing and printing around the engine.
//!
//! This binary does two things: define the command line (clap) and glue the engine
//! (`shellflow-engine`) to the node kinds (`shellflow-nodes`). No graph logic lives here.
//! Exit status: 0 when everything ran, 1 when a node failed, 2 when the graph (or the command
//! line) has errors.

mod viewer;

// Everything this binary prints can quote a user's bytes (graph text, node ids, paths, a mesh
// file's lines), so the printing macros of this file are replaced by ones that show the text
// through `escape_controls`: no control character reaches the terminal. JSON documents go out
// with `std::println!` after `escape_controls_json`.
macro_rules! print {
    ($($arg:tt)*) => { std::print!("{}", shellflow_engine::escape_controls(&format!($($arg)*))) };
}
macro_rules! println {
    () => { std::println!() };
    ($($arg:tt)*) => { std::println!("{}", shellflow_engine::escape_controls(&format!($($arg)*))) };
}
macro_rules! eprint {
    ($($arg:tt)*) => { std::eprint!("{}", shellflow_engine::escape_controls(&format!($($arg)*))) };
}
macro_rules! eprintln {
    () => { std::eprintln!() };
    ($($arg:tt)*) => { std::eprintln!("{}", shellflow_engine::escape_controls(&format!($($arg)*))) };
}

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Parser, Subcommand, ValueEnum};
use shellflow_engine::{
    load_file_with, Cache, Diagnostics, Engine, LoadOptions, Override, Registry, RunOptions, RunReport, Status, Watch,
    WatchEvent, WatchOptions,
};
use shellflow_session::compare::Comparison;
use shellflow_session::{final_nodes, model_name, stats_rows_from_report as stats_rows, CacheSettings, CompareError};

/// `--version` with the build of the node kinds, which every node identity includes.
static LONG_VERSION: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| format!("{}\nnode kinds: {}", env!("CARGO_PKG_VERSION"), shellflow_nodes::BUILD_ID));

#[derive(Parser)]
#[command(
    name = "shellflow",
    version,
    long_version = LONG_VERSION.as_str(),
    about = "Turn SDQ quad meshes into double-shell pieces for non-planar robotic 3D printing."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a graph: execute the nodes whose inputs changed, reuse the cache for the rest.
    Run(RunArgs),
    /// Load and type-check a graph without running it.
    Check(CheckArgs),
    /// Run a graph, then rerun it on every save of the graph or of a file it reads.
    Watch(WatchArgs),
    /// List every node kind with its ports, parameters, defaults and a line of doc.
    Nodes(NodesArgs),
    /// Run variants (graph files, a grid of --set values, or branches) and compare them in one
    /// table, as the paper's Table 1; variants share their cached upstream nodes.
    Compare(CompareArgs),
    /// Run a graph once, then serve a 3-D viewer of its outputs on http://127.0.0.1:PORT/.
    View(ViewArgs),
    /// Run a graph (cached) and render one node's output (a Mesh, a Partition or pieces) to PNG.
    Snapshot(SnapshotArgs),
    /// Look after a graph's disk cache.
    #[command(subcommand)]
    Cache(CacheCommand),
}

#[derive(Subcommand)]
enum CacheCommand {
    /// Read and hash everything a run trusts without reading: every cache entry (a run checks
    /// its header and size), every saved file and every file of the graph's export folders (a
    /// run checks their recorded size and modification time). What does not verify is deleted
    /// or forgotten, so the next run recomputes or rewrites it; exits with 1 when anything did
    /// not verify.
    Verify(CacheVerifyArgs),
}

#[derive(Args)]
struct CacheVerifyArgs {
    #[command(flatten)]
    graph: GraphArgs,
    /// The disk cache folder (default: `.shellflow-cache` beside the graph).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
}

#[derive(Args)]
struct ViewArgs {
    #[command(flatten)]
    graph: GraphArgs,
    #[command(flatten)]
    exec: ExecArgs,
    /// Also show this graph (a variant), its nodes selectable beside the first one's (repeatable;
    /// `--set` applies to the first graph only).
    #[arg(long, value_name = "GRAPH")]
    beside: Vec<PathBuf>,
    /// The loopback port to serve on (0: any free port; the address is printed).
    #[arg(long, default_value_t = 7878)]
    port: u16,
}

#[derive(Args)]
struct SnapshotArgs {
    #[command(flatten)]
    graph: GraphArgs,
    /// The node whose output to render.
    node: String,
    /// The PNG file to write.
    out: PathBuf,
    #[command(flatten)]
    exec: ExecArgs,
    /// Width of each of the four views, in pixels.
    #[arg(long, default_value_t = 800)]
    tile_width: u32,
    /// Height of each of the four views, in pixels.
    #[arg(long, default_value_t = 600)]
    tile_height: u32,
}

#[derive(Args)]
struct CompareArgs {
    /// The graph files; each is a variant (with --set, each is combined with every grid point).
    #[arg(required = true)]
    graphs: Vec<PathBuf>,
    /// NODE.PARAM=V1,V2,… : one variant per value; several --set make a grid.
    #[arg(long = "set", value_name = "NODE.PARAM=V1,V2,...")]
    set: Vec<String>,
    /// Compare these nodes of each graph (branches side by side) instead of its final nodes.
    #[arg(long = "node", value_name = "ID")]
    nodes: Vec<String>,
    /// Print CSV instead of a markdown table.
    #[arg(long)]
    csv: bool,
    /// Let the graphs write outside their folders (as `allow_outside: true` in a graph file).
    #[arg(long)]
    allow_outside: bool,
    #[command(flatten)]
    exec: ExecArgs,
}

#[derive(Args)]
struct GraphArgs {
    /// The graph file (RON).
    graph: PathBuf,
    /// Override a parameter: NODE.PARAM=VALUE, VALUE in RON syntax (repeatable).
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    set: Vec<String>,
    /// Let the graph write outside its folder (as `allow_outside: true` in the graph file).
    #[arg(long)]
    allow_outside: bool,
}

#[derive(Args)]
struct ExecArgs {
    /// Worker threads (default: the number of cores).
    #[arg(long, short = 'j')]
    threads: Option<usize>,
    /// Neither read nor write the disk cache.
    #[arg(long)]
    no_cache: bool,
    /// The disk cache folder (default: `.shellflow-cache` beside the graph).
    #[arg(long, value_name = "DIR")]
    cache_dir: Option<PathBuf>,
    /// Bound of the disk cache in MiB; least recently used entries are evicted past it. The
    /// bound is soft: what the latest run of each graph (whose file still exists) produced is
    /// never evicted, so the folder may hold more; the run's output says so when it does.
    #[arg(long, value_name = "MIB", default_value_t = 2048)]
    cache_size_mb: u64,
    /// Bound of the memory cache in MiB (what `watch` keeps between reruns, counted as the
    /// values' encoded size); least recently used values are evicted past it. Soft as well:
    /// the latest run's values are kept until the next run finishes (said when exceeded).
    /// `run` keeps none past the node that reads it last: its process ends with the run.
    #[arg(long, value_name = "MIB", default_value_t = 1024)]
    memory_cache_mb: u64,
}

#[derive(Clone, Copy, ValueEnum)]
enum ReportFormat {
    Text,
    Json,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    graph: GraphArgs,
    #[command(flatten)]
    exec: ExecArgs,
    /// `json` prints one JSON document on stdout describing every node.
    #[arg(long, value_enum, default_value = "text")]
    report: ReportFormat,
    /// Run only these nodes and what they need (repeatable).
    #[arg(long = "node", value_name = "ID")]
    nodes: Vec<String>,
}

#[derive(Args)]
struct CheckArgs {
    #[command(flatten)]
    graph: GraphArgs,
}

#[derive(Args)]
struct WatchArgs {
    #[command(flatten)]
    graph: GraphArgs,
    #[command(flatten)]
    exec: ExecArgs,
    /// How long a burst of file events must be quiet before rerunning, in milliseconds.
    #[arg(long, default_value_t = 50)]
    debounce_ms: u64,
    /// Also serve the 3-D viewer, updated after every rerun.
    #[arg(long)]
    view: bool,
    /// With --view: also watch and show this graph (a variant), its nodes selectable beside the
    /// first one's (repeatable; `--set` applies to the first graph only).
    #[arg(long, value_name = "GRAPH", requires = "view")]
    beside: Vec<PathBuf>,
    /// The viewer's loopback port (with --view; 0: any free port).
    #[arg(long, default_value_t = 7878)]
    port: u16,
}

#[derive(Args)]
struct NodesArgs {
    /// Print the catalogue as JSON.
    #[arg(long)]
    json: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let registry = shellflow_nodes::registry();
    match cli.command {
        Command::Run(args) => run(&registry, args),
        Command::Check(args) => check(&registry, args),
        Command::Watch(args) => watch(&registry, args),
        Command::Nodes(args) => nodes(&registry, args),
        Command::Compare(args) => compare(&registry, args),
        Command::View(args) => view(&registry, args),
        Command::Snapshot(args) => snapshot(&registry, args),
        Command::Cache(CacheCommand::Verify(args)) => cache_verify(&registry, args),
    }
}

fn overrides(args: &GraphArgs) -> Result<Vec<Override>, ExitCode> {
    args.set.iter().map(|s| Override::parse(s)).collect::<Result<_, _>>().map_err(|err| {
        eprintln!("error: --set {err}");
        ExitCode::from(2)
    })
}

/// Loads and checks the graph with its `--set` overrides, printing problems (exit status 2).
fn load_graph(registry: &Registry, args: &GraphArgs) -> Result<shellflow_engine::Graph, ExitCode> {
    let options = LoadOptions { overrides: overrides(args)?, allow_outside: args.allow_outside, outputs_under: None };
    load_file_with(&args.graph, registry, &options).map_err(|diagnostics| {
        print_diagnostics(&diagnostics);
        ExitCode::from(2)
    })
}

fn print_diagnostics(diagnostics: &Diagnostics) {
    eprintln!("{diagnostics}");
    let n = diagnostics.len();
    eprintln!("{n} error{} in the graph; nothing ran", if n == 1 { "" } else { "s" });
}

fn engine_for(graph: &Path, exec: &ExecArgs) -> Engine {
    let settings = CacheSettings {
        disk: !exec.no_cache,
        dir: exec.cache_dir.clone(),
        disk_limit_mb: exec.cache_size_mb,
        memory_limit_mb: exec.memory_cache_mb,
    };
    let (engine, note) = shellflow_session::open_engine(graph, &settings);
    if let Some(note) = note {
        eprintln!("{note}");
    }
    engine
}

fn run_options(exec: &ExecArgs, targets: Option<Vec<String>>) -> RunOptions {
    let mut options = RunOptions { progress: true, targets, ..RunOptions::default() };
    if let Some(threads) = exec.threads {
        options.threads = threads.max(1);
    }
    options
}

fn run(registry: &Registry, args: RunArgs) -> ExitCode {
    let graph = match load_graph(registry, &args.graph) {
        Ok(graph) => graph,
        Err(code) => return code,
    };
    for id in &args.nodes {
        if graph.index_of(id).is_none() {
            eprintln!("error: --node {id}: the graph has no node \"{id}\"");
            return ExitCode::from(2);
        }
    }
    let targets = (!args.nodes.is_empty()).then(|| args.nodes.clone());
    let engine = engine_for(&args.graph.graph, &args.exec);
    let finals = final_nodes(&graph, &args.nodes);
    // The process ends with the run: values are dropped as soon as no node needs them.
    let report = engine.run(&graph, &RunOptions { release_values: true, ..run_options(&args.exec, targets) });
    match args.report {
        ReportFormat::Json => std::println!("{}", shellflow_engine::escape_controls_json(&report.to_json())),
        ReportFormat::Text => {
            print!("{}", node_table(&report));
            eprint!("{}", cache_notes(&report));
            let rows = stats_rows(&graph, &finals, &report, &model_name(&args.graph.graph));
            if !rows.is_empty() {
                print!("\n{}", shellflow_nodes::stats::markdown_table(&rows));
                print!("{}", shellflow_nodes::stats::failures_text(&rows));
            }
        }
    }
    eprint!("{}", report.errors());
    if report.failed() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// The run's notes on the cache: a bound exceeded (they are soft).
fn cache_notes(report: &RunReport) -> String {
    [report.disk_cache_note(), report.memory_cache_note()]
        .into_iter()
        .flatten()
        .map(|n| {
            n + "
"
        })
        .collect()
}

fn compare(registry: &Registry, args: CompareArgs) -> ExitCode {
    if let Err(err) = shellflow_session::variant_grid(&args.set) {
        eprintln!("error: {err}");
        return ExitCode::from(2);
    }
    let engine = engine_for(&args.graphs[0], &args.exec);
    let options = run_options(&args.exec, None);
    let comparison = Comparison {
        graphs: args.graphs.clone(),
        sets: args.set.clone(),
        nodes: args.nodes.clone(),
        allow_outside: args.allow_outside,
    };
    let mut failed = false;
    let result = shellflow_session::compare(registry, &engine, &comparison, &options, |variant| {
        let report = &variant.report;
        let written_to = match &variant.outputs_in {
            Some(shown) => format!("; its outputs are in {}/", shown.display()),
            None => String::new(),
        };
        eprintln!(
            "{}: ran {} nodes, {} from the cache ({:.0} ms){written_to}",
            variant.label,
            report.with_status(Status::Ran).len(),
            report.with_status(Status::Cached).len(),
            report.total_ms
        );
        eprint!("{}{}{}", report.notes(), cache_notes(report), report.errors());
        failed |= report.failed();
        if variant.rows.is_empty() && !report.failed() {
            eprintln!("{}: no finished piece chain (a Ribs or RobotExport node) to compare", variant.label);
        }
    });
    let variants = match result {
        Ok(variants) => variants,
        Err(CompareError::Load { diagnostics, .. }) => {
            print_diagnostics(&diagnostics);
            return ExitCode::from(2);
        }
        Err(err) => {
            eprintln!("error: {err}");
            return ExitCode::from(2);
        }
    };
    let rows: Vec<(String, shellflow_nodes::stats::Stats)> = variants.iter().flat_map(|v| v.rows.clone()).collect();
    if args.csv {
        print!("{}", shellflow_nodes::stats::csv_table(&rows));
    } else {
        print!("{}", shellflow_nodes::stats::markdown_table(&rows));
        let folders: Vec<_> = variants.iter().filter_map(|v| Some((&v.label, v.folder.as_ref()?))).collect();
        if !folders.is_empty() {
            println!("\nEach variant's outputs (below the graph's folder):\n");
            for (label, folder) in folders {
                println!("- {label}: `{}/`", folder.display());
            }
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn node_table(report: &RunReport) -> String {
    let width = report.nodes.iter().map(|n| n.id.len()).max().unwrap_or(4).max(4);
    let kind_width = report.nodes.iter().map(|n| n.kind.len()).max().unwrap_or(4).max(4);
    let mut out = format!("{:width$}  {:kind_width$}  {:8}  {:>9}\n", "node", "kind", "status", "ms");
    for n in &report.nodes {
        let status = if n.status == Status::Failed && n.from_cache { "failed*" } else { n.status.name() };
        out.push_str(&format!("{:width$}  {:kind_width$}  {:8}  {:>9.1}\n", n.id, n.kind, status, n.ms));
        for path in &n.wrote {
            out.push_str(&format!("{:width$}  wrote {}\n", "", path.display()));
        }
        for path in &n.removed {
            out.push_str(&format!("{:width$}  removed {}\n", "", path.display()));
        }
        for note in &n.notes {
            out.push_str(&format!("{:width$}  note: {note}\n", ""));
        }
    }
    out.push_str(&format!("{}\n", report.summary()));
    if report.nodes.iter().any(|n| n.status == Status::Failed && n.from_cache) {
        out.push_str("(* the error was cached: it is shown again until an input or parameter changes)\n");
    }
    out
}

fn check(registry: &Registry, args: CheckArgs) -> ExitCode {
    match load_graph(registry, &args.graph) {
        Ok(graph) => {
            println!("{}: ok ({} nodes)", args.graph.graph.display(), graph.nodes.len());
            ExitCode::SUCCESS
        }
        Err(code) => code,
    }
}

fn watch(registry: &Registry, args: WatchArgs) -> ExitCode {
    let overrides = match overrides(&args.graph) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let mut graphs = vec![(args.graph.graph.clone(), overrides.clone())];
    graphs.extend(args.beside.iter().map(|g| (g.clone(), Vec::new())));
    let mut watches = Vec::new();
    for (path, overrides) in graphs {
        let engine = engine_for(&path, &args.exec);
        let mut run = run_options(&args.exec, None);
        run.progress = std::io::stderr().is_terminal() && args.beside.is_empty();
        let options = WatchOptions {
            debounce: Duration::from_millis(args.debounce_ms),
            run,
            overrides,
            allow_outside: args.graph.allow_outside,
        };
        match Watch::new(&path, registry, engine, options) {
            Ok(w) => watches.push((path, w)),
            Err(err) => {
                eprintln!("error: {err}");
                return ExitCode::from(2);
            }
        }
    }
    if watches.len() > 1 {
        // The watches load their graphs themselves; loaded here once more only to compare.
        let loaded: Vec<(PathBuf, shellflow_engine::Graph)> = watches
            .iter()
            .enumerate()
            .filter_map(|(i, (p, _))| {
                let set = if i == 0 { overrides.clone() } else { Vec::new() };
                let options =
                    LoadOptions { overrides: set, allow_outside: args.graph.allow_outside, outputs_under: None };
                load_file_with(p, registry, &options).ok().map(|g| (p.clone(), g))
            })
            .collect();
        warn_shared_outputs(&loaded.iter().map(|(p, g)| (p.clone(), g)).collect::<Vec<_>>());
    }
    let labels = graph_labels(&watches.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>());
    let shared = if args.view {
        let shared = viewer::Shared::new(out_dir(&args.graph.graph), labels.clone());
        match viewer::serve(args.port, shared.clone()) {
            Ok(addr) => announce(addr),
            Err(err) => {
                eprintln!("error: {err}");
                return ExitCode::from(2);
            }
        }
        Some(shared)
    } else {
        None
    };
    // One loop per graph; with a single graph, its events print as they always did.
    let several = watches.len() > 1;
    std::thread::scope(|scope| {
        for (source, ((path, watch), label)) in watches.into_iter().zip(labels).enumerate() {
            let shared = shared.clone();
            scope.spawn(move || {
                eprintln!("watching {} (Ctrl-C to stop)", path.display());
                let prefix = if several { format!("{label}: ") } else { String::new() };
                let viewer = shared.as_ref().map(|s| (s.as_ref(), source));
                watch_loop(watch, viewer, &label, &prefix)
            });
        }
    });
    ExitCode::SUCCESS
}

/// Evaluates, then reruns `watch` on every change for ever, printing each event (after `prefix`)
/// and publishing it to the viewer's source when there is one.
fn watch_loop(mut watch: Watch<'_>, viewer: Option<(&viewer::Shared, usize)>, label: &str, prefix: &str) {
    let mut last = serde_json::json!({"nodes": [], "stats": []});
    let mut event = watch.evaluate();
    loop {
        if let Some((shared, source)) = viewer {
            publish_watch_state(shared, source, &watch, &event, label, &mut last);
        }
        print_watch_event(event, prefix, watch.engine().cache());
        event = loop {
            if let Some(event) = watch.next(Duration::from_secs(3600)) {
                break event;
            }
        };
    }
}

/// The graph's RobotExport nodes and the folders they write into, resolved against its folder.
fn export_nodes(graph: &shellflow_engine::Graph) -> impl Iterator<Item = (&str, PathBuf)> {
    graph
        .nodes
        .iter()
        .filter(|n| n.kind.spec().name == "RobotExport")
        .filter_map(|n| Some((n.id.as_str(), graph.base_dir.join(n.params.opt_text("dir")?))))
}

/// The files and folders a graph writes (`save:` paths and RobotExport folders), resolved.
fn written_paths(graph: &shellflow_engine::Graph) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> =
        graph.nodes.iter().filter_map(|n| n.save.as_ref().map(|(_, path)| path.clone())).collect();
    paths.extend(export_nodes(graph).map(|(_, dir)| dir));
    paths.sort();
    paths.dedup();
    paths
}

/// Warns when graphs shown together write the same file or folder: each run overwrites the
/// other's, and what is on disk is whichever ran last.
fn warn_shared_outputs(graphs: &[(PathBuf, &shellflow_engine::Graph)]) {
    for (i, (a, ga)) in graphs.iter().enumerate() {
        let mine = written_paths(ga);
        for (b, gb) in &graphs[i + 1..] {
            for path in written_paths(gb).iter().filter(|p| mine.contains(p)) {
                eprintln!(
                    "warning: {} and {} both write `{}`: what is there is whichever ran last; give the variant its own paths",
                    a.display(),
                    b.display(),
                    path.display()
                );
            }
        }
    }
}

/// A label per graph for the viewer and the tables: the file name without extension, or the
/// path where two graphs share a name.
fn graph_labels(paths: &[PathBuf]) -> Vec<String> {
    let names: Vec<String> = paths.iter().map(|p| model_name(p)).collect();
    names
        .iter()
        .zip(paths)
        .map(
            |(name, path)| {
                if names.iter().filter(|n| *n == name).count() > 1 {
                    path.display().to_string()
                } else {
                    name.clone()
                }
            },
        )
        .collect()
}

/// The graph's output folder, the one the viewer serves: `out/` beside the graph file.
fn out_dir(graph: &Path) -> PathBuf {
    match graph.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join("out"),
        _ => PathBuf::from("out"),
    }
}

fn announce(addr: std::net::SocketAddr) {
    println!("viewer at http://{addr}/");
    let _ = std::io::stdout().flush();
}

/// The graph's RobotExport nodes for the viewer ([`viewer::files::ExportEntry`]): each with its
/// folder relative to `out_dir(graph)`, `/`-separated (`null` for one outside it: the viewer
/// serves only that folder), and its status in `report`.
fn export_entries(graph: &shellflow_engine::Graph, report: &RunReport) -> Vec<serde_json::Value> {
    let out = graph.base_dir.join("out");
    let relative = |dir: &Path| -> Option<String> {
        let parts: Option<Vec<String>> = dir
            .strip_prefix(&out)
            .ok()?
            .components()
            .map(|c| match c {
                std::path::Component::Normal(s) => Some(s.to_string_lossy().to_string()),
                std::path::Component::CurDir => Some(String::new()),
                _ => None,
            })
            .collect();
        Some(parts?.into_iter().filter(|p| !p.is_empty()).collect::<Vec<_>>().join("/"))
    };
    export_nodes(graph)
        .map(|(id, dir)| {
            let status = report.nodes.iter().find(|n| n.id == id).map(|n| n.status.name()).unwrap_or("skipped");
            serde_json::json!({"node": id, "dir": relative(&dir), "status": status})
        })
        .collect()
}

/// The viewer's state for a run: each node's status and error, the stats rows, the export
/// folders and when the run finished (milliseconds since 1970).
fn state_json(
    graph: &shellflow_engine::Graph,
    report: &RunReport,
    rows: &[(String, shellflow_nodes::stats::Stats)],
) -> serde_json::Value {
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    serde_json::json!({
        "exports": export_entries(graph, report),
        "finished_ms": now.as_millis() as u64,
        "graph": report.graph,
        "nodes": report.nodes.iter().map(|n| {
            let output = graph.index_of(&n.id).map(|i| graph.nodes[i].kind.spec().output.name).unwrap_or("");
            serde_json::json!({
                "id": n.id, "kind": n.kind, "status": n.status.name(), "error": n.error,
                "from_cache": n.from_cache, "ms": n.ms,
                "output": output, "viewable": shellflow_nodes::viewdata::is_viewable(output),
            })
        }).collect::<Vec<_>>(),
        "stats": rows.iter().map(|(label, stats)| serde_json::json!({"label": label, "stats": stats})).collect::<Vec<_>>(),
        "table": {
            "columns": shellflow_nodes::stats::COLUMNS,
            "rows": rows.iter().map(|(label, stats)| shellflow_nodes::stats::cells(label, stats)).collect::<Vec<_>>(),
        },
        "load_error": null,
    })
}

/// The run's outputs by node id (nodes without an output left out).
fn node_outputs(
    graph: &shellflow_engine::Graph,
    outputs: Vec<Option<shellflow_engine::Value>>,
) -> Vec<(String, shellflow_engine::Value)> {
    graph.nodes.iter().zip(outputs).filter_map(|(node, value)| Some((node.id.clone(), value?))).collect()
}

fn publish_watch_state(
    shared: &viewer::Shared,
    source: usize,
    watch: &Watch<'_>,
    event: &WatchEvent,
    label: &str,
    last: &mut serde_json::Value,
) {
    match event {
        WatchEvent::Ran(report) => {
            let Some(graph) = watch.graph() else { return };
            // Everything is cached now: this only fetches the values, for the stats and the scenes.
            let finals = final_nodes(graph, &[]);
            let every: Vec<usize> = (0..graph.nodes.len()).collect();
            let options = RunOptions { progress: false, ..RunOptions::default() };
            let (_, outputs) = watch.engine().run_with_outputs(graph, &options, &every);
            *last = state_json(graph, report, &stats_rows(graph, &finals, report, label));
            shared.publish_outputs(source, node_outputs(graph, outputs));
        }
        WatchEvent::LoadFailed(diagnostics) => {
            last["load_error"] = format!("the graph does not load; showing the last good run:\n{diagnostics}").into();
        }
        WatchEvent::Unchanged => return,
        WatchEvent::WatchError(message) => last["load_error"] = format!("watch error: {message}").into(),
    }
    shared.publish(source, last.clone());
}

fn view(registry: &Registry, args: ViewArgs) -> ExitCode {
    let mut graphs = Vec::new();
    let allow_outside = args.graph.allow_outside;
    let beside = args.beside.iter().map(|g| GraphArgs { graph: g.clone(), set: Vec::new(), allow_outside });
    for graph_args in
        std::iter::once(GraphArgs { graph: args.graph.graph.clone(), set: args.graph.set.clone(), allow_outside })
            .chain(beside)
    {
        match load_graph(registry, &graph_args) {
            Ok(graph) => graphs.push((graph_args.graph, graph)),
            Err(code) => return code,
        }
    }
    warn_shared_outputs(&graphs.iter().map(|(p, g)| (p.clone(), g)).collect::<Vec<_>>());
    let labels = graph_labels(&graphs.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>());
    let shared = viewer::Shared::new(out_dir(&args.graph.graph), labels.clone());
    for (source, ((path, graph), label)) in graphs.iter().zip(&labels).enumerate() {
        let engine = engine_for(path, &args.exec);
        let finals = final_nodes(graph, &[]);
        let every: Vec<usize> = (0..graph.nodes.len()).collect();
        let mut options = run_options(&args.exec, None);
        options.progress = std::io::stderr().is_terminal();
        let (report, outputs) = engine.run_with_outputs(graph, &options, &every);
        eprintln!("{}{}", if graphs.len() > 1 { format!("{label}: ") } else { String::new() }, report.summary());
        eprint!("{}", report.errors());
        let rows = stats_rows(graph, &finals, &report, label);
        shared.publish_outputs(source, node_outputs(graph, outputs));
        shared.publish(source, state_json(graph, &report, &rows));
    }
    match viewer::serve(args.port, shared) {
        Ok(addr) => announce(addr),
        Err(err) => {
            eprintln!("error: {err}");
            return ExitCode::from(2);
        }
    }
    eprintln!("serving the viewer (Ctrl-C to stop)");
    loop {
        std::thread::park();
    }
}

fn snapshot(registry: &Registry, args: SnapshotArgs) -> ExitCode {
    use shellflow_nodes::fab::view::{assembly_scene, ViewOptions};
    use shellflow_nodes::fab::PieceStage;
    use shellflow_nodes::mesh::{Family, SdqMesh};
    use shellflow_nodes::partition::{side_scene, Partition};
    use shellflow_nodes::render::{render_sheet, Scene, View};

    let graph = match load_graph(registry, &args.graph) {
        Ok(graph) => graph,
        Err(code) => return code,
    };
    let Some(index) = graph.index_of(&args.node) else {
        eprintln!("error: the graph has no node \"{}\"", args.node);
        return ExitCode::from(2);
    };
    let engine = engine_for(&args.graph.graph, &args.exec);
    let mut options = run_options(&args.exec, Some(vec![args.node.clone()]));
    options.progress = std::io::stderr().is_terminal();
    let (report, outputs) = engine.run_with_outputs(&graph, &options, &[index]);
    eprint!("{}", report.errors());
    let Some(value) = outputs.into_iter().next().flatten() else {
        eprintln!("error: node \"{}\" has no output to render", args.node);
        return ExitCode::from(1);
    };
    fn pieces(stage: &impl PieceStage) -> Scene {
        let opts = ViewOptions { path_stride: 3, ..ViewOptions::default() };
        assembly_scene(stage, &Family::BOTH, &opts)
    }
    let scene = if let Some(mesh) = value.get::<SdqMesh>() {
        let mut scene = Scene::new();
        scene.add_faces(&mesh.positions, &mesh.faces, |_| [0xB8, 0xC4, 0xD0, 255]);
        scene.add_strips(mesh, Family::U, 0.8);
        scene.add_singularities(mesh, 4.0);
        scene
    } else if let Some(p) = value.get::<Partition>() {
        // Both sides side by side: V shifted along +x by the mesh's width and a margin.
        let mut scene = side_scene(p, Family::U);
        let other = side_scene(p, Family::V);
        let (lo, hi) = scene.bbox().unwrap_or_default();
        let shift = glam::DVec3::X * ((hi.x - lo.x) * 1.15).max(1.0);
        scene.triangles.extend(other.triangles.into_iter().map(|mut t| {
            t.p = t.p.map(|q| q + shift);
            t
        }));
        scene.lines.extend(other.lines.into_iter().map(|mut l| {
            l.a += shift;
            l.b += shift;
            l
        }));
        scene.points.extend(other.points.into_iter().map(|mut q| {
            q.p += shift;
            q
        }));
        scene
    } else if let Some(s) = value.get::<shellflow_nodes::fab::FabricatedPieces>() {
        pieces(s)
    } else if let Some(s) = value.get::<shellflow_nodes::fab::SupportedPieces>() {
        pieces(s)
    } else if let Some(s) = value.get::<shellflow_nodes::fab::OrientedPieces>() {
        pieces(s)
    } else if let Some(s) = value.get::<shellflow_nodes::fab::Shells>() {
        pieces(s)
    } else if let Some(s) = value.get::<shellflow_nodes::fab::PathSet>() {
        pieces(s)
    } else {
        eprintln!(
            "error: node \"{}\" outputs {}; snapshot renders a Mesh, a Partition or pieces (Paths … Pieces)",
            args.node,
            value.type_name()
        );
        return ExitCode::from(2);
    };
    let png = match render_sheet(&scene, &View::ALL, 2, args.tile_width, args.tile_height) {
        Ok(png) => png,
        Err(err) => {
            eprintln!("error: cannot render: {err}");
            return ExitCode::from(1);
        }
    };
    if let Err(err) = std::fs::write(&args.out, png) {
        eprintln!("error: cannot write `{}`: {err}", args.out.display());
        return ExitCode::from(1);
    }
    eprintln!("wrote {}", args.out.display());
    ExitCode::SUCCESS
}

fn cache_verify(registry: &Registry, args: CacheVerifyArgs) -> ExitCode {
    let graph = match load_graph(registry, &args.graph) {
        Ok(graph) => graph,
        Err(code) => return code,
    };
    let mut problems = 0;
    let folder = args.cache_dir.clone().unwrap_or_else(|| shellflow_engine::DiskCache::folder_for(&args.graph.graph));
    if folder.is_dir() {
        let disk = match shellflow_engine::DiskCache::open(folder.clone(), u64::MAX) {
            Ok(disk) => disk,
            Err(err) => {
                eprintln!("error: cannot open the cache folder `{}`: {err}", folder.display());
                return ExitCode::from(2);
            }
        };
        let found = disk.verify();
        println!(
            "{}: {} entries ({:.1} MiB) read and hashed, {} saved files read back",
            folder.display(),
            found.entries,
            found.bytes as f64 / (1 << 20) as f64,
            found.files
        );
        for (path, why) in &found.removed {
            println!("  deleted the entry `{}`: it {why}", path.display());
        }
        for (path, why) in &found.records_removed {
            println!("  forgot the writes record `{}`: {why}", path.display());
        }
        problems += found.removed.len() + found.records_removed.len();
    } else {
        println!("{}: no disk cache there", folder.display());
    }
    let folders: std::collections::BTreeSet<PathBuf> =
        graph.nodes.iter().flat_map(|node| graph.artifact_folders(node)).collect();
    for folder in folders {
        match shellflow_engine::artifacts::verify(&folder) {
            Ok((checked, disowned)) => {
                println!("{}: {checked} files read back", folder.display());
                for file in &disowned {
                    println!(
                        "  `{}` has its recorded size and time but not its recorded content (BLAKE3 {}): the next run rewrites it",
                        file.path.display(),
                        file.recorded
                    );
                }
                problems += disowned.len();
            }
            Err(err) => {
                eprintln!("error: {err}");
                problems += 1;
            }
        }
    }
    if problems == 0 {
        println!("everything verified");
        ExitCode::SUCCESS
    } else {
        println!("{problems} problem{} found and put right", if problems == 1 { "" } else { "s" });
        ExitCode::from(1)
    }
}

fn print_watch_event(event: WatchEvent, prefix: &str, cache: &Cache) {
    let now = time_of_day();
    match event {
        WatchEvent::Ran(report) => {
            let mib = |bytes: usize| bytes as f64 / (1 << 20) as f64;
            println!(
                "[{now}] {prefix}{} · memory cache {:.1} of {:.0} MiB",
                report.summary(),
                mib(cache.memory_bytes()),
                mib(cache.memory_limit())
            );
            eprint!("{}{}{}", report.notes(), cache_notes(&report), report.errors());
        }
        WatchEvent::LoadFailed(diagnostics) => {
            eprintln!("[{now}] {prefix}the graph does not load; keeping the last good graph:");
            eprintln!("{diagnostics}");
        }
        WatchEvent::Unchanged => println!("[{now}] {prefix}saved, but nothing changed: nothing reran"),
        WatchEvent::WatchError(message) => eprintln!("[{now}] {prefix}watch error: {message}"),
    }
}

fn time_of_day() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    format!("{:02}:{:02}:{:02}", (secs / 3600) % 24, (secs / 60) % 60, secs % 60)
}

fn nodes(registry: &Registry, args: NodesArgs) -> ExitCode {
    if args.json {
        let kinds: Vec<serde_json::Value> = registry
            .kinds()
            .map(|kind| {
                let spec = kind.spec();
                serde_json::json!({
                    "kind": spec.name,
                    "version": spec.version,
                    "doc": spec.doc,
                    "output": spec.output.name,
                    "inputs": spec.inputs.iter().map(|p| serde_json::json!({"name": p.name, "type": p.ty, "doc": p.doc})).collect::<Vec<_>>(),
                    "params": spec.params.iter().map(|p| serde_json::json!({
                        "name": p.name, "type": p.ty.describe(), "default": default_text(&p.default), "doc": p.doc
                    })).collect::<Vec<_>>(),
                    "checks": spec.checks.iter().map(|c| c.doc).collect::<Vec<_>>(),
                    "limits": spec.limits,
                })
            })
            .collect();
        std::println!(
            "{}",
            shellflow_engine::escape_controls_json(&serde_json::to_string_pretty(&kinds).expect("json"))
        );
        return ExitCode::SUCCESS;
    }
    for kind in registry.kinds() {
        let spec = kind.spec();
        let inputs: Vec<String> = spec.inputs.iter().map(|p| format!("{}: {}", p.name, p.ty)).collect();
        println!("{}({}) -> {}   [v{}]", spec.name, inputs.join(", "), spec.output.name, spec.version);
        println!("    {}", spec.doc);
        for p in &spec.params {
            println!("    {:18} {:28} = {:10}  {}", p.name, p.ty.describe(), default_text(&p.default), p.doc);
        }
        println!("    {:18} {:28} = {:10}  write the output to this file", "save", "a path to write", "None");
        for check in &spec.checks {
            println!("    checked together: {}", check.doc);
        }
        for limit in &spec.limits {
            println!("    limit when it runs: {limit}");
        }
        println!();
    }
    ExitCode::SUCCESS
}

fn default_text(default: &shellflow_engine::Default) -> String {
    match default {
        shellflow_engine::Default::Required => "required".into(),
        shellflow_engine::Default::Optional => "None".into(),
        shellflow_engine::Default::Value(v) => v.to_string(),
    }
}
