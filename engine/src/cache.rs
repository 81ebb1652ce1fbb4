//! Where node results live between evaluations: in memory (for `watch`) and on disk (between
//! `run`s), both keyed by execution key, both bounded, and neither ever evicting what the
//! graph's latest run produced.
//!
//! The disk cache is a folder (by default `.shellflow-cache/` beside the graph):
//! - `entries/<key>.entry`: one result (a value's canonical encoding, or a node error) after a
//!   header that repeats the key and gives the type, the payload's length and BLAKE3 hash, and
//!   the kind's summary of the value. The payload is hashed once, when the value is made and its
//!   entry written; a lookup then trusts the content-addressed name after a cheap check of the
//!   header and the file's size, so a cached rerun costs in proportion to the graph, not the
//!   data. Loading a value hashes its payload anyway (that is how a value gets its identity), so
//!   a payload changed on disk is caught when it is loaded. An entry that does not verify
//!   (truncated, garbled, another key, another type, undecodable) is deleted and recomputed,
//!   never trusted. [`DiskCache::verify`] reads and hashes everything, for the paranoid.
//! - `index/<definition id>`: the execution key a definition produced, so a fully cached rerun
//!   decides everything without loading a single value.
//! - `writes/<key>`: the files a result was saved to, each with its size, BLAKE3 hash and
//!   modification time ([`WrittenFile`], the record an artifact folder keeps), so a cached run
//!   checks a saved file with one `stat` instead of reading it back.
//! - `pins/<graph>.pin`: per graph file, the keys of its latest run.
//!
//! - `lock`: the folder's process lock (see below).
//!
//! At the end of a run ([`Cache::finish_run`]) the run's keys become its graph's pin, and the
//! least recently used entries (a hit touches the entry's mtime) that no pin names are evicted
//! while the folder is over its bound. What the latest run of a graph produced is never evicted,
//! so the bound is soft: [`Usage`] says when the pinned entries alone exceed it. A pin whose
//! graph file no longer exists is dropped. Writes go to a locked temporary file and are renamed
//! into place (see `atomic`); opening the folder sweeps the temporary files of writers that
//! died, never a live one's, so `run`, `watch`, `compare`, the Python package and other tools can
//! share one cache at the same time.
//!
//! **The process lock.** A run holds `lock` shared ([`Cache::hold_for_run`]) from its first
//! look-up to its last write, so any number of processes run against the folder at once. The
//! sweep on opening and the eviction after a run take it exclusively, without waiting: while
//! another process is in a run, they are skipped (the next opening or run does them), so no
//! entry a running process has looked up or just written is removed under it.
//!
//! The memory half is bounded by the encoded size of the values it holds (the caller's choice,
//! `--memory-cache-mb` on the command line), least recently used evicted first, again never the
//! latest run's values (nor, during a run, a value that run has used or made).
//!
//! This module does not decide what runs (see `run`) nor write saved files or artifact folders.

use std::collections::{HashMap, HashSet};
use std::fs::{File, TryLockError};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use crate::artifacts::{still_as_written, WrittenFile};
use crate::atomic::{sweep_stale_temp_files, write_atomically, write_atomically_with, Swept, STALE_AFTER};
use crate::kind::NodeError;
use crate::value::{DataType, Hash, Value};

/// The first bytes of an entry. A new entry layout gets a new magic, so that entries of an
/// older layout are recomputed rather than misread.
const MAGIC: &[u8; 8] = b"SFCACHE2";

/// Passes an encoding on to a file while hashing and counting it.
struct Tee<'a> {
    out: &'a mut dyn Write,
    hasher: blake3::Hasher,
    len: usize,
}

impl Write for Tee<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let n = self.out.write(bytes)?;
        self.hasher.update(&bytes[..n]);
        self.len += n;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}
/// The first bytes of a pin file.
const PIN_MAGIC: &[u8; 8] = b"SFPIN001";
/// A header longer than this is not one the engine wrote.
const MAX_HEADER_BYTES: usize = 64 << 20;
const ENTRY_SUFFIX: &str = ".entry";
const PIN_SUFFIX: &str = ".pin";

/// A kind's small description of one of its values (see `NodeKind::summary`), kept beside the
/// value so a report can show it without loading the value.
pub type Summary = Arc<serde_json::Value>;

/// The process lock's file in the cache folder.
pub const LOCK_FILE: &str = "lock";

