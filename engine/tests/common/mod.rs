//! Counting test kinds: every kind records how often each node ran, so tests can state exactly
//! what a run executed.

#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use shellflow_engine::{
    Cache, Data, DiskCache, Engine, Graph, KindSpec, NodeError, NodeKind, ParamSpec, ParamType, PathRole, Registry,
    RunContext, RunOptions, RunReport, Status, Value,
};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Num(pub f64);
impl Data for Num {
    const TYPE: &'static str = "Num";
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Label(pub String);
impl Data for Label {
    const TYPE: &'static str = "Label";
}

/// Run counts per node id, and the start/end time of every run.
#[derive(Clone, Default)]
pub struct Counter {
    runs: Arc<Mutex<HashMap<String, usize>>>,
    spans: Arc<Mutex<HashMap<String, (Instant, Instant)>>>,
}

impl Counter {
    pub fn count(&self, id: &str) -> usize {
        self.runs.lock().unwrap().get(id).copied().unwrap_or(0)
    }
    pub fn total(&self) -> usize {
        self.runs.lock().unwrap().values().sum()
    }
    pub fn reset(&self) {
        self.runs.lock().unwrap().clear();
    }
    pub fn span(&self, id: &str) -> (Instant, Instant) {
        self.spans.lock().unwrap()[id]
    }
    fn record(&self, id: &str, start: Instant) {
        *self.runs.lock().unwrap().entry(id.to_string()).or_default() += 1;
        self.spans.lock().unwrap().insert(id.to_string(), (start, Instant::now()));
    }
}

type Body = fn(&RunContext<'_>) -> Result<Value, NodeError>;

struct Counting {
    spec: KindSpec,
    body: Body,
    counter: Counter,
}

impl NodeKind for Counting {
    fn spec(&self) -> &KindSpec {
        &self.spec
    }
    fn run(&self, ctx: &RunContext<'_>) -> Result<Value, NodeError> {
        let start = Instant::now();
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (self.body)(ctx)));
        self.counter.record(ctx.node_id, start);
        match result {
            Ok(r) => r,
            Err(payload) => std::panic::resume_unwind(payload),
        }
    }
    fn save(&self, value: &Value, _path: &Path) -> Result<Vec<u8>, NodeError> {
        match (value.get::<Num>(), value.get::<Label>()) {
            (Some(n), _) => Ok(format!("{}\n", n.0).into_bytes()),
            (_, Some(l)) => Ok(format!("{}\n", l.0).into_bytes()),
            _ => Err(NodeError::new("unknown value")),
        }
    }
}

fn num(x: f64) -> Result<Value, NodeError> {
    Value::new(Num(x)).map_err(NodeError::new)
}

fn input(ctx: &RunContext<'_>, i: usize) -> Result<f64, NodeError> {
    Ok(ctx.input::<Num>(i)?.0)
}

/// A registry of counting kinds sharing `counter`:
/// `Source(value)`, `AddOne(x)`, `Sum(a, b)`, `Round(x)`, `Slow(x, ms)`, `Fail(x)`, `Panic(x)`,
/// `Read(path)`, `Name(text)` (a Label), `Length(label)`.
pub fn registry(counter: &Counter) -> Registry {
    let mut r = Registry::new();
    let mut add = |spec: KindSpec, body: Body| {
        r.register(Counting { spec, body, counter: counter.clone() });
    };
    add(
        KindSpec::new::<Num>("Source", 1, "a number").param(ParamSpec::float("value", ParamType::FLOAT, 0.0, "")),
        |ctx| num(ctx.params.f64("value")),
    );
    add(KindSpec::new::<Num>("AddOne", 1, "x + 1").input("x", "Num", ""), |ctx| num(input(ctx, 0)? + 1.0));
    add(KindSpec::new::<Num>("Sum", 1, "a + b").input("a", "Num", "").input("b", "Num", ""), |ctx| {
        num(input(ctx, 0)? + input(ctx, 1)?)
    });
    add(KindSpec::new::<Num>("Round", 1, "round(x)").input("x", "Num", ""), |ctx| num(input(ctx, 0)?.round()));
    add(
        KindSpec::new::<Num>("Slow", 1, "x after a pause").input("x", "Num", "").param(ParamSpec::int(
            "ms",
            ParamType::NATURAL,
            200,
            "",
        )),
        |ctx| {
            std::thread::sleep(Duration::from_millis(ctx.params.i64("ms") as u64));
            num(input(ctx, 0)?)
        },
    );
    add(KindSpec::new::<Num>("Fail", 1, "fails").input("x", "Num", ""), |ctx| {
        input(ctx, 0)?;
        Err(NodeError::new("the input was not acceptable"))
    });
    add(KindSpec::new::<Num>("Panic", 1, "panics").input("x", "Num", ""), |ctx| {
        input(ctx, 0)?;
        panic!("index out of bounds in a test node")
    });
    add(
        KindSpec::new::<Num>("Read", 1, "a number from a file").param(ParamSpec::required(
            "path",
            ParamType::Path(PathRole::Read),
            "",
        )),
        |ctx| {
            let text = String::from_utf8_lossy(&ctx.file("path")?.bytes).trim().to_string();
            num(text.parse().map_err(|_| NodeError::new(format!("not a number: {text:?}")))?)
        },
    );
    add(KindSpec::new::<Label>("Name", 1, "a label").param(ParamSpec::text("text", "", "")), |ctx| {
        Value::new(Label(ctx.params.text("text").to_string())).map_err(NodeError::new)
    });
    add(KindSpec::new::<Num>("Length", 1, "label length").input("label", "Label", ""), |ctx| {
        num(ctx.input::<Label>(0)?.0.len() as f64)
    });
    r
}

/// A temporary folder holding a graph file.
pub struct Workspace {
    pub dir: tempfile::TempDir,
}

impl Workspace {
    pub fn new() -> Workspace {
        Workspace { dir: tempfile::tempdir().unwrap() }
    }
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
    pub fn graph_path(&self) -> PathBuf {
        self.path("graph.ron")
    }
    pub fn write(&self, name: &str, text: &str) {
        std::fs::write(self.path(name), text).unwrap();
    }
    /// Writes `graph.ron` holding `nodes` (the inside of the `nodes: { … }` map).
    pub fn write_graph(&self, nodes: &str) {
        self.write("graph.ron", &graph_text(nodes));
    }
    pub fn load(&self, registry: &Registry) -> Graph {
        shellflow_engine::load_file(&self.graph_path(), registry, &[]).unwrap_or_else(|d| panic!("{d}"))
    }
    pub fn disk_engine(&self) -> Engine {
        self.disk_engine_bounded(1 << 30)
    }
    /// An engine whose disk cache (the graph's folder) is bounded to `bytes`.
    pub fn disk_engine_bounded(&self, bytes: u64) -> Engine {
        let disk = DiskCache::open(DiskCache::folder_for(&self.graph_path()), bytes).unwrap();
        Engine::new(Cache::with_disk(1 << 30, disk))
    }
}

pub fn graph_text(nodes: &str) -> String {
    format!("Graph(\n    version: 1,\n    nodes: {{\n{nodes}\n    }},\n)\n")
}

pub fn memory_engine() -> Engine {
    Engine::new(Cache::in_memory(1 << 30))
}

pub fn run(engine: &Engine, graph: &Graph) -> RunReport {
    engine.run(graph, &RunOptions { threads: 4, ..RunOptions::default() })
}

pub fn ids_with(report: &RunReport, status: Status) -> Vec<&str> {
    let mut ids = report.with_status(status);
    ids.sort();
    ids
}
