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
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crossbeam::channel;

use crate::artifacts::{
    self, relative_inside, still_as_written, ArtifactError, FolderChange, FolderRecord, NewFile, WrittenFile,
};
use crate::atomic::write_atomically;
use crate::cache::{Cache, Head, Lookup, Summary, WriteRecord};
use crate::graph::{Graph, Node};
use crate::identity::{definition_id, execution_key, read_files};
use crate::kind::{Artifact, InputFile, NodeError, RunContext};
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
    /// Drop each node's value, from the run and from the memory cache, once every node of the
    /// run that reads it has finished (and it is not one the caller asked for). For a process
    /// that ends with the run (`shellflow run`): nothing after it could use the memory cache,
    /// so peak memory is what the nodes running at a time need, not every value of the chain.
    /// Off for `watch`, whose memory cache serves the next rerun.
    pub release_values: bool,
}

impl Default for RunOptions {
    fn default() -> RunOptions {
        RunOptions {
            threads: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            progress: false,
            targets: None,
            release_values: false,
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
    summary: Option<Summary>,
    /// The cache had held this result, but it had been evicted: the node ran again.
    recomputed_after_eviction: bool,
    /// Things to tell the user that the run learned on the way (added to the node's report).
    notes: Vec<String>,
}

struct Shared<'a> {
    graph: &'a Graph,
    cache: &'a Cache,
    slots: Vec<Mutex<Slot>>,
    /// The keys a node of this run is computing now: another node with the same key waits for
    /// the result instead of computing it again (or taking the missing entry for an eviction).
    computing: Mutex<std::collections::HashSet<Hash>>,
    /// Signalled whenever a key leaves `computing`.
    computed: std::sync::Condvar,
}

/// A key claimed in [`Shared::computing`]; dropping it (the result stored, or not) releases it.
struct Computing<'s, 'a> {
    shared: &'s Shared<'a>,
    key: Hash,
}

impl Drop for Computing<'_, '_> {
    fn drop(&mut self) {
        self.shared.computing.lock().unwrap().remove(&self.key);
        self.shared.computed.notify_all();
    }
}

impl<'a> Shared<'a> {
    /// Waits while another node computes `key`; then, if the cache still has no result under
    /// it, claims it for this node (`Err`), else gives the result's head (`Ok`).
    fn head_or_claim<'s>(&'s self, key: Hash, output: &str) -> Result<Head, Computing<'s, 'a>> {
        let mut computing = self.computing.lock().unwrap();
        while computing.contains(&key) {
            computing = self.computed.wait(computing).unwrap();
        }
        match self.cache.head(key, output) {
            Some(head) => Ok(head),
            None => {
                computing.insert(key);
                Err(Computing { shared: self, key })
            }
        }
    }
}

enum Outcome {
    Done { status: Status, written: Written },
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
        // No other process sweeps or evicts the disk cache while this run uses it.
        let in_use = self.cache.hold_for_run();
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
        let shared = Shared {
            graph,
            cache: &self.cache,
            slots: (0..n).map(|_| Mutex::new(Slot::default())).collect(),
            computing: Mutex::default(),
            computed: std::sync::Condvar::new(),
        };
        let mut status: Vec<Option<Status>> = vec![None; n];
        let mut reports: Vec<Option<NodeReport>> = vec![None; n];
        let mut waiting: Vec<usize> = graph.nodes.iter().map(|node| distinct_inputs(node).len()).collect();
        let mut releases = options.release_values.then(|| Releases::new(graph, &included, wanted));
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
                let (st, error, from_cache, written) = match outcome {
                    Outcome::Done { status, written } => (status, None, false, written),
                    Outcome::Failed { error, from_cache } => {
                        (Status::Failed, Some(error.message), from_cache, Written::default())
                    }
                };
                status[i] = Some(st);
                if let Some(releases) = &mut releases {
                    releases.finished(graph, &shared, i);
                }
                reports[i] = Some(NodeReport {
                    id: node.id.clone(),
                    kind: node.kind.spec().name.to_string(),
                    status: st,
                    ms,
                    error,
                    from_cache,
                    wrote: written.wrote,
                    removed: written.removed,
                    notes: written.notes,
                    output,
                    summary: None,
                    recomputed_after_eviction: false,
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
        let keys: Vec<Hash> = shared.slots.iter().filter_map(|slot| slot.lock().unwrap().key).collect();
        drop(in_use);
        let usage = self.cache.finish_run(&graph.path, &keys);

        let mut nodes: Vec<NodeReport> = (0..n)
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
                        removed: Vec::new(),
                        notes: Vec::new(),
                        output: None,
                        summary: None,
                        recomputed_after_eviction: false,
                    }
                })
            })
            .collect();
        for ((node, report), slot) in graph.nodes.iter().zip(&mut nodes).zip(shared.slots) {
            let slot = slot.into_inner().unwrap();
            report.summary = slot.summary.map(|summary| summary.as_ref().clone());
            report.recomputed_after_eviction = slot.recomputed_after_eviction;
            report.notes.extend(slot.notes);
            if matches!(report.status, Status::Failed | Status::Blocked) {
                retire_outputs(graph, node, report);
            }
        }
        let report = RunReport {
            graph: graph.path.display().to_string(),
            nodes,
            total_ms: started.elapsed().as_secs_f64() * 1e3,
            threads,
            cache: usage,
        };
        (report, outputs)
    }
}