/// A stored result without its value loaded.
#[derive(Clone, Debug, PartialEq)]
pub enum Head {
    Ok { type_name: String, output: Hash, summary: Option<Summary> },
    Err(NodeError),
}

/// What looking a key up found.
#[derive(Clone, Debug, PartialEq)]
pub enum Lookup {
    Hit(Head),
    /// Nothing is stored under the key (never was, or it was evicted).
    Missing,
    /// An entry was there but did not verify, or holds another type; it was deleted.
    Refused,
}

impl Lookup {
    pub fn hit(self) -> Option<Head> {
        match self {
            Lookup::Hit(head) => Some(head),
            Lookup::Missing | Lookup::Refused => None,
        }
    }
}

#[derive(Serialize, Deserialize)]
struct Header {
    key: String,
    #[serde(rename = "type")]
    type_name: String,
    ok: bool,
    output: Option<String>,
    len: u64,
    error: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    summary: Option<serde_json::Value>,
}

/// What `writes/<key>` records: every file a result was written to (`path` resolved), as it was
/// right after writing.
pub type WriteRecord = Vec<WrittenFile>;

/// Why a result could not be stored on disk. The run goes on without it; the node runs again
/// the next time.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("cannot encode the {type_name} value: {message}")]
    Encode { type_name: &'static str, message: String },
    #[error(
        "encoding the {type_name} value again gave other bytes than when it was made (its encoding is not deterministic: a bug in the type)"
    )]
    Unstable { type_name: &'static str },
    #[error("cannot write `{}`: {source}", .path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

/// How full one half of the cache is after a run, against its bound.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Fill {
    /// Bytes held: the encoded size of the values in memory, or the entry files on disk (on
    /// disk an upper estimate unless `pinned_bytes` is known: the folder is listed only when
    /// the estimate passes the bound).
    pub bytes: u64,
    pub limit: u64,
    /// Of `bytes`, what the latest runs hold (never evicted); measured when the bound was passed.
    pub pinned_bytes: Option<u64>,
    /// Entries evicted during and at the end of this run, and their bytes.
    pub evicted: usize,
    pub evicted_bytes: u64,
}

impl Fill {
    /// Whether the half holds more than its bound: the latest runs' results alone exceed it.
    pub fn exceeded(&self) -> bool {
        self.bytes > self.limit
    }
}

/// Both halves after a run.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Usage {
    pub memory: Fill,
    /// `None` without a disk cache (`--no-cache`).
    pub disk: Option<Fill>,
}

struct MemoryEntry {
    result: Result<Value, NodeError>,
    summary: Option<Summary>,
    last_used: u64,
}

impl MemoryEntry {
    fn bytes(&self) -> usize {
        self.result.as_ref().map(|v| v.encoded_len()).unwrap_or(0)
    }
}

#[derive(Default)]
struct Memory {
    entries: HashMap<Hash, MemoryEntry>,
    definitions: HashMap<Hash, Hash>,
    writes: HashMap<Hash, WriteRecord>,
    bytes: usize,
    clock: u64,
    /// The keys of the latest finished run: kept past the bound until the next run finishes.
    latest: HashSet<Hash>,
    /// The keys the run in progress looked up, loaded or stored: kept while it runs.
    running: HashSet<Hash>,
    /// Entries and bytes evicted since the last run finished (reported by the next finish).
    evicted_in_run: (usize, u64),
}

/// Which keys a memory eviction keeps.
#[derive(Clone, Copy)]
enum Protected {
    /// Between runs: the latest run's.
    Latest,
    /// During a run: what it used or made so far.
    Running,
}

impl Memory {
    fn tick(&mut self) -> u64 {
        self.clock += 1;
        self.clock
    }

    /// Evicts least recently used values that `protected` does not hold until the values fit
    /// `limit` (errors are tiny and stay). Returns the entries and bytes evicted.
    fn evict(&mut self, limit: usize, protected: Protected) -> (usize, u64) {
        if self.bytes <= limit {
            return (0, 0);
        }
        let keep = match protected {
            Protected::Latest => &self.latest,
            Protected::Running => &self.running,
        };
        let mut candidates: Vec<(u64, Hash)> = self
            .entries
            .iter()
            .filter(|(key, entry)| entry.result.is_ok() && !keep.contains(*key))
            .map(|(key, entry)| (entry.last_used, *key))
            .collect();
        candidates.sort_unstable();
        let (mut evicted, mut evicted_bytes) = (0, 0u64);
        for (_, key) in candidates {
            if self.bytes <= limit {
                break;
            }
            let entry = self.entries.remove(&key).expect("a candidate is an entry");
            self.bytes -= entry.bytes();
            evicted += 1;
            evicted_bytes += entry.bytes() as u64;
        }
        (evicted, evicted_bytes)
    }

