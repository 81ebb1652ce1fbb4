//! Rerunning a graph whenever the graph file or a file it reads is saved.
//!
//! The watcher watches folders, not files (editors that save by writing a temporary file and
//! renaming it, or by deleting and re-creating, would break a file watch), debounces bursts of
//! events with notify-debouncer-full, and decides by content: after every batch it hashes the
//! graph text and every file the graph reads, and reruns only when that fingerprint changed.
//! A save that changes nothing, an editor's swap file or the engine's own outputs therefore
//! rerun nothing. A graph that does not load is reported and the last good graph is kept.
//! The engine's memory cache persists across reruns, so only nodes whose identity changed run.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crossbeam::channel::{self, Receiver, RecvTimeoutError};
use notify::RecursiveMode;
use notify_debouncer_full::{new_debouncer, DebounceEventResult, Debouncer, RecommendedCache};

use crate::diagnostic::Diagnostics;
use crate::graph::Graph;
use crate::load::{load_file_with, LoadOptions, Override};
use crate::registry::Registry;
use crate::report::RunReport;
use crate::run::{Engine, RunOptions};
use crate::value::Hash;

/// How long the debouncer waits for a burst of events to settle. Editors emit several events
/// per save (truncate, write, chmod, rename); 50 ms groups them while staying well under the
/// half-second users notice.
pub const DEFAULT_DEBOUNCE: Duration = Duration::from_millis(50);

#[derive(Clone, Debug)]
pub struct WatchOptions {
    pub debounce: Duration,
    pub run: RunOptions,
    pub overrides: Vec<Override>,
    /// Lets the graph write outside its folder (`--allow-outside`).
    pub allow_outside: bool,
}

impl Default for WatchOptions {
    fn default() -> WatchOptions {
        WatchOptions {
            debounce: DEFAULT_DEBOUNCE,
            run: RunOptions::default(),
            overrides: Vec::new(),
            allow_outside: false,
        }
    }
}

/// What happened after a change (or at start).
#[derive(Debug)]
pub enum WatchEvent {
    /// The graph ran; the report says which nodes ran and which were cached.
    Ran(RunReport),
    /// The graph file does not load; the last good graph is kept and nothing ran.
    LoadFailed(Diagnostics),
    /// Files were touched but no content the graph depends on changed; nothing ran.
    Unchanged,
    /// The watcher itself reported a problem (it keeps going).
    WatchError(String),
}

#[derive(Debug, thiserror::Error)]
pub enum WatchSetupError {
    #[error("cannot watch `{path}`: {source}")]
    Watch { path: PathBuf, source: notify::Error },
    #[error("cannot find the graph file `{path}`: {source}")]
    Graph { path: PathBuf, source: std::io::Error },
}

pub struct Watch<'r> {
    registry: &'r Registry,
    engine: Engine,
    options: WatchOptions,
    graph_path: PathBuf,
    debouncer: Debouncer<notify::RecommendedWatcher, RecommendedCache>,
    events: Receiver<DebounceEventResult>,
    watched: BTreeSet<PathBuf>,
    last_good: Option<Graph>,
    fingerprint: Option<Hash>,
}

