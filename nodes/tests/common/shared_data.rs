//! The team's shared test meshes: where they are, which ones the tests read, and what a test
//! does when one is missing. The one rule for every test of the repository that reads them
//! (the `nodes` tests through `common`, the command-line tests by including this file).
//!
//! The folder is `$SHELLFLOW_SHARED_DATA`, or else `../shared/data` beside the repository. A
//! test asks for a file ([`shared_file`]) or a subfolder ([`shared_dir`]) by its path inside
//! that folder. When it is there, the test gets its path. When it is not, the test skips with a
//! printed note naming it, unless `SHELLFLOW_REQUIRE_SHARED_DATA=1` (as CI sets it): then the
//! test fails, so a missing file cannot pass as a green run. [`missing`] lists the known files
//! that are absent; one test prints that list where every run shows it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// Names the shared folder.
pub const DATA_VAR: &str = "SHELLFLOW_SHARED_DATA";
/// `1` turns a missing shared file into a failure of the test that reads it.
pub const REQUIRE_VAR: &str = "SHELLFLOW_REQUIRE_SHARED_DATA";

/// Every file of the shared folder that a test reads, by its path inside the folder.
pub const FILES: &[&str] = &[
    "sdq/bar2d_flat.off",
    "sdq/complete01_8xd6.obj",
    "sdq/conical1.obj",
    "sdq/costa_genus1.obj",
    "sdq/enneper_d6.obj",
    "sdq/evolute_tube.obj",
    "sdq/gnet1_annulus.obj",
    "sdq/inspired_conjugate.off",
    "sdq/six_2xd6.off",
    "sdq/wave_cablenet.obj",
    "invalid/boxtorus_odd_valence.off",
    "invalid/crossvault_interior_triangles.obj",
    "invalid/cylinder_ngon_caps.obj",
    "invalid/enneper_triangles.obj",
    "invalid/quadwild_joint_odd_valence.obj",
];

/// The subfolders of the shared folder that tests list.
pub const DIRS: &[&str] = &["sdq", "invalid"];

/// The repository's root: the folder this file is in as `nodes/tests/common/shared_data.rs`
/// (found from the testing crate's own folder, `nodes/` or the root).
pub fn repository_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .find(|dir| dir.join("nodes/tests/common/shared_data.rs").is_file())
        .unwrap_or(manifest)
        .to_path_buf()
}

/// The shared folder (which may not exist).
pub fn shared_folder() -> PathBuf {
    match std::env::var_os(DATA_VAR) {
        Some(dir) => PathBuf::from(dir),
        None => repository_root().join("..").join("shared").join("data"),
    }
}

/// Whether a missing shared file fails its test (`SHELLFLOW_REQUIRE_SHARED_DATA=1`).
pub fn required() -> bool {
    std::env::var(REQUIRE_VAR).is_ok_and(|v| v == "1")
}

/// The path of shared file `name` (one of [`FILES`]), or `None` after a note that the calling
/// test skips it; a failure instead when shared data is required.
pub fn shared_file(name: &str) -> Option<PathBuf> {
    assert!(FILES.contains(&name), "shared file {name} is not listed in shared_data::FILES");
    found(name, shared_folder().join(name).is_file())
}

/// The path of shared subfolder `name` (one of [`DIRS`]), under the same rule as
/// [`shared_file`].
pub fn shared_dir(name: &str) -> Option<PathBuf> {
    assert!(DIRS.contains(&name), "shared folder {name} is not listed in shared_data::DIRS");
    found(name, shared_folder().join(name).is_dir())
}

fn found(name: &str, present: bool) -> Option<PathBuf> {
    let path = shared_folder().join(name);
    if present {
        return Some(path);
    }
    if required() {
        panic!("shared test data {name} is missing (looked at {}) and {REQUIRE_VAR}=1", path.display());
    }
    eprintln!("skipping: shared test data {name} not found at {} (set {DATA_VAR})", path.display());
    None
}

/// The files of [`FILES`] that are not in the shared folder.
pub fn missing() -> Vec<&'static str> {
    let folder = shared_folder();
    FILES.iter().copied().filter(|name| !folder.join(name).is_file()).collect()
}
