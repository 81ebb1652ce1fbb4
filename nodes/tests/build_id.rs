//! The build id in every node identity names the sources the node kinds were built from: it is
//! the digest of exactly the current sources (so a program built from other sources has
//! another id), and any change to one of them changes it.

#[path = "../build/source_id.rs"]
mod source_id;

use std::path::{Path, PathBuf};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_registry_carries_the_build_id_of_the_crate_version_and_its_sources() {
    let registry = shellflow_nodes::registry();
    assert_eq!(registry.build_id(), shellflow_nodes::BUILD_ID);
    let (base, roots) = source_id::source_roots(&crate_dir());
    let expected = format!("shellflow-nodes {}+{}", env!("CARGO_PKG_VERSION"), source_id::source_digest(&base, &roots));
    assert_eq!(shellflow_nodes::BUILD_ID, expected, "the baked digest is the digest of the sources as they are now");
}

#[test]
fn every_source_the_results_depend_on_is_in_the_digest() {
    let (base, roots) = source_id::source_roots(&crate_dir());
    let names: Vec<String> =
        roots.iter().map(|r| r.strip_prefix(&base).unwrap().to_string_lossy().replace('\\', "/")).collect();
    assert_eq!(names, ["nodes/src", "nodes/Cargo.toml", "engine/src", "engine/Cargo.toml", "Cargo.lock"]);
    assert!(roots.iter().all(|r| r.exists()), "{roots:?}");
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn changing_adding_or_renaming_a_source_file_changes_the_digest_and_nothing_else_does() {
    let dir = tempfile::tempdir().unwrap();
    let crate_dir = dir.path().join("nodes");
    write(&crate_dir.join("src/lib.rs"), "pub fn a() {}\n");
    write(&crate_dir.join("Cargo.toml"), "[package]\n");
    write(&dir.path().join("engine/src/lib.rs"), "pub fn e() {}\n");
    write(&dir.path().join("Cargo.lock"), "version = 4\n");
    let digest = || {
        let (base, roots) = source_id::source_roots(&crate_dir);
        source_id::source_digest(&base, &roots)
    };
    let first = digest();
    assert_eq!(first, digest(), "deterministic");

    // Files outside the roots (tests, documentation, the command line's code) do not count.
    write(&crate_dir.join("tests/spec.rs"), "#[test] fn t() {}\n");
    write(&dir.path().join("README.md"), "# shellflow\n");
    assert_eq!(digest(), first);

    write(&dir.path().join("engine/src/lib.rs"), "pub fn e() { }\n");
    let engine_edited = digest();
    assert_ne!(engine_edited, first, "an edit of the engine");

    write(&crate_dir.join("src/more.rs"), "");
    let added = digest();
    assert_ne!(added, engine_edited, "a new, even empty, file");

    std::fs::rename(crate_dir.join("src/more.rs"), crate_dir.join("src/other.rs")).unwrap();
    assert_ne!(digest(), added, "a renamed file");

    write(&dir.path().join("Cargo.lock"), "version = 4\n# glam 0.30.1\n");
    assert_ne!(digest(), added, "another dependency version");
}
