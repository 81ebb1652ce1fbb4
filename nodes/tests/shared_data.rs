//! Specifications of how the tests treat the team's shared meshes: a test whose shared file is
//! missing skips with a note naming it, or fails when `SHELLFLOW_REQUIRE_SHARED_DATA=1` (as CI
//! sets it), and every run lists the shared files it skipped.

mod common;

use std::io::Write as _;
use std::process::Command;

use common::shared_data::{self, DATA_VAR, REQUIRE_VAR};

/// A test that reads a shared file, run by the test below in a child process.
#[test]
fn a_test_reading_a_shared_file_runs_on_it_or_skips() {
    let Some(path) = common::shared_file("sdq/enneper_d6.obj") else { return };
    assert_eq!(common::load(&path).unwrap().num_faces(), 378);
}

/// Runs the test above in this test binary with the shared folder at `folder` and the
/// requirement on or off; returns whether it passed and what it printed.
fn run_reading_test(folder: &std::path::Path, require: bool) -> (bool, String) {
    let mut child = Command::new(std::env::current_exe().unwrap());
    child.args(["--exact", "a_test_reading_a_shared_file_runs_on_it_or_skips", "--nocapture", "--test-threads=1"]);
    child.env(DATA_VAR, folder);
    if require {
        child.env(REQUIRE_VAR, "1");
    } else {
        child.env_remove(REQUIRE_VAR);
    }
    let out = child.output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    (out.status.success(), text)
}

#[test]
fn a_missing_shared_file_skips_its_test_with_a_note_or_fails_it_when_required() {
    let empty = tempfile::tempdir().unwrap();
    let (passed, text) = run_reading_test(empty.path(), false);
    assert!(passed, "{text}");
    assert!(text.contains("skipping: shared test data sdq/enneper_d6.obj not found"), "{text}");
    assert!(text.contains("1 passed"), "{text}");

    let (passed, text) = run_reading_test(empty.path(), true);
    assert!(!passed, "a missing shared file passed although {REQUIRE_VAR}=1:\n{text}");
    assert!(text.contains("shared test data sdq/enneper_d6.obj is missing"), "{text}");
    assert!(text.contains("1 failed"), "{text}");
}

#[test]
fn every_run_lists_the_shared_files_its_tests_skip() {
    let missing = shared_data::missing();
    // Written past the test harness's capture, so a plain `cargo test` shows it.
    let mut stderr = std::io::stderr();
    if missing.is_empty() {
        let _ = writeln!(stderr, "shared test data: all {} files found", shared_data::FILES.len());
    } else {
        let _ = writeln!(
            stderr,
            "shared test data: {} of {} files not found at {}, their tests skip: {}",
            missing.len(),
            shared_data::FILES.len(),
            shared_data::shared_folder().display(),
            missing.join(", ")
        );
    }
    assert!(
        missing.is_empty() || !shared_data::required(),
        "{REQUIRE_VAR}=1 but shared test data is missing: {}",
        missing.join(", ")
    );
}

#[test]
fn the_list_of_shared_files_names_every_file_of_the_shared_folder() {
    for dir in shared_data::DIRS {
        let Some(path) = common::shared_dir(dir) else { continue };
        for entry in std::fs::read_dir(path).unwrap() {
            let name = format!("{dir}/{}", entry.unwrap().file_name().to_string_lossy());
            assert!(shared_data::FILES.contains(&name.as_str()), "{name} is not in shared_data::FILES");
        }
    }
}