impl<'r> Watch<'r> {
    pub fn new(
        graph_path: &Path,
        registry: &'r Registry,
        engine: Engine,
        options: WatchOptions,
    ) -> Result<Watch<'r>, WatchSetupError> {
        let graph_path = graph_path
            .canonicalize()
            .map_err(|source| WatchSetupError::Graph { path: graph_path.to_path_buf(), source })?;
        let (tx, events) = channel::unbounded();
        // The debouncer looks for settled events every `tick`; a fifth of the window keeps the
        // latency close to the window itself.
        let tick = (options.debounce / 5).max(Duration::from_millis(5));
        let debouncer = new_debouncer(options.debounce, Some(tick), move |result: DebounceEventResult| {
            let _ = tx.send(result);
        })
        .map_err(|source| WatchSetupError::Watch { path: graph_path.clone(), source })?;
        let mut watch = Watch {
            registry,
            engine,
            options,
            graph_path,
            debouncer,
            events,
            watched: BTreeSet::new(),
            last_good: None,
            fingerprint: None,
        };
        let dir = watch.graph_path.parent().unwrap_or(Path::new("/")).to_path_buf();
        watch.watch_dir(&dir)?;
        Ok(watch)
    }

    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    pub fn graph(&self) -> Option<&Graph> {
        self.last_good.as_ref()
    }

    fn watch_dir(&mut self, dir: &Path) -> Result<(), WatchSetupError> {
        let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
        if self.watched.contains(&dir) || !dir.is_dir() {
            return Ok(());
        }
        self.debouncer
            .watch(&dir, RecursiveMode::NonRecursive)
            .map_err(|source| WatchSetupError::Watch { path: dir.clone(), source })?;
        self.watched.insert(dir);
        Ok(())
    }

    /// Loads and runs the graph as it is now (the first evaluation, or after a change).
    pub fn evaluate(&mut self) -> WatchEvent {
        let load = LoadOptions {
            overrides: self.options.overrides.clone(),
            allow_outside: self.options.allow_outside,
            outputs_under: None,
        };
        let graph = match load_file_with(&self.graph_path, self.registry, &load) {
            Ok(graph) => graph,
            Err(diagnostics) => {
                self.fingerprint = None;
                return WatchEvent::LoadFailed(diagnostics);
            }
        };
        for dir in graph.watched_dirs() {
            if let Err(err) = self.watch_dir(&dir) {
                return WatchEvent::WatchError(err.to_string());
            }
        }
        self.fingerprint = Some(fingerprint(&self.graph_path, &graph));
        let report = self.engine.run(&graph, &self.options.run);
        self.last_good = Some(graph);
        WatchEvent::Ran(report)
    }

    /// Waits up to `timeout` for a relevant change and handles it. `None` when nothing
    /// happened in time.
    pub fn next(&mut self, timeout: Duration) -> Option<WatchEvent> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let batch = match self.events.recv_timeout(left) {
                Ok(batch) => batch,
                Err(RecvTimeoutError::Timeout) => return None,
                Err(RecvTimeoutError::Disconnected) => {
                    return Some(WatchEvent::WatchError("the file watcher stopped".into()))
                }
            };
            // Drain what else is queued, so a burst is handled once.
            let mut batches = vec![batch];
            batches.extend(self.events.try_iter());
            let mut relevant = false;
            for batch in batches {
                match batch {
                    Ok(events) => {
                        relevant |= events
                            .iter()
                            .filter(|e| changes_content(&e.event.kind))
                            .flat_map(|e| e.paths.iter())
                            .any(|p| self.is_relevant(p))
                    }
                    Err(errors) => {
                        let text: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
                        return Some(WatchEvent::WatchError(text.join("; ")));
                    }
                }
            }
            if !relevant {
                continue;
            }
            if !self.graph_path.exists() {
                // Deleted, about to be re-created (some editors save this way): wait for it.
                continue;
            }
            let current = match &self.last_good {
                Some(graph) if self.fingerprint.is_some() => Some(fingerprint(&self.graph_path, graph)),
                _ => None,
            };
            if current.is_some() && current == self.fingerprint {
                return Some(WatchEvent::Unchanged);
            }
            return Some(self.evaluate());
        }
    }

    fn is_relevant(&self, path: &Path) -> bool {
        let same = |a: &Path, b: &Path| {
            a == b || (a.file_name() == b.file_name() && canonical_parent(a) == canonical_parent(b))
        };
        if same(path, &self.graph_path) {
            return true;
        }
        match &self.last_good {
            Some(graph) => graph.read_paths().iter().any(|(_, read)| same(path, read)),
            None => false,
        }
    }
}

/// Opening, reading and closing files (the watcher's own fingerprinting among them) and
/// metadata-only changes cannot change content; reacting to them would loop.
fn changes_content(kind: &notify::EventKind) -> bool {
    use notify::event::{EventKind, ModifyKind};
    !matches!(kind, EventKind::Access(_) | EventKind::Modify(ModifyKind::Metadata(_)))
}

fn canonical_parent(path: &Path) -> Option<PathBuf> {
    path.parent().map(|p| p.canonicalize().unwrap_or_else(|_| p.to_path_buf()))
}

/// Hash of the graph text and of every file the graph reads.
fn fingerprint(graph_path: &Path, graph: &Graph) -> Hash {
    let mut hasher = blake3::Hasher::new();
    match std::fs::read(graph_path) {
        Ok(text) => hasher.update(blake3::hash(&text).as_bytes()),
        Err(_) => hasher.update(b"missing"),
    };
    for (_, path) in graph.read_paths() {
        match std::fs::read(&path) {
            Ok(bytes) => hasher.update(blake3::hash(&bytes).as_bytes()),
            Err(_) => hasher.update(b"missing"),
        };
    }
    Hash(*hasher.finalize().as_bytes())
}
