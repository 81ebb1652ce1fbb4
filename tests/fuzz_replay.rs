//! The fuzz targets' bodies under `cargo test`: every committed seed, whatever earlier local
//! libFuzzer runs left in `fuzz/corpus/` and `fuzz/artifacts/`, and deterministic mutations of
//! the seeds (bit flips, interesting bytes, cut, repeated and spliced ranges, huge numbers)
//! must each return a value or an error without panicking.
//!
//! This is the fuzzers' regression net, cheap enough for every CI run; it does not replace
//! libFuzzer's coverage-guided search (`fuzz/run`, TESTING.md), and it does not enforce the
//! targets' memory bound (that needs the fuzz crate's global allocator).

#[path = "../fuzz/src/targets.rs"]
mod targets;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// Mutations per target; `SHELLFLOW_FUZZ_REPLAY_CASES` raises it for a longer local run.
const DEFAULT_CASES: usize = 20_000;

fn cases() -> usize {
    std::env::var("SHELLFLOW_FUZZ_REPLAY_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(DEFAULT_CASES)
}

fn files_in(dir: &Path) -> Vec<Vec<u8>> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
    paths.sort();
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

const INTERESTING: &[&[u8]] = &[
    b"0",
    b"-1",
    b"1",
    b"99999999999999999999",
    b"4294967295",
    b"-0",
    b"1e308",
    b"nan",
    b"inf",
    b"\0",
    b"\n",
    b" ",
    b"/",
    b"\"",
    b"(",
    b")",
    b"[",
    b"]",
    b"{",
    b"}",
    b",",
    b":",
    b"#",
    b"\x1b[2J",
    b"\xff\xfe",
];

/// One mutation of `input` (using `others` for splices).
fn mutate(rng: &mut fastrand::Rng, input: &[u8], others: &[Vec<u8>]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..rng.usize(1..=4) {
        let len = out.len();
        let at = if len == 0 { 0 } else { rng.usize(0..len) };
        match rng.u8(0..7) {
            0 if len > 0 => out[at] ^= 1 << rng.u8(0..8),
            1 => {
                let word = INTERESTING[rng.usize(0..INTERESTING.len())];
                let end = (at + rng.usize(0..=3)).min(len);
                out.splice(at..end, word.iter().copied());
            }
            2 if len > 0 => {
                let end = (at + rng.usize(1..=16)).min(len);
                out.drain(at..end);
            }
            3 if len > 0 => {
                let end = (at + rng.usize(1..=64)).min(len);
                let copy: Vec<u8> = out[at..end].to_vec();
                for _ in 0..rng.usize(1..=8) {
                    out.splice(at..at, copy.iter().copied());
                }
            }
            4 if !others.is_empty() => {
                let other = &others[rng.usize(0..others.len())];
                if !other.is_empty() {
                    let from = rng.usize(0..other.len());
                    let to = (from + rng.usize(1..=128)).min(other.len());
                    out.splice(at..at, other[from..to].iter().copied());
                }
            }
            5 => out.truncate(at),
            _ if len > 0 => out[at] = rng.u8(..),
            _ => out.push(rng.u8(..)),
        }
    }
    out
}

/// Runs `body` on every seed, corpus and artifact file of `target` and on mutations of the
/// seeds; on a panic, keeps the input in the temp folder and fails naming it.
fn replay(target: &str, body: fn(&[u8])) {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let seeds = files_in(&fuzz.join("seeds").join(target));
    assert!(!seeds.is_empty(), "no seeds for {target} in fuzz/seeds/{target}");
    let mut files: Vec<Vec<u8>> = seeds.clone();
    files.extend(files_in(&fuzz.join("corpus").join(target)));
    files.extend(files_in(&fuzz.join("artifacts").join(target)));
    let mut failures = Vec::new();
    let mut run = |i: usize, input: &[u8]| {
        if let Err(panic) = catch_unwind(AssertUnwindSafe(|| body(input))) {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            let kept = std::env::temp_dir().join(format!("shellflow-fuzz-replay-{target}-{i}"));
            let _ = std::fs::write(&kept, input);
            failures.push(format!("input {i} (kept as {}): {message}", kept.display()));
        }
    };
    for (i, input) in files.iter().enumerate() {
        run(i, input);
    }
    // Mutations are made and run one at a time (a long local run holds no more than one).
    let mut rng = fastrand::Rng::with_seed(0x5e11_f10e ^ target.len() as u64);
    for i in 0..cases() {
        let base = &seeds[rng.usize(0..seeds.len())];
        let input = mutate(&mut rng, base, &seeds);
        run(files.len() + i, &input);
    }
    eprintln!("fuzz replay {target}: {} files ({} seeds) and {} mutations", files.len(), seeds.len(), cases());
    assert!(failures.is_empty(), "{target} panicked on {} inputs:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn obj_import_never_panics_on_seeds_and_their_mutations() {
    replay("obj_import", targets::obj_import);
}

#[test]
fn off_import_never_panics_on_seeds_and_their_mutations() {
    replay("off_import", targets::off_import);
}

#[test]
fn graph_load_never_panics_on_seeds_and_their_mutations() {
    replay("graph_load", targets::graph_load);
}

#[test]
fn partition_json_never_panics_on_seeds_and_their_mutations() {
    replay("partition_json", targets::partition_json);
}
