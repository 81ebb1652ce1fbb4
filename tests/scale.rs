//! The scale benchmark (opt-in, ignored by default): the release command line on the shared
//! `enneper_d6.obj` refined by `Refine(times: 4 | 5 | 6)` and fit so quads stay about 6 mm (the
//! default chain, box 500, γ 90), as a user runs it. For each mesh it prints the cold run (wall
//! time, peak resident memory from `/usr/bin/time -v`), the fully cached rerun, the reruns after
//! editing `Ribs` and `RobotExport` (new processes on the disk cache), `watch`'s rerun after an
//! edit of `RobotExport` (one process, its memory cache), the export's bytes per second, and
//! beside them the floor: tobj parsing the refined mesh (saved by the run), against the chain up
//! to Ribs.
//! It measures and prints; it asserts only that the runs succeed.
//!
//! `cargo test --release --test scale -- --ignored --nocapture`; `SHELLFLOW_SCALE_TIMES=4,5,6`
//! picks the meshes (default `4`; at 6 the export leaves out the print points, see
//! [`formats`]), `SHELLFLOW_SCALE_DIR` keeps the work folder (default: a temporary one, removed
//! after).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[path = "../nodes/tests/common/shared_data.rs"]
mod shared_data;

/// The chain of the issue's table, `times` 1→4 splits of the mesh fit to `fit_mm`; `every` and
/// `model` are the parameters the edits change.
fn graph(mesh: &Path, times: u32, fit_mm: f64, every: u32, model: &str) -> String {
    format!(
        r#"Graph(
    version: 1,
    nodes: {{
        "mesh":    Import(path: {mesh:?}, fit_mm: {fit_mm:?}),
        "refined": Refine(mesh: "mesh", times: {times}, save: "refined.obj"),
        "topo":    TopologicalCut(mesh: "refined"),
        "size":    SizeCut(partition: "topo", box_mm: (500.0, 500.0, 500.0)),
        "angle":   AngleCut(partition: "size", gamma_deg: 90.0),
        "paths":   Paths(partition: "angle", layer_height_mm: 2.0),
        "offset":  Offset(paths: "paths", nozzle_mm: 2.5, thickness_mm: 10.0),
        "gaps":    Tolerance(shells: "offset", side: V),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: {every}),
        "robot":   RobotExport(pieces: "ribs", dir: "export", model: {model:?}, strict: false, formats: {formats:?}),
    }},
)
"#,
        mesh = mesh.to_string_lossy(),
        formats = formats(times),
    )
}

/// What the export writes: everything, except on the 1.5M-quad mesh (`times` 6) the print
/// points, four fifths of the bytes (about 15 GB there), to keep the run within ~10 GB of disk.
fn formats(times: u32) -> &'static str {
    if times >= 6 {
        "urscript,obj,gltf,assembly"
    } else {
        "all"
    }
}

/// One `shellflow run --report json` under `/usr/bin/time -v`.
struct Timed {
    wall: Duration,
    peak_rss_mib: f64,
    report: serde_json::Value,
}

impl Timed {
    fn node_ms(&self, id: &str) -> f64 {
        let node = self.report["nodes"].as_array().unwrap().iter().find(|n| n["id"] == id).unwrap();
        node["ms"].as_f64().unwrap()
    }
    fn ran(&self) -> Vec<String> {
        let nodes = self.report["nodes"].as_array().unwrap();
        nodes.iter().filter(|n| n["status"] == "ran").map(|n| n["id"].as_str().unwrap().to_string()).collect()
    }
}

fn run(dir: &Path) -> Timed {
    let clock = Instant::now();
    let out = Command::new("/usr/bin/time")
        .arg("-v")
        .arg(env!("CARGO_BIN_EXE_shellflow"))
        .args(["run", "g.ron", "--report", "json"])
        .current_dir(dir)
        .output()
        .expect("run /usr/bin/time -v shellflow");
    let wall = clock.elapsed();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let peak_kib: f64 = stderr
        .lines()
        .find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):"))
        .and_then(|v| v.trim().parse().ok())
        .expect("/usr/bin/time -v reports the peak resident set");
    let report = serde_json::from_slice(&out.stdout).expect("the JSON report");
    Timed { wall, peak_rss_mib: peak_kib / 1024.0, report }
}

fn folder_bytes(dir: &Path) -> u64 {
    let mut total = 0;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap().flatten() {
            let meta = entry.metadata().unwrap();
            if meta.is_dir() {
                stack.push(entry.path());
            } else {
                total += meta.len();
            }
        }
    }
    total
}