    fn bytes_of(&self, keys: &HashSet<Hash>) -> u64 {
        keys.iter().filter_map(|k| self.entries.get(k)).map(|e| e.bytes() as u64).sum()
    }
}

/// The two-level cache the scheduler talks to.
pub struct Cache {
    memory: Mutex<Memory>,
    memory_limit: usize,
    disk: Option<DiskCache>,
}

impl Cache {
    /// A cache in memory only (`--no-cache` still gets one: within a run every node runs once).
    pub fn in_memory(limit_bytes: usize) -> Cache {
        Cache { memory: Mutex::new(Memory::default()), memory_limit: limit_bytes, disk: None }
    }

    pub fn with_disk(limit_bytes: usize, disk: DiskCache) -> Cache {
        Cache { memory: Mutex::new(Memory::default()), memory_limit: limit_bytes, disk: Some(disk) }
    }

    pub fn disk(&self) -> Option<&DiskCache> {
        self.disk.as_ref()
    }

    /// Holds the disk folder's process lock shared until the guard is dropped: a run does, so
    /// that no other process sweeps or evicts the folder meanwhile. `None` without a disk cache
    /// (or where the folder cannot be locked).
    pub fn hold_for_run(&self) -> Option<FolderLock> {
        self.disk.as_ref().and_then(DiskCache::hold_shared)
    }

    pub fn key_for_definition(&self, definition: Hash) -> Option<Hash> {
        if let Some(key) = self.memory.lock().unwrap().definitions.get(&definition) {
            return Some(*key);
        }
        self.disk.as_ref().and_then(|d| d.key_for_definition(definition))
    }

    pub fn record_definition(&self, definition: Hash, key: Hash) {
        self.memory.lock().unwrap().definitions.insert(definition, key);
        if let Some(disk) = &self.disk {
            disk.record_definition(definition, key);
        }
    }

    /// Looks a key up without loading its value. `expected` is the producing kind's output type;
    /// a stored entry of another type is stale.
    pub fn lookup(&self, key: Hash, expected: &str) -> Lookup {
        {
            let mut memory = self.memory.lock().unwrap();
            let clock = memory.tick();
            if let Some(entry) = memory.entries.get_mut(&key) {
                entry.last_used = clock;
                let head = match &entry.result {
                    Ok(value) => Head::Ok {
                        type_name: value.type_name().to_string(),
                        output: value.hash(),
                        summary: entry.summary.clone(),
                    },
                    Err(err) => Head::Err(err.clone()),
                };
                memory.running.insert(key);
                return Lookup::Hit(head);
            }
        }
        let Some(disk) = &self.disk else { return Lookup::Missing };
        match disk.head(key) {
            Lookup::Hit(Head::Ok { type_name, .. }) if type_name != expected => {
                disk.remove(key);
                Lookup::Refused
            }
            found => found,
        }
    }

    /// [`Cache::lookup`]'s hit, if any.
    pub fn head(&self, key: Hash, expected: &str) -> Option<Head> {
        self.lookup(key, expected).hit()
    }

    /// The value stored under `key`, loading (and verifying) it from disk when needed.
    pub fn load(&self, key: Hash, ty: DataType) -> Option<Value> {
        {
            let mut memory = self.memory.lock().unwrap();
            let clock = memory.tick();
            if let Some(entry) = memory.entries.get_mut(&key) {
                if let Ok(value) = &entry.result {
                    entry.last_used = clock;
                    let value = value.clone();
                    memory.running.insert(key);
                    return Some(value);
                }
            }
        }
        let (value, summary) = self.disk.as_ref()?.load(key, ty)?;
        self.insert_memory(key, Ok(value.clone()), summary.map(Arc::new));
        Some(value)
    }

