//! Where a graph may write, checked when it loads.
//!
//! A graph writes files (`save: "path"`) and folders (parameters of role `PathRole::Write`,
//! whose files are a node's artifacts). The rules:
//!
//! - nothing is written onto the graph file itself or onto a file the graph reads, and no
//!   folder a node writes holds one of them;
//! - every path has one writer: two saves to one file, a save inside a node's folder, or two
//!   folders one inside the other, are refused;
//! - paths outside the graph's folder need the graph's explicit opt-in (`allow_outside: true`
//!   in the file, or `--allow-outside`). Outside means after resolving `.` and `..`, and after
//!   following symbolic links of the part of the path that exists.
//!
//! This module only judges paths; `load` collects them and turns the verdicts into
//! diagnostics with their positions.

use std::collections::BTreeMap;
use std::ops::Bound;
use std::path::{Component, Path, PathBuf};

/// One path a node writes.
#[derive(Clone, Debug)]
pub struct Writer {
    /// The node's index.
    pub node: usize,
    /// `save`, or the name of the folder parameter.
    pub param: &'static str,
    /// As resolved against the graph's folder.
    pub path: PathBuf,
    /// A folder of artifacts (true) or one file (false).
    pub folder: bool,
}

/// What is wrong with a writer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Writes onto (or, as a folder, holds) the graph file.
    GraphFile,
    /// Writes onto (or, as a folder, holds) a file the graph reads: the reading node, and the
    /// file as it names it (resolved against the graph's folder).
    ReadFile { reader: usize, path: PathBuf },
    /// Another writer (an index into the writers) writes the same path, or one inside it.
    SecondWriter { first: usize },
    /// The path is outside the graph's folder (and the graph did not opt in).
    Outside { resolved: PathBuf },
}

/// Checks `writers` against the rules of the module docs; returns (writer index, verdict) for
/// every problem, each writer at most once per rule.
pub fn check(
    graph_file: &Path,
    graph_dir: &Path,
    reads: &[(usize, PathBuf)],
    writers: &[Writer],
    allow_outside: bool,
) -> Vec<(usize, Verdict)> {
    let graph_file = on_disk(graph_file);
    let graph_dir = on_disk(graph_dir);
    let resolved_reads: Vec<PathBuf> = reads.iter().map(|(_, p)| on_disk(p)).collect();
    let paths: Vec<PathBuf> = writers.iter().map(|w| on_disk(&w.path)).collect();
    let mut verdicts = Vec::new();

    for (k, (writer, path)) in writers.iter().zip(&paths).enumerate() {
        let covers = |target: &Path| if writer.folder { target.starts_with(path) } else { target == path };
        if covers(&graph_file) {
            verdicts.push((k, Verdict::GraphFile));
        } else if let Some(r) = resolved_reads.iter().position(|read| covers(read)) {
            verdicts.push((k, Verdict::ReadFile { reader: reads[r].0, path: reads[r].1.clone() }));
        }
        let outside = !(path.starts_with(&graph_dir) && lexical(&writer.path).starts_with(lexical(&graph_dir)));
        if outside && !allow_outside {
            verdicts.push((k, Verdict::Outside { resolved: path.clone() }));
        }
    }
    verdicts.extend(second_writers(writers, &paths).into_iter().map(|(k, first)| (k, Verdict::SecondWriter { first })));
    verdicts
}

/// For every writer whose path an earlier one already writes (the same path, a path inside
/// the earlier one's folder, or, for a folder, an earlier path inside it): (this writer, the
/// first such earlier one). `paths` are the writers' paths as [`on_disk`] resolves them.
pub fn second_writers(writers: &[Writer], paths: &[PathBuf]) -> Vec<(usize, usize)> {
    let mut by_path: BTreeMap<&Path, Vec<usize>> = BTreeMap::new();
    for (k, path) in paths.iter().enumerate() {
        by_path.entry(path).or_default().push(k);
    }
    let mut found = Vec::new();
    for (k, (writer, path)) in writers.iter().zip(paths).enumerate() {
        let mut first: Option<usize> = None;
        let mut consider = |f: usize| {
            if f < k && first.is_none_or(|g| f < g) {
                first = Some(f);
            }
        };
        by_path[path.as_path()].iter().for_each(|&f| consider(f));
        for ancestor in path.ancestors().skip(1) {
            for &f in by_path.get(ancestor).into_iter().flatten() {
                if writers[f].folder {
                    consider(f);
                }
            }
        }
        if writer.folder {
            // Paths below a folder sort right after it (paths compare component by component).
            for (below, ks) in by_path.range::<&Path, _>((Bound::Excluded(path.as_path()), Bound::Unbounded)) {
                if !below.starts_with(path) {
                    break;
                }
                ks.iter().for_each(|&f| consider(f));
            }
        }
        if let Some(first) = first {
            found.push((k, first));
        }
    }
    found
}

/// `path` made absolute, with `.` and `..` resolved by its words alone.
pub fn lexical(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for component in absolute.components() {
        match component {
            Component::ParentDir => {
                if !out.pop() {
                    out.push(component);
                }
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// `path` as the file system resolves it: the longest part of it that exists canonicalized
/// (symbolic links followed), the rest appended by [`lexical`] rules.
pub fn on_disk(path: &Path) -> PathBuf {
    let lexical = lexical(path);
    let mut existing = lexical.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(canonical) = existing.canonicalize() {
            let mut out = canonical;
            out.extend(rest.iter().rev());
            return out;
        }
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                existing = parent;
            }
            _ => return lexical,
        }
    }
}
