//! Where node results live between evaluations: in memory (for `watch`) and on disk (between
//! `run`s), both bounded, both keyed by execution key.
//!
//! The disk cache is a folder (by default `.shellflow-cache/` beside the graph):
//! - `entries/<key>.entry`: one result (a value's canonical encoding, or a node error), with a
//!   header that repeats the key, the type and the payload's BLAKE3 hash. An entry that does not
//!   verify (truncated, edited, another key, another type, undecodable) is deleted and treated
//!   as missing: it is recomputed, never trusted.
//! - `index/<definition id>`: the execution key a definition produced, so a fully cached rerun
//!   decides everything without loading a single value.
//! - `writes/<key>`: hashes of the files a result was saved to, so unchanged saves are skipped
//!   without rendering them again.
//!
//! - `lock`: the folder's process lock (see below).
//!
//! Entries are evicted least recently used first (a hit touches the file's mtime) when the
//! folder grows past its bound. Writes go to a locked temporary file and are renamed into place
//! (see `atomic`); opening the folder sweeps the temporary files of writers that died, never a
//! live one's, so `run`, `watch`, `compare`, the Python package and other tools can share one
//! cache at the same time.
//!
//! **The process lock.** A run holds `lock` shared ([`Cache::hold_for_run`]) from its first
//! look-up to its last write, so any number of processes run against the folder at once. The
//! sweep on opening and the eviction after a run take it exclusively, without waiting: while
//! another process is in a run, they are skipped (the next opening or run does them), so no
//! entry a running process has looked up or just written is removed under it.
//!
//! The memory half is bounded by the encoded size of the values it holds (the caller's choice,
//! `--memory-cache-mb` on the command line), least recently used evicted first.

use std::collections::HashMap;
use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use crate::atomic::{sweep_stale_temp_files, write_atomically, Swept, STALE_AFTER};
use crate::kind::NodeError;
use crate::value::{DataType, Hash, Value};

const MAGIC: &[u8; 8] = b"SFCACHE1";

/// The process lock's file in the cache folder.
pub const LOCK_FILE: &str = "lock";

/// A stored result without its value loaded.
#[derive(Clone, Debug, PartialEq)]
pub enum Head {
    Ok { type_name: String, output: Hash },
    Err(NodeError),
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
}

/// What `writes/<key>` records: file path (as resolved) → content hash.
pub type WriteRecord = Vec<(PathBuf, Hash)>;

struct MemoryEntry {
    result: Result<Value, NodeError>,
    last_used: u64,
}

#[derive(Default)]
struct Memory {
    entries: HashMap<Hash, MemoryEntry>,
    definitions: HashMap<Hash, Hash>,
    writes: HashMap<Hash, WriteRecord>,
    bytes: usize,
    clock: u64,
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
    pub fn head(&self, key: Hash, expected: &str) -> Option<Head> {
        {
            let mut memory = self.memory.lock().unwrap();
            memory.clock += 1;
            let clock = memory.clock;
            if let Some(entry) = memory.entries.get_mut(&key) {
                entry.last_used = clock;
                return Some(match &entry.result {
                    Ok(value) => Head::Ok { type_name: value.type_name().to_string(), output: value.hash() },
                    Err(err) => Head::Err(err.clone()),
                });
            }
        }
        let head = self.disk.as_ref()?.head(key)?;
        match &head {
            Head::Ok { type_name, .. } if type_name != expected => {
                self.disk.as_ref()?.remove(key);
                None
            }
            _ => Some(head),
        }
    }

    /// The value stored under `key`, loading (and verifying) it from disk when needed.
    pub fn load(&self, key: Hash, ty: DataType) -> Option<Value> {
        if let Some(entry) = self.memory.lock().unwrap().entries.get(&key) {
            if let Ok(value) = &entry.result {
                return Some(value.clone());
            }
        }
        let value = self.disk.as_ref()?.load(key, ty)?;
        self.insert_memory(key, Ok(value.clone()));
        Some(value)
    }