    /// Stores a fresh result with its kind's summary. Returns the result, and why it could not
    /// be stored on disk, if it could not.
    pub fn store(
        &self,
        key: Hash,
        result: Result<Value, NodeError>,
        summary: Option<Summary>,
    ) -> (Result<Value, NodeError>, Option<StoreError>) {
        let problem = self.disk.as_ref().and_then(|disk| disk.store(key, &result, summary.as_deref()).err());
        self.insert_memory(key, result.clone(), summary);
        (result, problem)
    }

    fn insert_memory(&self, key: Hash, result: Result<Value, NodeError>, summary: Option<Summary>) {
        let mut memory = self.memory.lock().unwrap();
        let last_used = memory.tick();
        let entry = MemoryEntry { result, summary, last_used };
        memory.bytes += entry.bytes();
        if let Some(old) = memory.entries.insert(key, entry) {
            memory.bytes -= old.bytes();
        }
        memory.running.insert(key);
        let (evicted, evicted_bytes) = memory.evict(self.memory_limit, Protected::Running);
        memory.evicted_in_run.0 += evicted;
        memory.evicted_in_run.1 += evicted_bytes;
    }

    /// Drops the value stored under `key` from memory (its disk entry, and an error, stay):
    /// the run in progress needs it no more and nothing after the run will.
    pub fn forget_value(&self, key: Hash) {
        let mut memory = self.memory.lock().unwrap();
        memory.running.remove(&key);
        if memory.entries.get(&key).is_some_and(|entry| entry.result.is_ok()) {
            let entry = memory.entries.remove(&key).expect("just seen");
            memory.bytes -= entry.bytes();
        }
    }

    /// Ends a run of the graph at `graph_path` whose results are `keys`: they become the graph's
    /// latest run, which neither half evicts (memory: until the next run finishes; disk: until
    /// the graph's next run, or until its file is gone), and both halves are brought within
    /// their bounds as far as the rest allows.
    pub fn finish_run(&self, graph_path: &Path, keys: &[Hash]) -> Usage {
        let memory = {
            let mut memory = self.memory.lock().unwrap();
            memory.latest = keys.iter().copied().collect();
            memory.running.clear();
            let (evicted, evicted_bytes) = memory.evict(self.memory_limit, Protected::Latest);
            let (in_run, in_run_bytes) = std::mem::take(&mut memory.evicted_in_run);
            Fill {
                bytes: memory.bytes as u64,
                limit: self.memory_limit as u64,
                pinned_bytes: Some(memory.bytes_of(&memory.latest)),
                evicted: evicted + in_run,
                evicted_bytes: evicted_bytes + in_run_bytes,
            }
        };
        let disk = self.disk.as_ref().map(|disk| {
            disk.pin(graph_path, keys);
            disk.evict(graph_path, keys)
        });
        Usage { memory, disk }
    }

    /// The bound of the memory half, in bytes of encoded values.
    pub fn memory_limit(&self) -> usize {
        self.memory_limit
    }

    /// Bytes of values held in memory.
    pub fn memory_bytes(&self) -> usize {
        self.memory.lock().unwrap().bytes
    }

    pub fn writes(&self, key: Hash) -> Option<WriteRecord> {
        if let Some(record) = self.memory.lock().unwrap().writes.get(&key) {
            return Some(record.clone());
        }
        self.disk.as_ref().and_then(|d| d.writes(key))
    }

    pub fn record_writes(&self, key: Hash, record: WriteRecord) {
        if let Some(disk) = &self.disk {
            disk.record_writes(key, &record);
        }
        self.memory.lock().unwrap().writes.insert(key, record);
    }
}

/// Why an entry file was not used: not there, or there but not verifying.
enum EntryProblem {
    Missing,
    Bad,
}

/// What [`DiskCache::verify`] found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Verification {
    /// Entries read and hashed in full, and their bytes.
    pub entries: usize,
    pub bytes: u64,
    /// Entries that did not verify (deleted), with the reason.
    pub removed: Vec<(PathBuf, String)>,
    /// Saved files that writes records vouch for by size and modification time, read back.
    pub files: usize,
    /// Writes records deleted (their file's content is not the recorded one, or the record does
    /// not parse), with the reason; the next run of their node writes the file again.
    pub records_removed: Vec<(PathBuf, String)>,
}

/// A hold on a cache folder's process lock (shared or exclusive), released when dropped, and by
/// the operating system when the process dies.
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
}

