//! A node's artifact folder and the record of what the engine wrote into it.
//!
//! A kind with artifacts (files derived from its output, such as a folder of robot programs)
//! names its folder with a parameter of role `PathRole::Write`. The engine keeps, in that
//! folder, `.shellflow-written.json` ([`RECORD_FILE`]): every file it wrote there, with its size,
//! BLAKE3 hash and modification time (enough to tell later, without reading a file back in full,
//! whether it is still what was written), and a list of files pending removal.
//!
//! Replacing one run's files by the next one's is crash-safe and never removes a file the
//! engine did not write:
//!
//! 1. write the new files (atomically, skipping unchanged ones);
//! 2. write the new record, with the previous run's files that the new run does not have as
//!    pending removal;
//! 3. delete those of them whose content still matches the record (a file someone edited or
//!    replaced since is kept, and reported), and folders that became empty;
//! 4. write the record again with an empty pending list.
//!
//! A run interrupted anywhere leaves a record from which the next one finishes the job. When a
//! node fails (or an input of it fails), its folder is [retired](retire): the previous run's
//! files are removed by the same rule, so nothing in the folder looks current.
//!
//! This module does not decide which files a node has (its kind does) nor when to write them
//! (`run` does).

use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::path::{Component, Path, PathBuf};
use std::time::UNIX_EPOCH;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::atomic::write_atomically;
use crate::value::Hash;

/// The record's file name inside an artifact folder.
pub const RECORD_FILE: &str = ".shellflow-written.json";
const RECORD_FORMAT: &str = "shellflow.written/1";

/// One file the engine wrote: its path relative to the folder (`/`-separated), size, content
/// hash and modification time as it was right after writing.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WrittenFile {
    pub path: String,
    pub size: u64,
    pub blake3: String,
    /// Nanoseconds since the Unix epoch; 0 when the file system did not say.
    pub modified_ns: u128,
}

impl WrittenFile {
    /// The record of `file`, just written (or found unchanged) with `size` bytes hashing to
    /// `hash`, under the name `path` (relative to an artifact folder, or the resolved path of a
    /// `save` file in the cache's writes record).
    pub fn stamped(path: String, file: &Path, size: u64, hash: Hash) -> WrittenFile {
        WrittenFile { path, size, blake3: hash.to_hex(), modified_ns: modified_ns(file) }
    }
}

/// A file to put into a folder: its path relative to it (`/`-separated) and its bytes, which
/// may be made only when the file is written (so a folder's files need not be in memory at
/// once).
pub trait NewFile: Sync {
    fn rel(&self) -> &str;
    /// The file's bytes, or why they could not be made.
    fn bytes(&self) -> Result<Cow<'_, [u8]>, String>;
}

/// The content of [`RECORD_FILE`].
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FolderRecord {
    pub format: String,
    /// The node that wrote the files, for people reading the record.
    pub node: String,
    pub files: Vec<WrittenFile>,
    pub pending_removal: Vec<WrittenFile>,
}

/// What replacing or retiring a folder's files did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FolderChange {
    /// Files written (new or changed content).
    pub wrote: Vec<PathBuf>,
    /// Files of an earlier run removed.
    pub removed: Vec<PathBuf>,
    /// Things a person should know: files kept because they changed since they were written,
    /// a record that could not be read.
    pub notes: Vec<String>,
}

/// A problem that stops the folder from being written.
#[derive(Debug, thiserror::Error)]
pub enum ArtifactError {
    #[error("artifact `{}` is not inside the node's folder `{}` (a bug in the kind)", .path.display(), .folder.display())]
    OutsideFolder { path: PathBuf, folder: PathBuf },
    #[error("artifact `{}` uses a name the engine keeps for itself (a bug in the kind)", .path.display())]
    ReservedName { path: PathBuf },
    #[error("cannot write `{}`: {source}", .path.display())]
    Write { path: PathBuf, source: std::io::Error },
    #[error("cannot make `{}`: {message}", .path.display())]
    Make { path: PathBuf, message: String },
}

/// Where `path` (a file the node wants written) lies inside `folder`, as a `/`-separated path of
/// plain names; `None` when it is not strictly inside.
pub fn relative_inside(folder: &Path, path: &Path) -> Option<String> {
    let rest = path.strip_prefix(folder).ok()?;
    let mut parts = Vec::new();
    for component in rest.components() {
        match component {
            Component::Normal(name) => parts.push(name.to_str()?.to_string()),
            Component::CurDir => {}
            _ => return None,
        }
    }
    (!parts.is_empty()).then(|| parts.join("/"))
}

