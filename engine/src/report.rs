//! What a run did, node by node: the data behind `--report json`, the watch summary and the
//! exit status.

use std::fmt::Write as _;
use std::path::PathBuf;

use serde::Serialize;

use crate::cache::{Fill, Usage};
use crate::text::escape_controls;

fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / (1u64 << 20) as f64)
}

fn evicted_text(fill: &Fill) -> String {
    match fill.evicted {
        0 => "; nothing else was left to evict".into(),
        n => format!("; {n} older entr{} ({}) were evicted", if n == 1 { "y" } else { "ies" }, mib(fill.evicted_bytes)),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Executed in this run.
    Ran,
    /// Its result came from the cache.
    Cached,
    /// It returned an error or panicked (now, or in the cached run whose error is shown again).
    Failed,
    /// An input failed or was blocked, so it could not run.
    Blocked,
    /// Not part of this run (another branch was asked for).
    Skipped,
}

impl Status {
    /// Its name in reports and files (as serialized): `ran`, `cached`, `failed`, `blocked`,
    /// `skipped`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ran => "ran",
            Status::Cached => "cached",
            Status::Failed => "failed",
            Status::Blocked => "blocked",
            Status::Skipped => "skipped",
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct NodeReport {
    pub id: String,
    pub kind: String,
    pub status: Status,
    /// Wall time spent on this node in this run (running it, or looking it up).
    pub ms: f64,
    pub error: Option<String>,
    /// True when a `failed` status was read from the cache rather than produced now.
    pub from_cache: bool,
    /// Files this run (re)wrote for the node; unchanged files are not rewritten and not listed.
    pub wrote: Vec<PathBuf>,
    /// Files of earlier runs this run removed from the node's artifact folders (they are no
    /// longer part of its output, or it has no current output).
    pub removed: Vec<PathBuf>,
    /// Things to tell the user about the node's files (kept files, what was cleared and why).
    pub notes: Vec<String>,
    /// Short content hash of the output.
    pub output: Option<String>,
    /// The kind's summary of the output (see `NodeKind::summary`), from the cache when the node
    /// was cached: no output is loaded to report it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<serde_json::Value>,
    /// The cache had held this node's result, but it had been evicted (the cache's bound), so
    /// the node ran again; `notes` says so too.
    pub recomputed_after_eviction: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    pub graph: String,
    pub nodes: Vec<NodeReport>,
    pub total_ms: f64,
    pub threads: usize,
    /// How full the cache is after the run, against its bounds.
    pub cache: Usage,
}

impl RunReport {
    pub fn failed(&self) -> bool {
        self.nodes.iter().any(|n| n.status == Status::Failed)
    }

    pub fn with_status(&self, status: Status) -> Vec<&str> {
        self.nodes.iter().filter(|n| n.status == status).map(|n| n.id.as_str()).collect()
    }

    pub fn node(&self, id: &str) -> Option<&NodeReport> {
        self.nodes.iter().find(|n| n.id == id)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("reports serialize")
    }

    /// One line: which nodes ran, which came from cache, failures, and the time (node ids are
    /// the graph's text, so the line is shown through [`escape_controls`]).
    pub fn summary(&self) -> String {
        let mut out = String::new();
        let list = |ids: Vec<&str>| if ids.is_empty() { "-".to_string() } else { ids.join(", ") };
        let _ = write!(
            out,
            "ran: {} · cached: {} · {:.0} ms",
            list(self.with_status(Status::Ran)),
            list(self.with_status(Status::Cached)),
            self.total_ms
        );
        let failed = self.with_status(Status::Failed);
        if !failed.is_empty() {
            let _ = write!(out, " · failed: {}", failed.join(", "));
        }
        let blocked = self.with_status(Status::Blocked);
        if !blocked.is_empty() {
            let _ = write!(out, " · blocked: {}", blocked.join(", "));
        }
        escape_controls(&out).into_owned()
    }

    /// The notes about nodes' files, one line each, after the node's id.
    pub fn notes(&self) -> String {
        let mut out = String::new();
        for node in &self.nodes {
            for note in &node.notes {
                let _ = writeln!(out, "note for node \"{}\": {note}", node.id);
            }
        }
        escape_controls(&out).into_owned()
    }

    /// When the latest runs' results alone exceed the disk cache's bound (it is soft: they are
    /// never evicted), a line saying so.
    pub fn disk_cache_note(&self) -> Option<String> {
        let disk = self.cache.disk.as_ref().filter(|d| d.exceeded())?;
        Some(format!(
            "note: the disk cache holds {}, over its bound of {} (--cache-size-mb): what the latest run of each graph produced is never evicted, so the bound is soft{}",
            mib(disk.bytes),
            mib(disk.limit),
            evicted_text(disk),
        ))
    }

    /// When the latest run's values alone exceed the memory cache's bound (what `watch` keeps
    /// between reruns; soft in the same way), a line saying so.
    pub fn memory_cache_note(&self) -> Option<String> {
        let memory = Some(&self.cache.memory).filter(|m| m.exceeded())?;
        Some(format!(
            "note: the memory cache holds {}, over its bound of {} (--memory-cache-mb): the latest run's values are kept until the next run, so the bound is soft{}",
            mib(memory.bytes),
            mib(memory.limit),
            evicted_text(memory),
        ))
    }

    /// The errors, one block per failed node, for a terminal (through [`escape_controls`]).
    pub fn errors(&self) -> String {
        let mut out = String::new();
        for node in self.nodes.iter().filter(|n| n.status == Status::Failed) {
            let cached = if node.from_cache { " (cached)" } else { "" };
            let _ = writeln!(
                out,
                "error in node \"{}\" ({}){cached}: {}",
                node.id,
                node.kind,
                node.error.as_deref().unwrap_or("")
            );
        }
        escape_controls(&out).into_owned()
    }
}
