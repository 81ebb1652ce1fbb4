//! The files of the output folder the viewer offers: which one a `/files/REL` request may read
//! ([`resolve`]: below the folder only, canonical paths checked), and which exported files the
//! page lists ([`export_listings`]: what each RobotExport folder's `manifest.json` lists, for an
//! export that ran or came from the cache in the run shown).
//!
//! A file in an export folder that its manifest does not list (an earlier run's piece, say) is
//! never listed, and an export that failed or did not run lists nothing, since what its folder
//! holds is from an earlier run. This module reads; it never writes or removes a file.

use std::path::{Component, Path, PathBuf};

/// A RobotExport node of the run shown, as the command line describes it in the state.
#[derive(Clone, Debug, serde::Deserialize)]
pub struct ExportEntry {
    pub node: String,
    /// Its folder relative to the output folder, `/`-separated (empty: the output folder
    /// itself); `None` when the folder is outside it.
    pub dir: Option<String>,
    /// Its status in the run: `ran`, `cached`, `failed`, `blocked`, `skipped`.
    pub status: String,
}

/// What the page lists for one export.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ExportListing {
    pub node: String,
    pub dir: Option<String>,
    /// The manifest itself and the files it lists that are there, relative to the output
    /// folder, in the manifest's order.
    pub files: Vec<String>,
    /// Files the manifest lists that are not there (or not below the output folder).
    pub missing: Vec<String>,
    /// Why nothing is listed, when nothing is.
    pub problem: Option<String>,
}

/// Why an export folder's manifest gives no file list.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("{path}: no manifest (the export has not written this folder)")]
    Missing { path: String },
    #[error("{path}: cannot read it: {source}")]
    Unreadable { path: String, source: std::io::Error },
    #[error("{path}: not a manifest with a file list: {source}")]
    Invalid { path: String, source: serde_json::Error },
}

/// The part of `manifest.json` (`shellflow.export/1`) the listing reads.
#[derive(serde::Deserialize)]
struct Manifest {
    files: Vec<String>,
}

pub const MANIFEST: &str = "manifest.json";

/// The file `rel` names below `root`, or the status to refuse it with (403 outside, 404 missing):
/// a path with `..`, a backslash, a `%` escape, a NUL or an absolute path is refused, and so is
/// one whose canonical form (symlinks resolved) leaves `root`.
pub fn resolve(root: &Path, rel: &str) -> Result<PathBuf, u16> {
    if rel.is_empty() || rel.contains(['\\', '%', '\0']) || rel.starts_with('/') {
        return Err(403);
    }
    let rel_path = Path::new(rel);
    if !rel_path.components().all(|c| matches!(c, Component::Normal(_))) {
        return Err(403);
    }
    let root = root.canonicalize().map_err(|_| 404u16)?;
    let file = root.join(rel_path).canonicalize().map_err(|_| 404u16)?;
    if !file.starts_with(&root) {
        return Err(403);
    }
    if !file.is_file() {
        return Err(404);
    }
    Ok(file)
}

/// The files the page lists for each of `exports` (module docs), below `out_dir`.
pub fn export_listings(out_dir: &Path, exports: &[ExportEntry]) -> Vec<ExportListing> {
    exports.iter().map(|export| listing(out_dir, export)).collect()
}

fn listing(out_dir: &Path, export: &ExportEntry) -> ExportListing {
    let mut listing = ExportListing {
        node: export.node.clone(),
        dir: export.dir.clone(),
        files: Vec::new(),
        missing: Vec::new(),
        problem: None,
    };
    let Some(dir) = &export.dir else {
        listing.problem =
            Some(format!("{} writes outside the output folder, which the viewer does not serve", export.node));
        return listing;
    };
    if !matches!(export.status.as_str(), "ran" | "cached") {
        listing.problem = Some(format!(
            "{} {} in this run: what its folder holds is from an earlier run, so nothing is listed",
            export.node, export.status
        ));
        return listing;
    }
    let below = |name: &str| if dir.is_empty() { name.to_string() } else { format!("{dir}/{name}") };
    match manifest_files(out_dir, &below(MANIFEST)) {
        Ok(names) => {
            listing.files.push(below(MANIFEST));
            for name in names {
                let rel = below(&name);
                match resolve(out_dir, &rel) {
                    Ok(_) => listing.files.push(rel),
                    Err(_) => listing.missing.push(rel),
                }
            }
        }
        Err(err) => listing.problem = Some(err.to_string()),
    }
    listing
}

/// The file list of the manifest at `rel` below `out_dir`.
fn manifest_files(out_dir: &Path, rel: &str) -> Result<Vec<String>, ManifestError> {
    let folder = out_dir.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let path = format!("{folder}/{rel}");
    let file = resolve(out_dir, rel).map_err(|_| ManifestError::Missing { path: path.clone() })?;
    let bytes = std::fs::read(&file).map_err(|source| ManifestError::Unreadable { path: path.clone(), source })?;
    let manifest: Manifest =
        serde_json::from_slice(&bytes).map_err(|source| ManifestError::Invalid { path, source })?;
    Ok(manifest.files)
}