/// The on-disk half of the cache.
pub struct DiskCache {
    root: PathBuf,
    limit_bytes: u64,
    /// The dead writers' temporary files removed when the folder was opened.
    swept: Swept,
    /// Bytes of entries as last listed plus what was written since (an upper bound), so a run
    /// lists the folder only when it may have outgrown its bound. `None` until the first listing.
    size_estimate: Mutex<Option<u64>>,
}

impl DiskCache {
    /// The conventional cache folder of a graph file.
    pub fn folder_for(graph_path: &Path) -> PathBuf {
        graph_path.parent().unwrap_or(Path::new(".")).join(".shellflow-cache")
    }

    /// Opens (creating) the folder and sweeps the temporary files that writers which died
    /// mid-write left in it (unless another process is in a run on it: module docs).
    pub fn open(root: PathBuf, limit_bytes: u64) -> std::io::Result<DiskCache> {
        for sub in ["entries", "index", "writes", "pins"] {
            std::fs::create_dir_all(root.join(sub))?;
        }
        let mut cache = DiskCache { root, limit_bytes, swept: Swept::default(), size_estimate: Mutex::new(None) };
        if let Some(_alone) = cache.try_hold_exclusive() {
            for sub in ["entries", "index", "writes", "pins"] {
                cache.swept.add(sweep_stale_temp_files(&cache.root.join(sub), STALE_AFTER));
            }
        }
        Ok(cache)
    }

    fn lock_file(&self) -> Option<File> {
        File::options().read(true).write(true).create(true).truncate(false).open(self.root.join(LOCK_FILE)).ok()
    }

    /// The process lock, shared: waits while another process sweeps or evicts (moments).
    pub fn hold_shared(&self) -> Option<FolderLock> {
        let file = self.lock_file()?;
        file.lock_shared().ok()?;
        Some(FolderLock { _file: file })
    }

    /// The process lock, exclusive, when no other holder has it now; `None` otherwise.
    pub fn try_hold_exclusive(&self) -> Option<FolderLock> {
        let file = self.lock_file()?;
        match file.try_lock() {
            Ok(()) => Some(FolderLock { _file: file }),
            Err(TryLockError::WouldBlock) | Err(TryLockError::Error(_)) => None,
        }
    }