/// Which values a run may drop ([`RunOptions::release_values`]): per node, how many of the
/// included nodes that read it have not finished yet; per execution key, how many finished
/// nodes still hold it (two nodes of one definition share a key, and the memory cache's entry).
struct Releases {
    readers: Vec<usize>,
    wanted: Vec<bool>,
    released: Vec<bool>,
    holders: std::collections::HashMap<Hash, usize>,
}

impl Releases {
    fn new(graph: &Graph, included: &[bool], wanted: &[usize]) -> Releases {
        let mut readers = vec![0; graph.nodes.len()];
        for (node, _) in graph.nodes.iter().zip(included).filter(|(_, included)| **included) {
            for j in distinct_inputs(node) {
                readers[j] += 1;
            }
        }
        let mut is_wanted = vec![false; graph.nodes.len()];
        for &i in wanted {
            if let Some(w) = is_wanted.get_mut(i) {
                *w = true;
            }
        }
        let released = vec![false; graph.nodes.len()];
        Releases { readers, wanted: is_wanted, released, holders: std::collections::HashMap::new() }
    }

    /// Node `i` finished (whatever its status): its inputs have one reader fewer, and whatever
    /// nobody reads any more is dropped.
    fn finished(&mut self, graph: &Graph, shared: &Shared<'_>, i: usize) {
        if let Some(key) = shared.slots[i].lock().unwrap().key {
            *self.holders.entry(key).or_default() += 1;
        }
        for j in distinct_inputs(&graph.nodes[i]) {
            self.readers[j] -= 1;
            self.release_if_unread(shared, j);
        }
        self.release_if_unread(shared, i);
    }

    fn release_if_unread(&mut self, shared: &Shared<'_>, j: usize) {
        if self.readers[j] > 0 || self.wanted[j] || std::mem::replace(&mut self.released[j], true) {
            return;
        }
        let key = {
            let mut slot = shared.slots[j].lock().unwrap();
            slot.value = None;
            slot.key
        };
        let Some(key) = key else { return };
        let Some(holders) = self.holders.get_mut(&key) else { return };
        *holders -= 1;
        if *holders == 0 {
            self.holders.remove(&key);
            shared.cache.forget_value(key);
        }
    }
}

/// The nodes `node` reads, each once.
fn distinct_inputs(node: &Node) -> Vec<usize> {
    let mut inputs = node.inputs.clone();
    inputs.sort_unstable();
    inputs.dedup();
    inputs
}