/// Writes `files` (paths relative to `folder`, `/`-separated) into `folder` in place of what the
/// engine wrote there before, in the crash-safe order of the module docs. Files are made,
/// hashed and written in parallel, each dropped once written. Returns what changed and the
/// record of every file (in `files` order).
pub fn replace<F: NewFile>(
    folder: &Path,
    node: &str,
    files: &[F],
) -> Result<(FolderChange, Vec<WrittenFile>), ArtifactError> {
    let _lock = lock_folder(folder);
    let mut change = FolderChange::default();
    let old = read_record(folder, &mut change.notes);
    for file in files {
        if is_reserved(file.rel()) {
            return Err(ArtifactError::ReservedName { path: folder.join(file.rel()) });
        }
    }

    // 1. The new files.
    let previous: BTreeMap<&str, &WrittenFile> = old.files.iter().map(|f| (f.path.as_str(), f)).collect();
    let placed: Vec<(WrittenFile, bool)> = files
        .par_iter()
        .map(|file| {
            let rel = file.rel();
            let path = folder.join(rel);
            let bytes = file.bytes().map_err(|message| ArtifactError::Make { path: path.clone(), message })?;
            let hash = Hash::of_bytes(&bytes).to_hex();
            let unchanged = previous.get(rel).is_some_and(|w| w.blake3 == hash && still_as_written(&path, w))
                || std::fs::metadata(&path).is_ok_and(|m| m.len() == bytes.len() as u64)
                    && std::fs::read(&path).is_ok_and(|current| Hash::of_bytes(&current).to_hex() == hash);
            if !unchanged {
                write_atomically(&path, &bytes)
                    .map_err(|source| ArtifactError::Write { path: path.clone(), source })?;
            }
            let written = WrittenFile {
                path: rel.to_string(),
                size: bytes.len() as u64,
                blake3: hash,
                modified_ns: modified_ns(&path),
            };
            Ok((written, !unchanged))
        })
        .collect::<Result<_, ArtifactError>>()?;
    change.wrote.extend(placed.iter().filter(|(_, wrote)| *wrote).map(|(w, _)| folder.join(&w.path)));
    let written: Vec<WrittenFile> = placed.into_iter().map(|(w, _)| w).collect();

    // 2.–4. The earlier files the new run does not have.
    let kept: BTreeSet<&str> = written.iter().map(|f| f.path.as_str()).collect();
    let stale: Vec<WrittenFile> =
        old.files.iter().chain(&old.pending_removal).filter(|f| !kept.contains(f.path.as_str())).cloned().collect();
    let record = FolderRecord {
        format: RECORD_FORMAT.into(),
        node: node.into(),
        files: written.clone(),
        pending_removal: stale,
    };
    remove_pending(folder, record, &old, &mut change)?;
    Ok((change, written))
}

/// Removes what the engine wrote in `folder` (by the same content rule as [`replace`]): the
/// node has no current output, so nothing there may look current.
pub fn retire(folder: &Path, node: &str) -> Result<FolderChange, ArtifactError> {
    let mut change = FolderChange::default();
    if !folder.join(RECORD_FILE).exists() {
        return Ok(change);
    }
    let _lock = lock_folder(folder);
    let old = read_record(folder, &mut change.notes);
    if old.files.is_empty() && old.pending_removal.is_empty() {
        return Ok(change);
    }
    let stale: Vec<WrittenFile> = old.files.iter().chain(&old.pending_removal).cloned().collect();
    let record =
        FolderRecord { format: RECORD_FORMAT.into(), node: node.into(), files: Vec::new(), pending_removal: stale };
    remove_pending(folder, record, &old, &mut change)?;
    Ok(change)
}

/// Finishes a removal an earlier run left pending (cheap when there is none: one small read).
pub fn finish_pending(folder: &Path) -> Result<FolderChange, ArtifactError> {
    let mut change = FolderChange::default();
    let Ok(text) = std::fs::read(folder.join(RECORD_FILE)) else { return Ok(change) };
    if serde_json::from_slice::<FolderRecord>(&text).is_ok_and(|r| r.pending_removal.is_empty()) {
        return Ok(change);
    }
    let _lock = lock_folder(folder);
    let old = read_record(folder, &mut change.notes);
    let record = old.clone();
    remove_pending(folder, record, &old, &mut change)?;
    Ok(change)
}

/// The folder's record as it is (empty when there is none or it does not parse).
pub fn recorded(folder: &Path) -> FolderRecord {
    read_record(folder, &mut Vec::new())
}

/// Whether `path` still has the size and modification time recorded for it: then its content
/// is the recorded one, without reading it.
pub fn still_as_written(path: &Path, written: &WrittenFile) -> bool {
    let Ok(meta) = std::fs::metadata(path) else { return false };
    written.modified_ns != 0 && meta.len() == written.size && modified_ns(path) == written.modified_ns
}

/// A recorded file whose size and modification time still say "as written" but whose content
/// does not: found by [`verify`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Disowned {
    pub path: PathBuf,
    /// The content hash the record promised.
    pub recorded: String,
}