    /// What opening the folder swept.
    pub fn swept(&self) -> &Swept {
        &self.swept
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The bound, in bytes of entry files.
    pub fn limit(&self) -> u64 {
        self.limit_bytes
    }

    fn entry_path(&self, key: Hash) -> PathBuf {
        self.root.join("entries").join(format!("{}{ENTRY_SUFFIX}", key.to_hex()))
    }

    fn writes_path(&self, key: Hash) -> PathBuf {
        self.root.join("writes").join(key.to_hex())
    }

    fn key_for_definition(&self, definition: Hash) -> Option<Hash> {
        let text = std::fs::read_to_string(self.root.join("index").join(definition.to_hex())).ok()?;
        Hash::from_hex(&text)
    }

    fn record_definition(&self, definition: Hash, key: Hash) {
        let path = self.root.join("index").join(definition.to_hex());
        let _ = write_atomically(&path, key.to_hex().as_bytes());
    }

    fn writes(&self, key: Hash) -> Option<WriteRecord> {
        let text = std::fs::read(self.writes_path(key)).ok()?;
        serde_json::from_slice(&text).ok()
    }

    fn record_writes(&self, key: Hash, record: &WriteRecord) {
        if let Ok(text) = serde_json::to_vec(record) {
            let _ = write_atomically(&self.writes_path(key), &text);
        }
    }

    /// Opens the entry of `key` and checks its header and size, without reading the payload.
    fn open_entry(&self, key: Hash) -> Result<(File, Header), EntryProblem> {
        let mut file = match File::open(self.entry_path(key)) {
            Ok(file) => file,
            Err(err) if err.kind() == std::io::ErrorKind::NotFound => return Err(EntryProblem::Missing),
            Err(_) => return Err(EntryProblem::Bad),
        };
        let header = read_header(&mut file, key).map_err(|_| EntryProblem::Bad)?;
        Ok((file, header))
    }

    /// The entry's header, checked (key, size) but its payload not read; touches the entry, so
    /// eviction sees it as recently used. A bad entry is deleted.
    pub fn head(&self, key: Hash) -> Lookup {
        let header = match self.open_entry(key) {
            Ok((_, header)) => header,
            Err(EntryProblem::Missing) => return Lookup::Missing,
            Err(EntryProblem::Bad) => {
                self.remove(key);
                return Lookup::Refused;
            }
        };
        let head = if header.ok {
            match header.output.as_deref().and_then(Hash::from_hex) {
                Some(output) => Head::Ok { type_name: header.type_name, output, summary: header.summary.map(Arc::new) },
                None => {
                    self.remove(key);
                    return Lookup::Refused;
                }
            }
        } else {
            Head::Err(NodeError::new(header.error.unwrap_or_default()))
        };
        let _ = filetime::set_file_mtime(self.entry_path(key), filetime::FileTime::now());
        Lookup::Hit(head)
    }

    /// Loads a value and its summary, verifying the payload against the header's hash (which
    /// decoding computes anyway); a bad entry is removed and `None` returned.
    pub fn load(&self, key: Hash, ty: DataType) -> Option<(Value, Option<serde_json::Value>)> {
        let loaded = self.open_entry(key).ok().and_then(|(mut file, header)| {
            if !header.ok || header.type_name != ty.name {
                return None;
            }
            let expected = header.output.as_deref().and_then(Hash::from_hex)?;
            let mut payload = Vec::with_capacity(usize::try_from(header.len).ok()?);
            file.read_to_end(&mut payload).ok()?;
            let value = ty.decode(&payload).ok()?;
            (value.hash() == expected).then_some((value, header.summary))
        });
        if loaded.is_none() {
            self.remove(key);
        }
        loaded
    }

    /// Writes the entry of `key`, the value encoded again as it streams into the file: those
    /// bytes must hash to the value's identity, which is the entry's one verification, after
    /// which its name and header are trusted.
    pub fn store(
        &self,
        key: Hash,
        result: &Result<Value, NodeError>,
        summary: Option<&serde_json::Value>,
    ) -> Result<(), StoreError> {
        let header = match result {
            Ok(value) => Header {
                key: key.to_hex(),
                type_name: value.type_name().to_string(),
                ok: true,
                output: Some(value.hash().to_hex()),
                len: value.encoded_len() as u64,
                error: None,
                summary: summary.cloned(),
            },
            Err(err) => Header {
                key: key.to_hex(),
                type_name: String::new(),
                ok: false,
                output: None,
                len: 0,
                error: Some(err.message.clone()),
                summary: None,
            },
        };
        let header_bytes = serde_json::to_vec(&header).expect("a header serializes");
        let header_len = (header_bytes.len() as u32).to_le_bytes();
        let path = self.entry_path(key);
        // The payload is encoded again as it is written, and must hash to the value's identity:
        // that is the entry's one verification, after which its name and header are trusted.
        let mut problem: Option<StoreError> = None;
        let written = write_atomically_with(&path, |file| {
            file.write_all(MAGIC)?;
            file.write_all(&header_len)?;
            file.write_all(&header_bytes)?;
            let Ok(value) = result else { return Ok(()) };
            let type_name = value.type_name();
            let mut tee = Tee { out: file, hasher: blake3::Hasher::new(), len: 0 };
            if let Err(message) = value.encode_to(&mut tee) {
                problem = Some(StoreError::Encode { type_name, message });
            } else if Hash::from_hasher(&tee.hasher) != value.hash() || tee.len != value.encoded_len() {
                problem = Some(StoreError::Unstable { type_name });
            }
            match problem {
                Some(_) => Err(std::io::Error::other("not stored")),
                None => Ok(()),
            }
        });
        if let Some(problem) = problem {
            return Err(problem);
        }
        written.map_err(|source| StoreError::Write { path, source })?;
        let payload_len = header.len as usize;
        if let Some(size) = self.size_estimate.lock().unwrap().as_mut() {
            *size += (12 + header_bytes.len() + payload_len) as u64;
        }
        Ok(())
    }

    pub fn remove(&self, key: Hash) {
        let _ = std::fs::remove_file(self.entry_path(key));
    }

    /// Total bytes of entries.
    pub fn size(&self) -> u64 {
        self.entries().iter().map(|e| e.len).sum()
    }

    fn entries(&self) -> Vec<EntryFile> {
        let Ok(dir) = std::fs::read_dir(self.root.join("entries")) else { return Vec::new() };
        dir.filter_map(|e| e.ok())
            .filter_map(|e| {
                let name = e.file_name();
                let key = Hash::from_hex(name.to_str()?.strip_suffix(ENTRY_SUFFIX)?)?;
                let meta = e.metadata().ok()?;
                meta.is_file().then(|| EntryFile {
                    key,
                    path: e.path(),
                    len: meta.len(),
                    modified: meta.modified().unwrap_or(SystemTime::UNIX_EPOCH),
                })
            })
            .collect()
    }

    fn pin_path(&self, graph: &Path) -> PathBuf {
        let name = Hash::of_bytes(graph.as_os_str().as_encoded_bytes()).to_hex();
        self.root.join("pins").join(format!("{}{PIN_SUFFIX}", &name[..32]))
    }

    /// Records `keys` as the latest run of the graph at `graph_path`.
    fn pin(&self, graph_path: &Path, keys: &[Hash]) {
        let graph = pin_name(graph_path);
        let path_bytes = graph.as_os_str().as_encoded_bytes();
        let mut bytes = Vec::with_capacity(12 + path_bytes.len() + 32 * keys.len());
        bytes.extend_from_slice(PIN_MAGIC);
        bytes.extend_from_slice(&(path_bytes.len() as u32).to_le_bytes());
        bytes.extend_from_slice(path_bytes);
        for key in keys {
            bytes.extend_from_slice(&key.0);
        }
        let _ = write_atomically(&self.pin_path(&graph), &bytes);
    }

    /// Every key a pin names: the latest run of `graph_path` (`current`) and of every other graph
    /// whose file still exists. Pins of graphs that are gone, and unreadable pins, are deleted.
    fn pinned(&self, graph_path: &Path, current: &[Hash]) -> HashSet<Hash> {
        let mut keys: HashSet<Hash> = current.iter().copied().collect();
        let own = self.pin_path(&pin_name(graph_path));
        let Ok(dir) = std::fs::read_dir(self.root.join("pins")) else { return keys };
        for entry in dir.flatten() {
            let path = entry.path();
            if path == own || !path.to_string_lossy().ends_with(PIN_SUFFIX) {
                continue;
            }
            match std::fs::read(&path).ok().and_then(|bytes| parse_pin(&bytes)) {
                Some((graph, pinned)) if graph.is_file() => keys.extend(pinned),
                _ => {
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
        keys
    }

    /// Deletes least recently used entries that no pin names until the folder is within its
    /// bound (see the module docs). Lists the folder only on the first call and when the
    /// running estimate passes the bound. Does nothing while another process holds the folder
    /// for a run (module docs).
    fn evict(&self, graph_path: &Path, current: &[Hash]) -> Fill {
        let mut estimate = self.size_estimate.lock().unwrap();
        let mut fill = Fill { limit: self.limit_bytes, ..Fill::default() };
        if let Some(size) = estimate.filter(|size| *size <= self.limit_bytes) {
            fill.bytes = size;
            return fill;
        }
        let Some(_alone) = self.try_hold_exclusive() else {
            fill.bytes = estimate.unwrap_or(0);
            return fill;
        };
        let mut entries = self.entries();
        fill.bytes = entries.iter().map(|e| e.len).sum();
        *estimate = Some(fill.bytes);
        if fill.bytes <= self.limit_bytes {
            return fill;
        }
        let pinned = self.pinned(graph_path, current);
        fill.pinned_bytes = Some(entries.iter().filter(|e| pinned.contains(&e.key)).map(|e| e.len).sum());
        entries.retain(|e| !pinned.contains(&e.key));
        entries.sort_by_key(|e| e.modified);
        for entry in entries {
            if fill.bytes <= self.limit_bytes {
                break;
            }
            if std::fs::remove_file(&entry.path).is_ok() {
                let _ = std::fs::remove_file(self.writes_path(entry.key));
                fill.bytes -= entry.len;
                fill.evicted += 1;
                fill.evicted_bytes += entry.len;
            }
        }
        *estimate = Some(fill.bytes);
        fill
    }

    /// Reads and hashes every entry in full (a hit checks only header and size) and reads back
    /// every saved file a writes record vouches for by its size and modification time. Entries
    /// that do not verify are deleted, and so are records whose file has other content, so
    /// nothing trusts either again.
    pub fn verify(&self) -> Verification {
        let mut found = Verification::default();
        for entry in self.entries() {
            found.entries += 1;
            found.bytes += entry.len;
            if let Err(reason) = verify_entry(&entry.path, entry.key) {
                let _ = std::fs::remove_file(&entry.path);
                found.removed.push((entry.path, reason));
            }
        }
        let Ok(dir) = std::fs::read_dir(self.root.join("writes")) else { return found };
        for record_file in dir.flatten().map(|e| e.path()) {
            if Hash::from_hex(&record_file.file_name().unwrap_or_default().to_string_lossy()).is_none() {
                continue; // a temporary file, or nothing of ours
            }
            let problem = match std::fs::read(&record_file)
                .ok()
                .and_then(|t| serde_json::from_slice::<WriteRecord>(&t).ok())
            {
                None => Some("the record does not parse".to_string()),
                Some(record) => record.iter().find_map(|file| {
                    let path = Path::new(&file.path);
                    if !still_as_written(path, file) {
                        return None; // not trusted without reading it anyway
                    }
                    found.files += 1;
                    let same = std::fs::read(path).is_ok_and(|bytes| Hash::of_bytes(&bytes).to_hex() == file.blake3);
                    (!same).then(|| format!("`{}` has the size and time recorded but other content", path.display()))
                }),
            };
            if let Some(reason) = problem {
                let _ = std::fs::remove_file(&record_file);
                found.records_removed.push((record_file, reason));
            }
        }
        found
    }
}

struct EntryFile {
    key: Hash,
    path: PathBuf,
    len: u64,
    modified: SystemTime,
}

/// The graph path a pin is kept under: canonical when the file exists.
fn pin_name(graph_path: &Path) -> PathBuf {
    graph_path.canonicalize().unwrap_or_else(|_| graph_path.to_path_buf())
}

fn parse_pin(bytes: &[u8]) -> Option<(PathBuf, Vec<Hash>)> {
    if bytes.get(..8)? != PIN_MAGIC {
        return None;
    }
    let len = u32::from_le_bytes(bytes.get(8..12)?.try_into().ok()?) as usize;
    let path = std::str::from_utf8(bytes.get(12..12 + len)?).ok()?;
    let keys = bytes.get(12 + len..)?;
    if keys.len() % 32 != 0 {
        return None;
    }
    let keys = keys.chunks_exact(32).map(|k| Hash(k.try_into().expect("32 bytes"))).collect();
    Some((PathBuf::from(path), keys))
}

/// Reads and checks an entry's header from the start of `file`: the magic, a header of sane
/// length that parses, names `key`, and promises exactly the payload the file holds.
fn read_header(file: &mut File, key: Hash) -> Result<Header, String> {
    let file_len = file.metadata().map_err(|e| format!("cannot be read: {e}"))?.len();
    let mut prefix = [0u8; 12];
    file.read_exact(&mut prefix).map_err(|_| "is shorter than a header".to_string())?;
    if &prefix[..8] != MAGIC {
        return Err("is not a cache entry of this layout".into());
    }
    let header_len = u32::from_le_bytes(prefix[8..12].try_into().expect("4 bytes")) as usize;
    let payload_start = 12 + header_len as u64;
    if header_len > MAX_HEADER_BYTES || payload_start > file_len {
        return Err(format!("announces a header of {header_len} bytes in a file of {file_len}"));
    }
    let mut header = vec![0u8; header_len];
    file.read_exact(&mut header).map_err(|e| format!("header cannot be read: {e}"))?;
    let header: Header = serde_json::from_slice(&header).map_err(|e| format!("header does not parse: {e}"))?;
    if header.key != key.to_hex() {
        return Err(format!("is named {} but its header says {}", key.to_hex(), header.key));
    }
    if file_len - payload_start != header.len {
        return Err(format!("holds {} bytes of payload, its header says {}", file_len - payload_start, header.len));
    }
    Ok(header)
}

/// The whole check of one entry: header, size and the payload's hash.
fn verify_entry(path: &Path, key: Hash) -> Result<(), String> {
    let mut file = File::open(path).map_err(|e| format!("cannot be opened: {e}"))?;
    let header = read_header(&mut file, key)?;
    if !header.ok {
        return Ok(());
    }
    let expected = header.output.as_deref().and_then(Hash::from_hex).ok_or("its header has no output hash")?;
    let mut hasher = blake3::Hasher::new();
    hasher.update_reader(&mut file).map_err(|e| format!("payload cannot be read: {e}"))?;
    if Hash(*hasher.finalize().as_bytes()) != expected {
        return Err("its payload does not hash to the value its header names".into());
    }
    Ok(())
}
