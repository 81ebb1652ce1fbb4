//! The digest of a source tree that names a build of shellflow's node kinds.
//!
//! Used by `build.rs` (which bakes it into the crate as `SHELLFLOW_SOURCE_DIGEST`) and by the
//! spec that checks the baked digest against the sources. It reads files only: no git, no
//! clock, no absolute path, so the same sources give the same digest in every checkout and for
//! every program built from them (the command line, the Python package).

use std::path::{Path, PathBuf};

/// Every file below `root` (or `root` itself when it is a file), as `/`-separated paths relative
/// to `base`, sorted. A root that does not exist contributes nothing.
fn files_below(base: &Path, root: &Path, out: &mut Vec<(String, PathBuf)>) {
    let Ok(meta) = std::fs::metadata(root) else { return };
    if meta.is_file() {
        let relative = root.strip_prefix(base).unwrap_or(root);
        let name: Vec<String> = relative.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
        out.push((name.join("/"), root.to_path_buf()));
        return;
    }
    let Ok(entries) = std::fs::read_dir(root) else { return };
    for entry in entries.flatten() {
        files_below(base, &entry.path(), out);
    }
}

/// BLAKE3 over the relative path, length and content of every file below `roots` (paths
/// relative to `base`), in path order; the hex digest.
pub fn source_digest(base: &Path, roots: &[PathBuf]) -> String {
    let mut files = Vec::new();
    for root in roots {
        files_below(base, root, &mut files);
    }
    files.sort();
    files.dedup();
    let mut hasher = blake3::Hasher::new();
    for (name, path) in &files {
        let bytes = std::fs::read(path).unwrap_or_default();
        hasher.update(&(name.len() as u64).to_le_bytes());
        hasher.update(name.as_bytes());
        hasher.update(&(bytes.len() as u64).to_le_bytes());
        hasher.update(&bytes);
    }
    hasher.finalize().to_hex().to_string()
}

/// What the node kinds' results depend on, below the crate's folder `crate_dir`: this crate's
/// sources and manifest, the engine's (a path dependency beside it), and the workspace's
/// lock file (the versions of every other crate).
pub fn source_roots(crate_dir: &Path) -> (PathBuf, Vec<PathBuf>) {
    let base = crate_dir.parent().unwrap_or(crate_dir).to_path_buf();
    let roots = vec![
        crate_dir.join("src"),
        crate_dir.join("Cargo.toml"),
        base.join("engine").join("src"),
        base.join("engine").join("Cargo.toml"),
        base.join("Cargo.lock"),
    ];
    (base, roots)
}