/// Reads back every file `folder`'s record vouches for by size and modification time and
/// compares its content with the recorded hash (what a run trusts without reading). A file
/// that differs loses its time stamp in the record, so no run trusts it again without
/// reading it (the next run of its node rewrites it). Returns how many files were read and
/// those that differed.
pub fn verify(folder: &Path) -> Result<(usize, Vec<Disowned>), ArtifactError> {
    if !folder.join(RECORD_FILE).exists() {
        return Ok((0, Vec::new()));
    }
    let _lock = lock_folder(folder);
    let mut record = read_record(folder, &mut Vec::new());
    let mut checked = 0;
    let mut disowned = Vec::new();
    for file in &mut record.files {
        let path = folder.join(&file.path);
        if !still_as_written(&path, file) {
            continue; // nothing trusts it without reading it
        }
        checked += 1;
        if content_matches(&path, file) != Some(true) {
            disowned.push(Disowned { path, recorded: file.blake3.clone() });
            file.modified_ns = 0;
        }
    }
    if !disowned.is_empty() {
        write_record(folder, &record)?;
    }
    Ok((checked, disowned))
}

/// Steps 2–4 of the module docs: `record` lists the pending removals.
fn remove_pending(
    folder: &Path,
    mut record: FolderRecord,
    old: &FolderRecord,
    change: &mut FolderChange,
) -> Result<(), ArtifactError> {
    if record.pending_removal.is_empty() {
        if record != *old {
            write_record(folder, &record)?;
        }
        return Ok(());
    }
    write_record(folder, &record)?;
    let mut emptied = BTreeSet::new();
    for file in std::mem::take(&mut record.pending_removal) {
        let path = folder.join(&file.path);
        match content_matches(&path, &file) {
            Some(true) => match std::fs::remove_file(&path) {
                Ok(()) => {
                    change.removed.push(path.clone());
                    emptied.extend(path.parent().map(Path::to_path_buf));
                }
                Err(err) => change.notes.push(format!("cannot remove `{}` of an earlier run: {err}", path.display())),
            },
            Some(false) => change.notes.push(format!(
                "kept `{}` of an earlier run: it changed since shellflow wrote it, so it is not shellflow's to remove",
                path.display()
            )),
            None => {} // already gone
        }
    }
    // Folders the removals emptied, deepest first, never the folder itself.
    for dir in emptied.iter().rev() {
        let mut dir = dir.as_path();
        while dir != folder && dir.starts_with(folder) {
            if std::fs::remove_dir(dir).is_err() {
                break;
            }
            dir = match dir.parent() {
                Some(parent) => parent,
                None => break,
            };
        }
    }
    write_record(folder, &record)
}

/// `Some(true)` when the file at `path` is the one recorded, `Some(false)` when it is another,
/// `None` when there is none.
fn content_matches(path: &Path, file: &WrittenFile) -> Option<bool> {
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_file() || meta.len() != file.size {
        return Some(false);
    }
    Some(std::fs::read(path).is_ok_and(|bytes| Hash::of_bytes(&bytes).to_hex() == file.blake3))
}

/// The folder's record; an absent one is empty, and so is one that does not parse (with a
/// note: without it, nothing in the folder is known to be the engine's). Entries whose path is
/// not a plain relative path are dropped: a record never makes the engine touch a file outside
/// its folder.
fn read_record(folder: &Path, notes: &mut Vec<String>) -> FolderRecord {
    let path = folder.join(RECORD_FILE);
    let Ok(bytes) = std::fs::read(&path) else { return FolderRecord::default() };
    let mut record = match serde_json::from_slice::<FolderRecord>(&bytes) {
        Ok(record) if record.format == RECORD_FORMAT => record,
        _ => {
            notes.push(format!(
                "`{}` is not a record shellflow can read: files of earlier runs in that folder are left as they are",
                path.display()
            ));
            return FolderRecord::default();
        }
    };
    let plain = |f: &WrittenFile| relative_inside(folder, &folder.join(&f.path)).as_deref() == Some(f.path.as_str());
    let before = record.files.len() + record.pending_removal.len();
    record.files.retain(plain);
    record.pending_removal.retain(plain);
    if record.files.len() + record.pending_removal.len() < before {
        notes.push(format!("`{}` names files outside its folder; they were ignored", path.display()));
    }
    record
}

fn write_record(folder: &Path, record: &FolderRecord) -> Result<(), ArtifactError> {
    let path = folder.join(RECORD_FILE);
    let mut text = serde_json::to_string_pretty(record).expect("a record serializes");
    text.push('\n');
    write_atomically(&path, text.as_bytes()).map_err(|source| ArtifactError::Write { path, source })
}

fn is_reserved(rel: &str) -> bool {
    let name = rel.rsplit('/').next().unwrap_or(rel);
    name == RECORD_FILE || (name.starts_with(crate::atomic::TEMP_PREFIX) && name.ends_with(crate::atomic::TEMP_SUFFIX))
}

fn modified_ns(path: &Path) -> u128 {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map(|d| d.as_nanos())
        .unwrap_or(0)
}

/// Holds an exclusive lock on the folder while its files are replaced, so two processes writing
/// one folder take turns. Creates the folder. Where folders cannot be locked, nothing is held.
fn lock_folder(folder: &Path) -> Option<File> {
    std::fs::create_dir_all(folder).ok()?;
    #[cfg(unix)]
    {
        let handle = File::open(folder).ok()?;
        handle.lock().ok()?;
        Some(handle)
    }
    #[cfg(not(unix))]
    {
        None
    }
}