/// `watch`: waits for its first run, rewrites the graph with `edited`, and returns the time from
/// the write to its next report line and the run time that line states.
fn watch_rerun(dir: &Path, edited: &str) -> (Duration, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shellflow"))
        .args(["watch", "g.ron"])
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start shellflow watch");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let mut next_run = || loop {
        let line = lines.next().expect("watch printed a line").unwrap();
        if line.contains("ran: ") {
            return line;
        }
    };
    let first = next_run();
    assert!(first.contains("ran: - ·"), "the first run of watch is fully cached: {first}");
    std::thread::sleep(Duration::from_millis(300));
    let clock = Instant::now();
    std::fs::write(dir.join("g.ron"), edited).unwrap();
    let line = next_run();
    let latency = clock.elapsed();
    child.kill().unwrap();
    child.wait().unwrap();
    (latency, line)
}

fn secs(d: Duration) -> String {
    format!("{:.2} s", d.as_secs_f64())
}

#[test]
#[ignore = "a benchmark: minutes and gigabytes per mesh; run with --release -- --ignored --nocapture"]
fn scale_of_the_refined_enneper_chain() {
    let Some(mesh) = shared_data::shared_file("sdq/enneper_d6.obj") else { return };
    let mesh = mesh.canonicalize().unwrap();
    let times: Vec<u32> = std::env::var("SHELLFLOW_SCALE_TIMES")
        .unwrap_or_else(|_| "4".into())
        .split(',')
        .map(|t| t.trim().parse().expect("SHELLFLOW_SCALE_TIMES is a comma list of integers"))
        .collect();
    let kept = std::env::var_os("SHELLFLOW_SCALE_DIR").map(PathBuf::from);
    let temp = tempfile::tempdir().unwrap();
    let root = kept.unwrap_or_else(|| temp.path().to_path_buf());
    println!("| Refine(times) | fit | tobj parse floor | chain up to Ribs (× floor) | cold (wall) | peak memory | RobotExport cold | export written | export MB/s | fully cached rerun | after editing Ribs | after editing RobotExport | watch after editing RobotExport (save → line; run) |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for t in times {
        let fit = 1920.0 * 2f64.powi(t as i32 - 4);
        let dir = root.join(format!("times-{t}"));
        std::fs::create_dir_all(&dir).unwrap();
        let _ = std::fs::remove_dir_all(dir.join(".shellflow-cache"));
        let _ = std::fs::remove_dir_all(dir.join("export"));
        std::fs::write(dir.join("g.ron"), graph(&mesh, t, fit, 4, "enneper")).unwrap();

        let cold = run(&dir);
        assert_eq!(cold.ran().len(), 12, "every node ran cold");
        let export_ms = cold.node_ms("robot");
        let written = folder_bytes(&dir.join("export"));
        // The floor: tobj parsing the refined mesh the chain works on (saved by the run), best
        // of three, in this process.
        let floor = (0..3)
            .map(|_| {
                let clock = Instant::now();
                let (models, _) = tobj::load_obj(dir.join("refined.obj"), &tobj::LoadOptions::default()).unwrap();
                assert!(!models.is_empty());
                clock.elapsed()
            })
            .min()
            .unwrap();
        let up_to_ribs_ms: f64 =
            ["mesh", "refined", "topo", "size", "angle", "paths", "offset", "gaps", "orient", "support", "ribs"]
                .iter()
                .map(|id| cold.node_ms(id))
                .sum();
        let cached = run(&dir);
        assert!(cached.ran().is_empty(), "the rerun is fully cached: {:?}", cached.ran());

        std::fs::write(dir.join("g.ron"), graph(&mesh, t, fit, 3, "enneper")).unwrap();
        let ribs = run(&dir);
        std::fs::write(dir.join("g.ron"), graph(&mesh, t, fit, 3, "enneper-b")).unwrap();
        let robot = run(&dir);
        assert_eq!(robot.ran(), ["robot"], "an edit of the export reruns the export only");
        let (latency, line) = watch_rerun(&dir, &graph(&mesh, t, fit, 3, "enneper-c"));

        println!(
            "| {t} | {fit} mm | {:.2} s | {:.2} s ({:.0}×) | {} | {:.0} MiB | {:.2} s | {:.0} MB | {:.0} | {} | {} (ran {}; peak {:.0} MiB) | {} (robot {:.2} s; peak {:.0} MiB) | {} · `{}` |",
            floor.as_secs_f64(),
            up_to_ribs_ms / 1e3,
            up_to_ribs_ms / 1e3 / floor.as_secs_f64(),
            secs(cold.wall),
            cold.peak_rss_mib,
            export_ms / 1e3,
            written as f64 / 1e6,
            written as f64 / 1e6 / (export_ms / 1e3),
            secs(cached.wall),
            secs(ribs.wall),
            ribs.ran().join(", "),
            ribs.peak_rss_mib,
            secs(robot.wall),
            robot.node_ms("robot") / 1e3,
            robot.peak_rss_mib,
            secs(latency),
            line.split("] ").nth(1).unwrap_or(&line),
        );
        println!(
            "  per node, cold (ms): {}",
            cold.report["nodes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|n| format!("{} {:.0}", n["id"].as_str().unwrap(), n["ms"].as_f64().unwrap()))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}
