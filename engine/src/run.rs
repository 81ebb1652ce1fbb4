//! Evaluating a checked graph: each node is looked up by identity, run only when no cached
//! result exists, and its saves written; independent nodes run in parallel.
//!
//! The main thread keeps the bookkeeping (which inputs are done, what is blocked) and hands
//! ready nodes to a pool of worker threads over crossbeam channels. Because nodes are pure
//! functions of their context, results do not depend on the number of threads or the order in
//! which workers pick nodes. A node that fails or panics fails alone: its dependants are
//! `blocked`, everything else still runs, and its error is cached like a value so the next run
//! shows it again. Values of cached nodes are loaded lazily, only when a node that runs needs
//! them or a save must be rewritten.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crossbeam::channel;

use crate::atomic::write_atomically;
use crate::cache::{Cache, Head, WriteRecord};
use crate::graph::Graph;
use crate::identity::{definition_id, execution_key, read_files};
use crate::kind::{Artifact, InputFile, NodeError, ParamType, ParamValue, PathRole, RunContext};
use crate::report::{NodeReport, RunReport, Status};
use crate::value::{Hash, Value};

#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Worker threads (at least 1).
    pub threads: usize,
    /// Show a progress bar on stderr when it is a terminal.
    pub progress: bool,
    /// Evaluate only these nodes and what they need (all nodes when `None`).
    pub targets: Option<Vec<String>>,
}

impl Default for RunOptions {
    fn default() -> RunOptions {
        RunOptions {
            threads: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            progress: false,
            targets: None,
        }
    }
}

/// A cache plus the ability to evaluate graphs against it. One per `run`; one for the whole
/// life of `watch`, so its memory cache carries over between saves.
pub struct Engine {
    cache: Cache,
}

#[derive(Default)]
struct Slot {
    definition: Option<Hash>,
    key: Option<Hash>,
    output: Option<Hash>,
    files: Option<Arc<BTreeMap<&'static str, InputFile>>>,
    value: Option<Value>,
}

struct Shared<'a> {
    graph: &'a Graph,
    cache: &'a Cache,
    slots: Vec<Mutex<Slot>>,
}

enum Outcome {
    Done { status: Status, wrote: Vec<PathBuf> },
    Failed { error: NodeError, from_cache: bool },
}

impl Engine {
    pub fn new(cache: Cache) -> Engine {
        Engine { cache }
    }

    pub fn cache(&self) -> &Cache {
        &self.cache
    }

    /// Evaluates `graph`. Never panics because of a node; every problem is in the report.
    pub fn run(&self, graph: &Graph, options: &RunOptions) -> RunReport {
        self.run_with_outputs(graph, options, &[]).0
    }