    /// Stores a fresh result; returns it without the encoding the value carried (the memory
    /// copy should not hold its bytes twice).
    pub fn store(&self, key: Hash, result: Result<Value, NodeError>) -> Result<Value, NodeError> {
        if let Some(disk) = &self.disk {
            disk.store(key, &result);
        }
        let slim = result.map(|v| v.without_encoding());
        self.insert_memory(key, slim.clone());
        slim
    }

    fn insert_memory(&self, key: Hash, result: Result<Value, NodeError>) {
        let mut memory = self.memory.lock().unwrap();
        memory.clock += 1;
        let clock = memory.clock;
        let size = result.as_ref().map(|v| v.encoded_len()).unwrap_or(0);
        if let Some(old) = memory.entries.insert(key, MemoryEntry { result, last_used: clock }) {
            memory.bytes -= old.result.as_ref().map(|v| v.encoded_len()).unwrap_or(0);
        }
        memory.bytes += size;
        // Evict least recently used values past the bound (errors are tiny and stay).
        while memory.bytes > self.memory_limit {
            let victim = memory
                .entries
                .iter()
                .filter(|(k, e)| **k != key && e.result.is_ok())
                .min_by_key(|(_, e)| e.last_used)
                .map(|(k, _)| *k);
            let Some(victim) = victim else { break };
            let old = memory.entries.remove(&victim).expect("victim exists");
            memory.bytes -= old.result.as_ref().map(|v| v.encoded_len()).unwrap_or(0);
        }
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

    /// Applies the disk bound; returns how many entries were evicted (none while another
    /// process holds the folder for a run).
    pub fn evict(&self) -> usize {
        self.disk.as_ref().map(DiskCache::evict).unwrap_or(0)
    }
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
    /// Bytes of entries as last scanned plus what was written since (an upper bound), so a run
    /// lists the folder only when it may have outgrown its bound. `None` until the first scan.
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
        for sub in ["entries", "index", "writes"] {
            std::fs::create_dir_all(root.join(sub))?;
        }
        let mut cache = DiskCache { root, limit_bytes, swept: Swept::default(), size_estimate: Mutex::new(None) };
        if let Some(_alone) = cache.try_hold_exclusive() {
            for sub in ["entries", "index", "writes"] {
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

    fn entry_path(&self, key: Hash) -> PathBuf {
        self.root.join("entries").join(format!("{}.entry", key.to_hex()))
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
        let text = std::fs::read_to_string(self.root.join("writes").join(key.to_hex())).ok()?;
        let rows: Vec<(PathBuf, String)> = serde_json::from_str(&text).ok()?;
        rows.into_iter().map(|(path, hash)| Hash::from_hex(&hash).map(|h| (path, h))).collect()
    }

    fn record_writes(&self, key: Hash, record: &WriteRecord) {
        let rows: Vec<(&PathBuf, String)> = record.iter().map(|(p, h)| (p, h.to_hex())).collect();
        if let Ok(text) = serde_json::to_string(&rows) {
            let _ = write_atomically(&self.root.join("writes").join(key.to_hex()), text.as_bytes());
        }
    }

    fn read_header(&self, key: Hash) -> Option<(Header, Vec<u8>)> {
        let bytes = std::fs::read(self.entry_path(key)).ok()?;
        let parsed = parse_entry(&bytes);
        match parsed {
            Some((header, payload_start)) if header.key == key.to_hex() => {
                let payload = bytes[payload_start..].to_vec();
                Some((header, payload))
            }
            _ => {
                self.remove(key);
                None
            }
        }
    }

    /// Reads and verifies an entry's header and payload hash, and touches it.
    pub fn head(&self, key: Hash) -> Option<Head> {
        let (header, payload) = self.read_header(key)?;
        let head = if header.ok {
            let output = header.output.as_deref().and_then(Hash::from_hex);
            match output {
                Some(output) if payload.len() as u64 == header.len && Hash::of_bytes(&payload) == output => {
                    Head::Ok { type_name: header.type_name, output }
                }
                _ => {
                    self.remove(key);
                    return None;
                }
            }
        } else {
            Head::Err(NodeError::new(header.error.unwrap_or_default()))
        };
        let _ = filetime::set_file_mtime(self.entry_path(key), filetime::FileTime::now());
        Some(head)
    }

    /// Loads a value, verifying it; a bad entry is removed and `None` returned.
    pub fn load(&self, key: Hash, ty: DataType) -> Option<Value> {
        let (header, payload) = self.read_header(key)?;
        let ok = header.ok
            && header.type_name == ty.name
            && header.output.as_deref().and_then(Hash::from_hex) == Some(Hash::of_bytes(&payload));
        if !ok {
            self.remove(key);
            return None;
        }
        match ty.decode(&payload) {
            Ok(value) => Some(value),
            Err(_) => {
                self.remove(key);
                None
            }
        }
    }

    pub fn store(&self, key: Hash, result: &Result<Value, NodeError>) {
        let (header, payload) = match result {
            Ok(value) => match value.encode() {
                Ok(bytes) => (
                    Header {
                        key: key.to_hex(),
                        type_name: value.type_name().to_string(),
                        ok: true,
                        // The value's identity is the hash of exactly these bytes.
                        output: Some(value.hash().to_hex()),
                        len: bytes.len() as u64,
                        error: None,
                    },
                    bytes,
                ),
                Err(_) => return,
            },
            Err(err) => (
                Header {
                    key: key.to_hex(),
                    type_name: String::new(),
                    ok: false,
                    output: None,
                    len: 0,
                    error: Some(err.message.clone()),
                },
                std::borrow::Cow::Borrowed(&[][..]),
            ),
        };
        let Ok(header_bytes) = serde_json::to_vec(&header) else { return };
        let mut bytes = Vec::with_capacity(12 + header_bytes.len() + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&(header_bytes.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&header_bytes);
        bytes.extend_from_slice(&payload);
        if write_atomically(&self.entry_path(key), &bytes).is_ok() {
            if let Some(size) = self.size_estimate.lock().unwrap().as_mut() {
                *size += bytes.len() as u64;
            }
        }
    }

    pub fn remove(&self, key: Hash) {
        let _ = std::fs::remove_file(self.entry_path(key));
    }

    /// Total bytes of entries.
    pub fn size(&self) -> u64 {
        self.entries().iter().map(|(_, len, _)| len).sum()
    }

    fn entries(&self) -> Vec<(PathBuf, u64, SystemTime)> {
        let Ok(dir) = std::fs::read_dir(self.root.join("entries")) else { return Vec::new() };
        dir.filter_map(|e| e.ok())
            .filter_map(|e| {
                let meta = e.metadata().ok()?;
                meta.is_file().then(|| (e.path(), meta.len(), meta.modified().unwrap_or(SystemTime::UNIX_EPOCH)))
            })
            .collect()
    }

    /// Deletes least recently used entries until the folder is within its bound. Lists the
    /// folder only on the first call and when the running estimate passes the bound. Does
    /// nothing while another process holds the folder for a run (module docs).
    pub fn evict(&self) -> usize {
        let mut estimate = self.size_estimate.lock().unwrap();
        if estimate.is_some_and(|size| size <= self.limit_bytes) {
            return 0;
        }
        let Some(_alone) = self.try_hold_exclusive() else { return 0 };
        let mut entries = self.entries();
        let mut total: u64 = entries.iter().map(|(_, len, _)| len).sum();
        *estimate = Some(total);
        if total <= self.limit_bytes {
            return 0;
        }
        entries.sort_by_key(|(_, _, modified)| *modified);
        let mut evicted = 0;
        for (path, len, _) in entries {
            if total <= self.limit_bytes {
                break;
            }
            if std::fs::remove_file(&path).is_ok() {
                total -= len;
                evicted += 1;
            }
        }
        *estimate = Some(total);
        evicted
    }
}

fn parse_entry(bytes: &[u8]) -> Option<(Header, usize)> {
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return None;
    }
    let header_len = u32::from_le_bytes(bytes[8..12].try_into().ok()?) as usize;
    let header_end = 12usize.checked_add(header_len)?;
    let header: Header = serde_json::from_slice(bytes.get(12..header_end)?).ok()?;
    Some((header, header_end))
}
