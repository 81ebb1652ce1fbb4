//! The engine a program runs graphs on: memory over the disk cache folder beside the graph (or
//! another folder, or none), with the same bounds and notes in every program.

use std::fmt;
use std::path::{Path, PathBuf};

use shellflow_engine::{Cache, DiskCache, Engine};

/// Where results are kept between runs, and how much of them.
#[derive(Clone, Debug, PartialEq)]
pub struct CacheSettings {
    /// Use a disk cache at all (`--no-cache` is `false`).
    pub disk: bool,
    /// The disk cache folder; `None` is `.shellflow-cache/` beside the graph.
    pub dir: Option<PathBuf>,
    /// Bound of the disk cache in MiB.
    pub disk_limit_mb: u64,
    /// Bound of the memory cache in MiB (values' encoded size).
    pub memory_limit_mb: u64,
}

impl Default for CacheSettings {
    fn default() -> CacheSettings {
        CacheSettings { disk: true, dir: None, disk_limit_mb: 2048, memory_limit_mb: 1024 }
    }
}

/// What opening the cache has to tell the user.
#[derive(Clone, Debug, PartialEq)]
pub enum CacheNote {
    /// Temporary files of writers that died mid-write were removed.
    Swept { folder: PathBuf, files: usize, bytes: u64 },
    /// The folder cannot be used; the engine runs without a disk cache.
    Unusable { folder: PathBuf, error: String },
}

impl fmt::Display for CacheNote {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CacheNote::Swept { folder, files, bytes } => write!(
                f,
                "note: removed {files} temporary file{} ({:.1} MiB) left in `{}` by a writer that stopped mid-write",
                if *files == 1 { "" } else { "s" },
                *bytes as f64 / (1 << 20) as f64,
                folder.display()
            ),
            CacheNote::Unusable { folder, error } => write!(
                f,
                "warning: cannot use the cache folder `{}` ({error}); running without a disk cache",
                folder.display()
            ),
        }
    }
}

fn mib(mb: u64) -> u64 {
    mb.saturating_mul(1 << 20)
}

/// The engine for running `graph` with `settings`, and what opening its cache found.
pub fn open_engine(graph: &Path, settings: &CacheSettings) -> (Engine, Option<CacheNote>) {
    let memory_limit = usize::try_from(mib(settings.memory_limit_mb)).unwrap_or(usize::MAX);
    if !settings.disk {
        return (Engine::new(Cache::in_memory(memory_limit)), None);
    }
    let folder = settings.dir.clone().unwrap_or_else(|| DiskCache::folder_for(graph));
    match DiskCache::open(folder.clone(), mib(settings.disk_limit_mb)) {
        Ok(disk) => {
            let swept = disk.swept();
            let note = (!swept.files.is_empty()).then(|| CacheNote::Swept {
                folder: folder.clone(),
                files: swept.files.len(),
                bytes: swept.bytes,
            });
            (Engine::new(Cache::with_disk(memory_limit, disk)), note)
        }
        Err(err) => {
            (Engine::new(Cache::in_memory(memory_limit)), Some(CacheNote::Unusable { folder, error: err.to_string() }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_cache_is_the_folder_beside_the_graph() {
        let dir = tempfile::tempdir().unwrap();
        let (engine, note) = open_engine(&dir.path().join("g.ron"), &CacheSettings::default());
        assert_eq!(note, None);
        assert_eq!(engine.cache().disk().unwrap().root(), dir.path().join(".shellflow-cache"));
        assert_eq!(engine.cache().memory_limit(), 1024 << 20);
    }

    #[test]
    fn without_the_disk_cache_nothing_is_opened() {
        let dir = tempfile::tempdir().unwrap();
        let settings = CacheSettings { disk: false, ..CacheSettings::default() };
        let (engine, note) = open_engine(&dir.path().join("g.ron"), &settings);
        assert!(engine.cache().disk().is_none() && note.is_none());
        assert!(!dir.path().join(".shellflow-cache").exists());
    }

    #[test]
    fn a_folder_that_cannot_be_made_is_a_warning_and_the_run_goes_on_in_memory() {
        let dir = tempfile::tempdir().unwrap();
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, "not a folder").unwrap();
        let settings = CacheSettings { dir: Some(blocker.join("cache")), ..CacheSettings::default() };
        let (engine, note) = open_engine(&dir.path().join("g.ron"), &settings);
        assert!(engine.cache().disk().is_none());
        let text = note.unwrap().to_string();
        assert!(
            text.starts_with("warning: cannot use the cache folder `") && text.contains("without a disk cache"),
            "{text}"
        );
    }
}
