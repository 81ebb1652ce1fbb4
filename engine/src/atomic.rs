//! Writing files so that no reader ever sees half of one, and sweeping up after writers that
//! died mid-write.
//!
//! The protocol, shared by every process that writes into a shellflow folder (`run`, `watch`,
//! `compare`, the viewer, other tools on the same cache): a writer creates a temporary file
//! named `.shellflow-*.tmp` in the target's folder, takes an exclusive advisory lock on it
//! (`flock` on Unix) at once, writes, and renames it over the target. The lock lives as long as
//! the writer's handle, and the operating system drops it when the process dies, however it
//! dies. So a temporary file that is older than [`STALE_AFTER`] and not locked belongs to a
//! writer that is gone, and [`sweep_stale_temp_files`] removes it; a live writer's file is
//! locked and left alone. The age only covers the instant between creating a file and locking
//! it.
//!
//! This module knows nothing of caches or graphs.

use std::fs::{File, TryLockError};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

/// Temporary files start with this…
pub const TEMP_PREFIX: &str = ".shellflow-";
/// …and end with this.
pub const TEMP_SUFFIX: &str = ".tmp";

/// How old an unlocked temporary file must be before a sweep removes it.
pub const STALE_AFTER: Duration = Duration::from_secs(60);

/// Writes `bytes` to `path` through a locked temporary file in the same folder and a rename, so
/// a reader never sees a half-written file. Creates missing parent folders.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomically_parts(path, &[bytes])
}

/// [`write_atomically`] of the concatenation of `parts`, without building it in memory (a cache
/// entry's header before a payload of gigabytes).
pub fn write_atomically_parts(path: &Path, parts: &[&[u8]]) -> std::io::Result<()> {
    write_atomically_with(path, |file| parts.iter().try_for_each(|part| file.write_all(part)))
}

/// [`write_atomically`] of what `write` writes, streamed (an encoding never held in memory).
/// When `write` fails, nothing is renamed over `path` and the temporary file is removed.
pub fn write_atomically_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let mut file = tempfile::Builder::new().prefix(TEMP_PREFIX).suffix(TEMP_SUFFIX).tempfile_in(dir)?;
    // Held until `file` is dropped, after the rename: a sweep never takes a live writer's file.
    file.as_file().lock()?;
    {
        let mut buffered = std::io::BufWriter::with_capacity(1 << 16, file.as_file_mut());
        write(&mut buffered)?;
        buffered.flush()?;
    }
    // Temporary files are private; the result should look like any other file the user saves.
    let permissions = match std::fs::metadata(path) {
        Ok(meta) => meta.permissions(),
        Err(_) => default_permissions(),
    };
    file.as_file().set_permissions(permissions)?;
    file.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// What a sweep removed.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Swept {
    pub files: Vec<PathBuf>,
    pub bytes: u64,
}

impl Swept {
    pub fn add(&mut self, other: Swept) {
        self.files.extend(other.files);
        self.bytes += other.bytes;
    }
}

/// Removes the temporary files in `dir` (not below it) that are older than `min_age` and that
/// no live writer holds. A folder that does not exist has nothing to sweep; files that cannot
/// be inspected are left where they are.
pub fn sweep_stale_temp_files(dir: &Path, min_age: Duration) -> Swept {
    let mut swept = Swept::default();
    let Ok(entries) = std::fs::read_dir(dir) else { return swept };
    let now = SystemTime::now();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if !(name.starts_with(TEMP_PREFIX) && name.ends_with(TEMP_SUFFIX)) {
            continue;
        }
        let Ok(meta) = entry.metadata() else { continue };
        let age = meta.modified().ok().and_then(|m| now.duration_since(m).ok()).unwrap_or_default();
        if !meta.is_file() || age < min_age {
            continue;
        }
        let path = entry.path();
        let Ok(file) = File::open(&path) else { continue };
        match file.try_lock() {
            Ok(()) => {
                // Its writer is gone and will not come back for it (names are never reused).
                drop(file);
                if std::fs::remove_file(&path).is_ok() {
                    swept.bytes += meta.len();
                    swept.files.push(path);
                }
            }
            Err(TryLockError::WouldBlock) | Err(TryLockError::Error(_)) => {}
        }
    }
    swept
}

#[cfg(unix)]
fn default_permissions() -> std::fs::Permissions {
    use std::os::unix::fs::PermissionsExt;
    std::fs::Permissions::from_mode(0o644)
}

#[cfg(not(unix))]
fn default_permissions() -> std::fs::Permissions {
    tempfile::tempfile().and_then(|f| f.metadata()).map(|m| m.permissions()).expect("a temporary file")
}