/// The content type a served file is sent with, by its extension.
pub fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("glb") => "model/gltf-binary",
        Some("json") => "application/json",
        Some("png") => "image/png",
        Some("txt" | "script" | "obj" | "csv" | "md") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An output folder `out/` with an export folder `model/export` whose manifest lists `files`,
    /// and `on_disk` files in it.
    struct Out(tempfile::TempDir);

    impl Out {
        fn path(&self) -> PathBuf {
            self.0.path().join("out")
        }
    }

    fn out_folder(files: &[&str], on_disk: &[&str]) -> Out {
        let out = Out(tempfile::tempdir().unwrap());
        let export = out.path().join("model/export");
        std::fs::create_dir_all(&export).unwrap();
        let manifest = serde_json::json!({"format": "shellflow.export/1", "files": files});
        std::fs::write(export.join(MANIFEST), manifest.to_string()).unwrap();
        for name in on_disk {
            let path = export.join(name);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, "x").unwrap();
        }
        out
    }

    fn entry(status: &str) -> ExportEntry {
        ExportEntry { node: "robot".into(), dir: Some("model/export".into()), status: status.into() }
    }

    #[test]
    fn an_export_lists_what_its_manifest_lists_and_nothing_else_in_its_folder() {
        let out = out_folder(&["U00/U00.glb", "assembly.md"], &["U00/U00.glb", "assembly.md", "U07/U07.glb"]);
        let [listing] = export_listings(&out.path(), &[entry("ran")]).try_into().unwrap();
        assert_eq!(
            listing.files,
            ["model/export/manifest.json", "model/export/U00/U00.glb", "model/export/assembly.md"]
        );
        assert!(listing.missing.is_empty());
        assert_eq!(listing.problem, None);
    }

    #[test]
    fn a_listed_file_that_is_not_there_is_reported_missing() {
        let out = out_folder(&["U00/U00.glb", "U01/U01.glb", "../../elsewhere.txt"], &["U00/U00.glb"]);
        let [listing] = export_listings(&out.path(), &[entry("cached")]).try_into().unwrap();
        assert_eq!(listing.files, ["model/export/manifest.json", "model/export/U00/U00.glb"]);
        assert_eq!(listing.missing, ["model/export/U01/U01.glb", "model/export/../../elsewhere.txt"]);
    }

    #[test]
    fn an_export_that_did_not_run_lists_nothing_and_says_why() {
        let out = out_folder(&["U00/U00.glb"], &["U00/U00.glb"]);
        for status in ["failed", "blocked", "skipped"] {
            let [listing] = export_listings(&out.path(), &[entry(status)]).try_into().unwrap();
            assert!(listing.files.is_empty(), "{status}");
            let problem = listing.problem.unwrap();
            assert!(problem.contains(&format!("robot {status} in this run")), "{problem}");
        }
    }

    #[test]
    fn a_folder_without_a_readable_manifest_lists_nothing_and_names_the_file() {
        let out = out_folder(&[], &[]);
        std::fs::write(out.path().join("model/export/manifest.json"), "{\"files\": [1]}").unwrap();
        let [listing] = export_listings(&out.path(), &[entry("ran")]).try_into().unwrap();
        assert!(listing.files.is_empty());
        let problem = listing.problem.unwrap();
        assert!(problem.starts_with("out/model/export/manifest.json: not a manifest with a file list"), "{problem}");
        assert!(problem.contains("line 1"), "{problem}");

        std::fs::remove_file(out.path().join("model/export/manifest.json")).unwrap();
        let [listing] = export_listings(&out.path(), &[entry("ran")]).try_into().unwrap();
        assert_eq!(
            listing.problem.as_deref(),
            Some("out/model/export/manifest.json: no manifest (the export has not written this folder)")
        );
    }

    #[test]
    fn an_export_outside_the_output_folder_is_not_listed() {
        let out = out_folder(&[], &[]);
        let outside = ExportEntry { dir: None, ..entry("ran") };
        let [listing] = export_listings(&out.path(), &[outside]).try_into().unwrap();
        assert!(listing.files.is_empty());
        assert!(listing.problem.unwrap().contains("outside the output folder"));
    }

    #[test]
    fn resolve_refuses_every_way_out_of_the_folder() {
        let out = out_folder(&[], &["a.txt"]);
        assert!(resolve(&out.path(), "model/export/a.txt").is_ok());
        for bad in ["", "/etc/passwd", "../x", "model/../../x", "model\\export", "%2e%2e/x", "./model/export/a.txt"] {
            assert_eq!(resolve(&out.path(), bad), Err(403), "{bad}");
        }
        assert_eq!(resolve(&out.path(), "model/export/b.txt"), Err(404));
        assert_eq!(resolve(&out.path(), "model/export"), Err(404), "a folder is not a file");
    }
}