/// A node without a current output (failed, or blocked by an input that failed) leaves no file
/// of an earlier run in its artifact folders looking current.
fn retire_outputs(graph: &Graph, node: &Node, report: &mut NodeReport) {
    for folder in graph.artifact_folders(node) {
        match artifacts::retire(&folder, &node.id) {
            Ok(change) => {
                if !change.removed.is_empty() {
                    report.notes.push(format!(
                        "removed {} file{} of an earlier run from `{}`: without a current result, none may look current",
                        change.removed.len(),
                        if change.removed.len() == 1 { "" } else { "s" },
                        folder.display()
                    ));
                }
                report.removed.extend(change.removed);
                report.notes.extend(change.notes);
            }
            Err(err) => {
                report.notes.push(format!("cannot clear `{}` of an earlier run's files: {err}", folder.display()))
            }
        }
    }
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
    let definition = definition_id(&graph.build_id, node, &files, &input_definitions);
    {
        let mut slot = shared.slots[i].lock().unwrap();
        slot.definition = Some(definition);
        slot.files = Some(files.clone());
    }

    // The index names the key this definition had; when its entry is gone although the key
    // comes out the same, an eviction is what makes the node run again.
    let mut key = None;
    let mut head = None;
    let mut evicted = None;
    if let Some(known) = shared.cache.key_for_definition(definition) {
        match shared.cache.lookup(known, spec.output.name) {
            Lookup::Hit(found) => {
                key = Some(known);
                head = Some(found);
            }
            Lookup::Missing => evicted = Some(known),
            Lookup::Refused => {}
        }
    }
    let (key, newly_known) = match key {
        Some(key) => (key, false),
        None => {
            let key = execution_key(&graph.build_id, node, &files, &input_outputs);
            if evicted != Some(key) {
                head = shared.cache.head(key, spec.output.name);
            }
            (key, true)
        }
    };
    // Another node of the run with the same key may be computing it: wait for its result. The
    // definition is recorded once the key is claimed, so a node of the same definition that
    // finds it waits for the claim instead of taking the missing entry for an eviction.
    let mut claim = None;
    if head.is_none() {
        match shared.head_or_claim(key, spec.output.name) {
            Ok(found) => head = Some(found),
            Err(claimed) => claim = Some(claimed),
        }
    }
    if newly_known {
        shared.cache.record_definition(definition, key);
    }
    {
        let mut slot = shared.slots[i].lock().unwrap();
        slot.key = Some(key);
        if head.is_none() && evicted == Some(key) {
            slot.recomputed_after_eviction = true;
            slot.notes.push(
                "ran again: its cached result had been evicted (the cache is bounded by --cache-size-mb and --memory-cache-mb)"
                    .into(),
            );
        }
    }

    let status = match head {
        Some(Head::Ok { output, summary, .. }) => {
            let mut slot = shared.slots[i].lock().unwrap();
            slot.output = Some(output);
            slot.summary = summary;
            Status::Cached
        }
        Some(Head::Err(error)) => return Outcome::Failed { error, from_cache: true },
        None => {
            let stored = store(shared, i, key, compute(shared, i));
            drop(claim);
            match stored {
                Ok(_) => Status::Ran,
                Err(error) => return Outcome::Failed { error, from_cache: false },
            }
        }
    };
    match write_outputs(shared, i, key) {
        Ok(written) => Outcome::Done { status, written },
        Err(error) => Outcome::Failed { error, from_cache: false },
    }
}

/// Caches a node's fresh result with its kind's summary and puts it in the node's slot; a
/// result the disk cache could not keep is noted on the node.
fn store(shared: &Shared<'_>, i: usize, key: Hash, result: Result<Value, NodeError>) -> Result<Value, NodeError> {
    let node = &shared.graph.nodes[i];
    let mut notes = Vec::new();
    let summary = match &result {
        Ok(value) => match catch_unwind(AssertUnwindSafe(|| node.kind.summary(value))) {
            Ok(summary) => summary.map(Arc::new),
            Err(payload) => {
                notes.push(format!("its summary failed: {}", crate::panic_capture::describe(payload)));
                None
            }
        },
        Err(_) => None,
    };
    let (result, problem) = shared.cache.store(key, result, summary.clone());
    if let Some(problem) = problem {
        notes.push(format!("its result is not in the disk cache, so it will run again next time: {problem}"));
    }
    let mut slot = shared.slots[i].lock().unwrap();
    slot.notes.extend(notes);
    if let Ok(value) = &result {
        slot.output = Some(value.hash());
        slot.value = Some(value.clone());
        slot.summary = summary;
    }
    result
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
            store(shared, j, key, compute(shared, j))?
        } else if let Some(value) = shared.cache.load(key, shared.graph.nodes[j].kind.spec().output) {
            value
        } else {
            shared.slots[j].lock().unwrap().notes.push(
                "ran again for a node that needs its output: its cached result could not be loaded (evicted, or changed on disk, since it was looked up)"
                    .into(),
            );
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
    let notes = std::sync::Mutex::new(Vec::new());
    let ctx = RunContext {
        node_id: &node.id,
        params: &node.params,
        inputs: &inputs,
        files: &files,
        base_dir: &graph.base_dir,
        notes: &notes,
    };
    let result = catch_unwind(AssertUnwindSafe(|| node.kind.run(&ctx)));
    shared.slots[i].lock().unwrap().notes.extend(notes.into_inner().unwrap_or_else(|e| e.into_inner()));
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

/// What writing a node's files did.
#[derive(Default)]
struct Written {
    wrote: Vec<PathBuf>,
    removed: Vec<PathBuf>,
    notes: Vec<String>,
}

impl Written {
    fn add(&mut self, change: FolderChange) {
        self.wrote.extend(change.wrote);
        self.removed.extend(change.removed);
        self.notes.extend(change.notes);
    }
}

/// Writes the node's `save` file and artifacts when they are missing or differ, and removes
/// the files of its earlier runs that this one no longer has (see `artifacts`).
fn write_outputs(shared: &Shared<'_>, i: usize, key: Hash) -> Result<Written, NodeError> {
    let graph = shared.graph;
    let node = &graph.nodes[i];
    let folders = graph.artifact_folders(node);
    let mut written = Written::default();
    if node.save.is_none() && folders.is_empty() {
        return Ok(written);
    }
    for folder in &folders {
        written.add(artifacts::finish_pending(folder).map_err(|e| NodeError::new(e.to_string()))?);
    }
    let save_path = node.save.as_ref().map(|(_, resolved)| resolved.clone());
    if let Some(record) = shared.cache.writes(key) {
        if !record.is_empty() && outputs_intact(&record, save_path.as_deref(), &folders) {
            return Ok(written);
        }
    }
    let value = value_of(shared, i)?;
    let mut record: WriteRecord = Vec::new();
    if let Some(path) = &save_path {
        let bytes = node.kind.save(&value, path)?;
        let hash = Hash::of_bytes(&bytes);
        if !holds(path, bytes.len() as u64, hash) {
            write_atomically(path, &bytes)
                .map_err(|err| NodeError::new(format!("cannot write `{}`: {err}", path.display())))?;
            written.wrote.push(path.clone());
        }
        // Stamped once it is in place: a cached run checks it with one `stat`.
        record.push(WrittenFile::stamped(path.to_string_lossy().into_owned(), path, bytes.len() as u64, hash));
    }
    if !folders.is_empty() {
        let mut placed: Vec<Vec<Placed<'_>>> = (0..folders.len()).map(|_| Vec::new()).collect();
        for artifact in node.kind.artifacts(&value, &node.params)? {
            let path = graph.base_dir.join(&artifact.path);
            let Some((k, rel)) =
                folders.iter().enumerate().find_map(|(k, f)| relative_inside(f, &path).map(|rel| (k, rel)))
            else {
                let folder = folders[0].clone();
                return Err(NodeError::new(ArtifactError::OutsideFolder { path, folder }.to_string()));
            };
            placed[k].push(Placed { rel, artifact });
        }
        // Each file made, hashed (once, for the folder's record and the cache's) and written
        // on its own, in parallel: an export is hundreds of files, too large to hold at once.
        for (folder, here) in folders.iter().zip(&placed) {
            let (change, files) =
                artifacts::replace(folder, &node.id, here).map_err(|e| NodeError::new(e.to_string()))?;
            written.add(change);
            record.extend(files.into_iter().map(|file| {
                let path = folder.join(&file.path).to_string_lossy().into_owned();
                WrittenFile { path, ..file }
            }));
        }
    }
    shared.cache.record_writes(key, record);
    Ok(written)
}

/// An artifact placed in one of the node's folders, at `rel`.
struct Placed<'v> {
    rel: String,
    artifact: Artifact<'v>,
}