    /// Evaluates `graph` and returns the values of the nodes at `wanted` (indices into
    /// `graph.nodes`; `None` for those that failed, were blocked or skipped).
    pub fn run_with_outputs(
        &self,
        graph: &Graph,
        options: &RunOptions,
        wanted: &[usize],
    ) -> (RunReport, Vec<Option<Value>>) {
        crate::panic_capture::install();
        let started = Instant::now();
        let n = graph.nodes.len();
        let included: Vec<bool> = match &options.targets {
            None => vec![true; n],
            Some(targets) => {
                let mut keep = vec![false; n];
                for target in targets {
                    if let Some(i) = graph.index_of(target) {
                        for (k, up) in keep.iter_mut().zip(graph.upstream_of(i)) {
                            *k |= up;
                        }
                    }
                }
                keep
            }
        };
        let shared = Shared { graph, cache: &self.cache, slots: (0..n).map(|_| Mutex::new(Slot::default())).collect() };
        let mut status: Vec<Option<Status>> = vec![None; n];
        let mut reports: Vec<Option<NodeReport>> = vec![None; n];
        let mut waiting: Vec<usize> = graph.nodes.iter().map(|node| distinct(&node.inputs)).collect();
        let threads = options.threads.max(1);
        let progress = make_progress(options.progress, included.iter().filter(|k| **k).count());

        let (job_tx, job_rx) = channel::unbounded::<usize>();
        let (done_tx, done_rx) = channel::unbounded::<(usize, Outcome, f64)>();
        crossbeam::scope(|scope| {
            for worker in 0..threads {
                let job_rx = job_rx.clone();
                let done_tx = done_tx.clone();
                let shared = &shared;
                scope
                    .builder()
                    .name(format!("{}{worker}", crate::panic_capture::WORKER_PREFIX))
                    .spawn(move |_| {
                        for i in job_rx {
                            let clock = Instant::now();
                            let outcome = resolve(shared, i);
                            let ms = clock.elapsed().as_secs_f64() * 1e3;
                            if done_tx.send((i, outcome, ms)).is_err() {
                                break;
                            }
                        }
                    })
                    .expect("spawn a worker thread");
            }
            drop(done_tx);
            let mut in_flight = 0;
            for &i in &graph.order {
                if included[i] && waiting[i] == 0 {
                    job_tx.send(i).expect("workers are alive");
                    in_flight += 1;
                }
            }
            while in_flight > 0 {
                let (i, outcome, ms) = done_rx.recv().expect("workers report every job");
                in_flight -= 1;
                if let Some(bar) = &progress {
                    bar.inc(1);
                    bar.set_message(graph.nodes[i].id.clone());
                }
                let node = &graph.nodes[i];
                let output = shared.slots[i].lock().unwrap().output.map(|h| h.short());
                let (st, error, from_cache, wrote) = match outcome {
                    Outcome::Done { status, wrote } => (status, None, false, wrote),
                    Outcome::Failed { error, from_cache } => {
                        (Status::Failed, Some(error.message), from_cache, Vec::new())
                    }
                };
                status[i] = Some(st);
                reports[i] = Some(NodeReport {
                    id: node.id.clone(),
                    kind: node.kind.spec().name.to_string(),
                    status: st,
                    ms,
                    error,
                    from_cache,
                    wrote,
                    output,
                });
                if st == Status::Failed {
                    block_downstream(graph, i, &mut status);
                    continue;
                }
                for &d in &graph.dependants[i] {
                    if !included[d] || status[d].is_some() {
                        continue;
                    }
                    waiting[d] -= 1;
                    if waiting[d] == 0 {
                        job_tx.send(d).expect("workers are alive");
                        in_flight += 1;
                    }
                }
            }
            drop(job_tx);
        })
        .expect("worker threads do not panic: node panics are caught");
        if let Some(bar) = progress {
            bar.finish_and_clear();
        }
        let outputs: Vec<Option<Value>> = wanted
            .iter()
            .map(|&i| match status.get(i).copied().flatten() {
                Some(Status::Ran) | Some(Status::Cached) => value_of(&shared, i).ok(),
                _ => None,
            })
            .collect();
        self.cache.evict();

        let nodes = (0..n)
            .map(|i| {
                reports[i].take().unwrap_or_else(|| {
                    let node = &graph.nodes[i];
                    NodeReport {
                        id: node.id.clone(),
                        kind: node.kind.spec().name.to_string(),
                        status: if included[i] { Status::Blocked } else { Status::Skipped },
                        ms: 0.0,
                        error: None,
                        from_cache: false,
                        wrote: Vec::new(),
                        output: None,
                    }
                })
            })
            .collect();
        let report = RunReport {
            graph: graph.path.display().to_string(),
            nodes,
            total_ms: started.elapsed().as_secs_f64() * 1e3,
            threads,
        };
        (report, outputs)
    }
}

fn distinct(inputs: &[usize]) -> usize {
    let mut seen: Vec<usize> = inputs.to_vec();
    seen.sort_unstable();
    seen.dedup();
    seen.len()
}

fn block_downstream(graph: &Graph, failed: usize, status: &mut [Option<Status>]) {
    let mut stack = graph.dependants[failed].clone();
    while let Some(d) = stack.pop() {
        if status[d].is_none() {
            status[d] = Some(Status::Blocked);
            stack.extend(&graph.dependants[d]);
        }
    }
}

fn make_progress(wanted: bool, total: usize) -> Option<indicatif::ProgressBar> {
    if !wanted || !std::io::stderr().is_terminal() || total < 2 {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{bar:30}] {pos}/{len} nodes · {msg} · {elapsed}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    Some(bar)
}

/// Decides a node's result: cached by definition, cached by execution key, or run.
fn resolve(shared: &Shared<'_>, i: usize) -> Outcome {
    let graph = shared.graph;
    let node = &graph.nodes[i];
    let spec = node.kind.spec();
    let files = match read_files(graph, node) {
        Ok(files) => Arc::new(files),
        Err(error) => return Outcome::Failed { error, from_cache: false },
    };
    let (input_definitions, input_outputs): (Vec<Hash>, Vec<Hash>) = node
        .inputs
        .iter()
        .map(|&j| {
            let slot = shared.slots[j].lock().unwrap();
            (slot.definition.expect("inputs resolve first"), slot.output.expect("inputs succeeded"))
        })
        .unzip();
    let definition = definition_id(node, &files, &input_definitions);
    {
        let mut slot = shared.slots[i].lock().unwrap();
        slot.definition = Some(definition);
        slot.files = Some(files.clone());
    }

    let mut key = None;
    let mut head = None;
    if let Some(known) = shared.cache.key_for_definition(definition) {
        if let Some(found) = shared.cache.head(known, spec.output.name) {
            key = Some(known);
            head = Some(found);
        }
    }
    let key = match key {
        Some(key) => key,
        None => {
            let key = execution_key(node, &files, &input_outputs);
            head = shared.cache.head(key, spec.output.name);
            shared.cache.record_definition(definition, key);
            key
        }
    };
    shared.slots[i].lock().unwrap().key = Some(key);

    let status = match head {
        Some(Head::Ok { output, .. }) => {
            shared.slots[i].lock().unwrap().output = Some(output);
            Status::Cached
        }
        Some(Head::Err(error)) => return Outcome::Failed { error, from_cache: true },
        None => {
            let result = compute(shared, i);
            let result = shared.cache.store(key, result);
            match result {
                Ok(value) => {
                    let mut slot = shared.slots[i].lock().unwrap();
                    slot.output = Some(value.hash());
                    slot.value = Some(value);
                    Status::Ran
                }
                Err(error) => return Outcome::Failed { error, from_cache: false },
            }
        }
    };
    match write_outputs(shared, i, key) {
        Ok(wrote) => Outcome::Done { status, wrote },
        Err(error) => Outcome::Failed { error, from_cache: false },
    }
}

