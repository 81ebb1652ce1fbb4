//! Graphs far larger than anyone writes by hand: loading (cycle detection, identities,
//! topological order) and scheduling take no stack in proportion to the graph's depth, so a
//! linear chain of a hundred thousand nodes checks and runs like a short one.
//!
//! The million-node chain is opt-in (a few minutes and about a GB of memory):
//! `cargo test -p shellflow-engine --test large_graphs -- --ignored`.

mod common;

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use common::*;
use shellflow_engine::{
    load_str, Cache, Code, Data, Engine, KindSpec, NodeError, NodeKind, ParamSpec, ParamType, Registry, RunContext,
    RunOptions, Status, Value,
};

/// `n0` is a Source; every later node adds one to the one before it.
fn chain(len: usize) -> String {
    let mut nodes = String::with_capacity(len * 40);
    nodes.push_str("        \"n0\": Source(value: 0.0),\n");
    for i in 1..len {
        nodes.push_str(&format!("        \"n{i}\": AddOne(x: \"n{}\"),\n", i - 1));
    }
    graph_text(&nodes)
}

fn check_and_run_a_chain(len: usize) {
    let counter = Counter::default();
    let registry = registry(&counter);
    let text = chain(len);
    let graph = load_str(Path::new("chain.ron"), &text, &registry, &[]).unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(graph.nodes.len(), len);
    let position: Vec<usize> = {
        let mut at = vec![0; len];
        for (k, &i) in graph.order.iter().enumerate() {
            at[i] = k;
        }
        at
    };
    assert!((1..len).all(|i| position[i - 1] < position[i]), "every node comes after its input");

    let engine = Engine::new(Cache::in_memory(1 << 30));
    let options = RunOptions { threads: 2, ..RunOptions::default() };
    let last = len - 1;
    let (report, outputs) = engine.run_with_outputs(&graph, &options, &[last]);
    assert!(!report.failed(), "{}", report.errors());
    assert_eq!(report.with_status(Status::Ran).len(), len);
    let value = outputs[0].as_ref().expect("the last node has a value");
    assert_eq!(value.get::<Num>().unwrap().0, last as f64);
    assert_eq!(counter.total(), len, "every node ran exactly once");
}

#[test]
fn a_chain_of_a_hundred_thousand_nodes_checks_and_runs() {
    check_and_run_a_chain(100_000);
}

#[test]
#[ignore = "a million nodes, minutes: run with -- --ignored"]
fn a_chain_of_a_million_nodes_checks_and_runs() {
    check_and_run_a_chain(1_000_000);
}

#[test]
fn a_cycle_at_the_end_of_a_long_chain_is_named() {
    let counter = Counter::default();
    let registry = registry(&counter);
    let len = 100_000;
    let text = chain(len).replace("\"n0\": Source(value: 0.0)", &format!("\"n0\": AddOne(x: \"n{}\")", len - 1));
    let problems = load_str(Path::new("chain.ron"), &text, &registry, &[]).expect_err("a cycle");
    let cycles: Vec<_> = problems.with_code(Code::Cycle).collect();
    assert_eq!(cycles.len(), 1, "{problems}");
    let message = &cycles[0].message;
    assert!(message.starts_with("the graph has a cycle: \"n0\" → \"n1\" → \"n2\""), "{}", &message[..200]);
    assert!(message.ends_with(&format!("\"n{}\" → \"n0\"", len - 1)), "{}", &message[message.len() - 200..]);
}

/// A number whose stored copy cannot be read back (as after a change of its layout): every
/// cached value of this type has to be recomputed when a running node needs it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
struct Unreadable(f64);

impl<'de> serde::Deserialize<'de> for Unreadable {
    fn deserialize<D: serde::Deserializer<'de>>(_: D) -> Result<Self, D::Error> {
        Err(serde::de::Error::custom("this layout cannot be read back"))
    }
}

impl Data for Unreadable {
    const TYPE: &'static str = "Unreadable";
}

/// `Start(add)` and `Step(x, add)` over [`Unreadable`], counting their runs in `runs`.
fn unreadable_registry(runs: &Arc<AtomicUsize>) -> Registry {
    struct Step {
        spec: KindSpec,
        runs: Arc<AtomicUsize>,
    }
    impl NodeKind for Step {
        fn spec(&self) -> &KindSpec {
            &self.spec
        }
        fn run(&self, ctx: &RunContext<'_>) -> Result<Value, NodeError> {
            self.runs.fetch_add(1, Ordering::Relaxed);
            let before = match ctx.inputs.first() {
                Some(_) => ctx.input::<Unreadable>(0)?.0,
                None => 0.0,
            };
            Value::new(Unreadable(before + ctx.params.f64("add"))).map_err(NodeError::new)
        }
    }
    let mut registry = Registry::new();
    let add = || ParamSpec::float("add", ParamType::FLOAT, 1.0, "");
    let start = KindSpec::new::<Unreadable>("Start", 1, "").param(add());
    let step = KindSpec::new::<Unreadable>("Step", 1, "").input("x", "Unreadable", "").param(add());
    registry.register(Step { spec: start, runs: runs.clone() });
    registry.register(Step { spec: step, runs: runs.clone() });
    registry
}

/// When a node runs and its cached inputs cannot be loaded, each is recomputed from its own
/// inputs, up a long chain, without one level of recursion per node.
#[test]
fn a_long_chain_of_unreadable_cached_values_is_recomputed_without_deep_recursion() {
    let runs = Arc::new(AtomicUsize::new(0));
    let registry = unreadable_registry(&runs);
    let len = 20_000;
    let chain = |last_add: f64| {
        let mut nodes = String::from("        \"n0\": Start(),\n");
        for i in 1..len - 1 {
            nodes.push_str(&format!("        \"n{i}\": Step(x: \"n{}\"),\n", i - 1));
        }
        nodes.push_str(&format!("        \"n{}\": Step(x: \"n{}\", add: {last_add:?}),\n", len - 1, len - 2));
        graph_text(&nodes)
    };
    let ws = Workspace::new();
    ws.write("graph.ron", &chain(1.0));
    let options = RunOptions { threads: 2, ..RunOptions::default() };
    assert!(!ws.disk_engine().run(&ws.load(&registry), &options).failed());

    // A new process: everything is cached on disk, the last node's parameter changed.
    runs.store(0, Ordering::Relaxed);
    ws.write("graph.ron", &chain(2.0));
    let graph = ws.load(&registry);
    let (report, outputs) = ws.disk_engine().run_with_outputs(&graph, &options, &[len - 1]);
    assert!(!report.failed(), "{}", report.errors());
    assert_eq!(report.with_status(Status::Ran), [format!("n{}", len - 1)]);
    // n0 is 1, every step adds 1 and the edited last one 2.
    assert_eq!(outputs[0].as_ref().unwrap().get::<Unreadable>().unwrap().0, (len + 1) as f64);
    assert_eq!(runs.load(Ordering::Relaxed), len, "the unreadable chain above the edited node was recomputed");
}
