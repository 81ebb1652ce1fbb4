//! One `.shellflow-cache/` shared by several processes at once: a writer that died mid-write
//! leaves a temporary file that the next process to open the cache removes, while a live
//! writer's file (locked) is left alone; `watch` keeps its memory cache within
//! `--memory-cache-mb` and says how full it is, while a `run` beside it uses what it cached.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime};

fn shellflow(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shellflow")).current_dir(dir).args(args).output().expect("run shellflow")
}

const GRAPH: &str = r#"Graph(
    version: 1,
    nodes: {
        "a":   Constant(value: 1.5),
        "top": Multiply(x: "a", factor: 2.0),
    },
)
"#;

/// A temporary file as the engine's writers name theirs, `age` old.
fn temp_file(dir: &Path, name: &str, age: Duration) -> File {
    let path = dir.join(name);
    std::fs::write(&path, vec![7u8; 4096]).unwrap();
    let file = File::options().read(true).write(true).open(&path).unwrap();
    file.set_modified(SystemTime::now() - age).unwrap();
    file
}

#[test]
fn opening_the_cache_sweeps_dead_writers_temp_files_but_not_a_live_writers() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("g.ron"), GRAPH).unwrap();
    assert!(shellflow(dir.path(), &["run", "g.ron"]).status.success());
    let entries = dir.path().join(".shellflow-cache/entries");
    let old = Duration::from_secs(3600);

    // What a writer killed mid-write leaves: an old temporary file nobody holds.
    drop(temp_file(&entries, ".shellflow-dead01.tmp", old));
    // A writer at work in this (another) process: it holds the lock on its file.
    let live = temp_file(&entries, ".shellflow-live01.tmp", old);
    live.lock().unwrap();
    // A file created a moment ago, not locked yet by its writer: too young to judge.
    drop(temp_file(&entries, ".shellflow-young1.tmp", Duration::ZERO));
    // Not the engine's: never touched.
    drop(temp_file(&entries, "notes.tmp", old));

    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("removed 1 temporary file"), "{err}");
    assert!(!entries.join(".shellflow-dead01.tmp").exists(), "the dead writer's file is swept");
    assert!(entries.join(".shellflow-live01.tmp").exists(), "the live writer's file stays");
    assert!(entries.join(".shellflow-young1.tmp").exists(), "a file younger than the grace period stays");
    assert!(entries.join("notes.tmp").exists());

    // Once its writer is gone, the next process sweeps it too.
    drop(live);
    let out = shellflow(dir.path(), &["run", "g.ron"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("removed 1 temporary file"));
    assert!(!entries.join(".shellflow-live01.tmp").exists());
}

/// A `watch` child process whose stdout lines arrive on a channel.
struct Watching {
    child: Child,
    lines: mpsc::Receiver<String>,
}

impl Watching {
    fn start(dir: &Path, args: &[&str]) -> Watching {
        let mut child = Command::new(env!("CARGO_BIN_EXE_shellflow"))
            .current_dir(dir)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("start shellflow watch");
        let stdout = child.stdout.take().unwrap();
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Watching { child, lines }
    }

    /// The next line reporting a run.
    fn next_run(&self) -> String {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let line = self.lines.recv_timeout(left).expect("watch reported a run in time");
            if line.contains("ran: ") {
                return line;
            }
        }
    }
}

impl Drop for Watching {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// "… · memory cache 0.4 of 1 MiB" → (0.4, 1.0).
fn memory_use(line: &str) -> (f64, f64) {
    let tail = line.split("memory cache ").nth(1).unwrap_or_else(|| panic!("no memory use in: {line}"));
    let words: Vec<&str> = tail.split_whitespace().collect();
    (words[0].parse().unwrap(), words[2].parse().unwrap())
}

const MESH_GRAPH: &str = r#"Graph(
    version: 1,
    nodes: {
        "surface": Enneper(order: 2, size_mm: SIZE, resolution: 24),
        "fine":    Refine(mesh: "surface", times: 1),
    },
)
"#;

#[test]
fn watch_keeps_its_memory_cache_within_the_option_while_a_run_shares_its_disk_cache() {
    let dir = tempfile::tempdir().unwrap();
    let graph = |size: u32| MESH_GRAPH.replace("SIZE", &format!("{size}.0"));
    std::fs::write(dir.path().join("g.ron"), graph(300)).unwrap();
    let watch = Watching::start(dir.path(), &["watch", "g.ron", "--memory-cache-mb", "1", "--debounce-ms", "20"]);
    let first = watch.next_run();
    let (used, limit) = memory_use(&first);
    assert_eq!(limit, 1.0, "{first}");
    assert!(used > 0.0 && used <= 1.0, "{first}");

    // Every distinct edit makes new meshes; without a bound they would pile up.
    for size in [301, 302, 303, 304] {
        std::thread::sleep(Duration::from_millis(300));
        std::fs::write(dir.path().join("g.ron"), graph(size)).unwrap();
        let line = watch.next_run();
        assert!(line.contains("ran: surface, fine"), "{line}");
        let (used, _) = memory_use(&line);
        assert!(used <= 1.0, "the memory cache stays within 1 MiB: {line}");
    }

    // A `run` beside the watch, on the same cache folder, finds what the watch computed.
    let out = shellflow(dir.path(), &["run", "g.ron", "--report", "json"]);
    assert!(out.status.success());
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for node in report["nodes"].as_array().unwrap() {
        assert_eq!(node["status"], "cached", "{node}");
    }
}