/// The node's value: in its slot, in the cache, or recomputed when the cached copy turns out
/// to be unreadable. Recomputing a node may need its inputs recomputed too, and so on up the
/// graph; that walk keeps its own stack, so a long chain costs no call depth.
fn value_of(shared: &Shared<'_>, i: usize) -> Result<Value, NodeError> {
    // (node, whether the values of its inputs are in their slots by now)
    let mut pending = vec![(i, false)];
    while let Some((j, inputs_ready)) = pending.pop() {
        let key = {
            let slot = shared.slots[j].lock().unwrap();
            if slot.value.is_some() {
                continue;
            }
            slot.key.expect("a node is resolved before its value is asked for")
        };
        let value = if inputs_ready {
            shared.cache.store(key, compute(shared, j))?
        } else if let Some(value) = shared.cache.load(key, shared.graph.nodes[j].kind.spec().output) {
            value
        } else {
            pending.push((j, true));
            pending.extend(shared.graph.nodes[j].inputs.iter().map(|&input| (input, false)));
            continue;
        };
        let mut slot = shared.slots[j].lock().unwrap();
        slot.output = Some(value.hash());
        slot.value = Some(value);
    }
    Ok(shared.slots[i].lock().unwrap().value.clone().expect("the walk above gave it a value"))
}

/// Runs the node's kind on its inputs, turning a panic into an error.
fn compute(shared: &Shared<'_>, i: usize) -> Result<Value, NodeError> {
    let graph = shared.graph;
    let node = &graph.nodes[i];
    let inputs: Vec<Value> = node.inputs.iter().map(|&j| value_of(shared, j)).collect::<Result<_, _>>()?;
    let files = shared.slots[i].lock().unwrap().files.clone().unwrap_or_default();
    let ctx = RunContext {
        node_id: &node.id,
        params: &node.params,
        inputs: &inputs,
        files: &files,
        base_dir: &graph.base_dir,
    };
    let result = catch_unwind(AssertUnwindSafe(|| node.kind.run(&ctx)));
    let value = match result {
        Ok(result) => result?,
        Err(payload) => return Err(NodeError::new(crate::panic_capture::describe(payload))),
    };
    let expected = node.kind.spec().output.name;
    if value.type_name() != expected {
        return Err(NodeError::new(format!(
            "{} produced a {} but declares a {} output (a bug in the kind)",
            node.kind.spec().name,
            value.type_name(),
            expected
        )));
    }
    Ok(value)
}

/// Writes the node's `save` file and artifacts when they are missing or differ; returns the
/// files actually written.
fn write_outputs(shared: &Shared<'_>, i: usize, key: Hash) -> Result<Vec<PathBuf>, NodeError> {
    let graph = shared.graph;
    let node = &graph.nodes[i];
    let writes_artifacts =
        node.kind.spec().params.iter().any(|p| {
            p.ty == ParamType::Path(PathRole::Write) && !matches!(node.params.get(p.name), ParamValue::Absent)
        });
    if node.save.is_none() && !writes_artifacts {
        return Ok(Vec::new());
    }
    let save_path = node.save.as_ref().map(|(_, resolved)| resolved.clone());
    if let Some(record) = shared.cache.writes(key) {
        let covers_save = save_path.as_ref().is_none_or(|p| record.iter().any(|(r, _)| r == p));
        let intact = record
            .iter()
            .all(|(path, hash)| std::fs::read(path).map(|bytes| Hash::of_bytes(&bytes) == *hash).unwrap_or(false));
        if covers_save && intact && !record.is_empty() {
            return Ok(Vec::new());
        }
    }
    let value = value_of(shared, i)?;
    let mut files: Vec<Artifact> = Vec::new();
    if let Some(path) = &save_path {
        let bytes = node.kind.save(&value, path)?;
        files.push(Artifact { path: path.clone(), bytes });
    }
    if writes_artifacts {
        for artifact in node.kind.artifacts(&value, &node.params)? {
            files.push(Artifact { path: graph.base_dir.join(&artifact.path), bytes: artifact.bytes });
        }
    }
    let mut wrote = Vec::new();
    let mut record: WriteRecord = Vec::new();
    for file in files {
        let hash = Hash::of_bytes(&file.bytes);
        let unchanged = std::fs::read(&file.path).map(|old| Hash::of_bytes(&old) == hash).unwrap_or(false);
        if !unchanged {
            write_atomically(&file.path, &file.bytes)
                .map_err(|err| NodeError::new(format!("cannot write `{}`: {err}", file.path.display())))?;
            wrote.push(file.path.clone());
        }
        record.push((file.path, hash));
    }
    shared.cache.record_writes(key, record);
    Ok(wrote)
}