impl NewFile for Placed<'_> {
    fn rel(&self) -> &str {
        &self.rel
    }
    fn bytes(&self) -> Result<std::borrow::Cow<'_, [u8]>, String> {
        self.artifact.bytes().map_err(|e| e.message)
    }
}

/// Whether the file at `path` already holds `size` bytes hashing to `hash` (read only when the
/// size matches).
fn holds(path: &Path, size: u64, hash: Hash) -> bool {
    std::fs::metadata(path).is_ok_and(|meta| meta.len() == size)
        && std::fs::read(path).is_ok_and(|old| Hash::of_bytes(&old) == hash)
}

/// Whether the files a cached result was written to are all still there, unchanged, and are
/// exactly what each artifact folder's record lists (another graph writing the same folder
/// since would have changed that). A file whose size and modification time are still the
/// recorded ones is not read back; only one that was touched since is read and hashed.
fn outputs_intact(record: &WriteRecord, save: Option<&Path>, folders: &[PathBuf]) -> bool {
    if save.is_some_and(|p| !record.iter().any(|r| Path::new(&r.path) == p)) {
        return false;
    }
    let recorded: Vec<FolderRecord> = folders.iter().map(|f| artifacts::recorded(f)).collect();
    let mut expected: Vec<BTreeMap<String, &str>> = vec![BTreeMap::new(); folders.len()];
    for file in record {
        let path = Path::new(&file.path);
        if let Some((k, rel)) = folders.iter().enumerate().find_map(|(k, f)| relative_inside(f, path).map(|r| (k, r))) {
            expected[k].insert(rel, &file.blake3);
        } else if save != Some(path) {
            return false;
        }
        let unchanged = still_as_written(path, file)
            || std::fs::read(path).is_ok_and(|bytes| Hash::of_bytes(&bytes).to_hex() == file.blake3);
        if !unchanged {
            return false;
        }
    }
    recorded.iter().zip(&expected).all(|(folder_record, expected)| {
        folder_record.pending_removal.is_empty()
            && folder_record.files.len() == expected.len()
            && folder_record.files.iter().all(|w| expected.get(&w.path) == Some(&w.blake3.as_str()))
    })
}
