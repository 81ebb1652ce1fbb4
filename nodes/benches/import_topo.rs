//! Benchmark: import and topological cut of refined meshes of about 10k, 100k and 1M quads,
//! against the floor of only parsing the same OBJ with tobj.
//!
//! Each measurement runs in a fresh child process (this binary re-executed with `--child`), so
//! its peak resident memory (VmHWM) is its own. Run with
//! `cargo bench -p shellflow-nodes --bench import_topo`; the markdown table it prints goes into
//! BENCHMARKS.md.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use shellflow_nodes::generate;
use shellflow_nodes::kinds::mesh_to_obj;
use shellflow_nodes::mesh::{self, BuildOptions, ImportOptions, MeshFormat, SdqMesh};

const SIZES: [(u32, &str); 3] = [(41, "10k"), (129, "100k"), (408, "1M")];
const REPEATS: usize = 3;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--child") {
        child(&args[i + 1], Path::new(&args[i + 2]));
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    println!("| mesh | quads | OBJ MB | step | median s | × tobj | peak MiB |");
    println!("|---|---|---|---|---|---|---|");
    for (resolution, label) in SIZES {
        let raw = generate::enneper(2, 300.0, resolution).expect("enneper");
        let mesh = SdqMesh::build(raw, &BuildOptions::default()).expect("an SDQ mesh");
        let path = dir.path().join(format!("enneper_{label}.obj"));
        std::fs::write(&path, mesh_to_obj(&mesh)).expect("write obj");
        let megabytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0) as f64 / 1e6;
        let mut floor = None;
        for step in ["tobj", "import", "import+topo", "topo alone"] {
            let mut runs: Vec<(f64, f64)> = (0..REPEATS).map(|_| measure(step, &path)).collect();
            runs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (seconds, _) = runs[REPEATS / 2];
            let peak = runs.iter().map(|r| r.1).fold(0.0, f64::max);
            let floor_s = *floor.get_or_insert(seconds);
            // "topo alone" is timed without the import; its ratio is still to the tobj floor.
            println!(
                "| enneper D6 ({label}) | {} | {megabytes:.0} | {step} | {seconds:.3} | {:.2} | {peak:.0} |",
                mesh.faces.len(),
                seconds / floor_s
            );
        }
    }
}

/// Runs `step` in a child process; returns (seconds, peak MiB).
fn measure(step: &str, path: &Path) -> (f64, f64) {
    let exe = std::env::current_exe().expect("own path");
    let out = Command::new(exe).args(["--child", step, path.to_str().expect("utf-8 path")]).output().expect("child");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut fields = text.split_whitespace().map(|f| f.parse::<f64>().unwrap_or(f64::NAN));
    (fields.next().unwrap_or(f64::NAN), fields.next().unwrap_or(f64::NAN))
}

fn child(step: &str, path: &Path) {
    if step == "topo alone" {
        let bytes = std::fs::read(path).expect("read obj");
        let mesh = mesh::import(&bytes, MeshFormat::Obj, &ImportOptions::default()).expect("import");
        let clock = Instant::now();
        topological_cut(mesh);
        println!("{} {}", clock.elapsed().as_secs_f64(), peak_mib());
        return;
    }
    let clock = Instant::now();
    let bytes = std::fs::read(path).expect("read obj");
    match step {
        "tobj" => {
            let options = tobj::LoadOptions { triangulate: false, single_index: false, ..Default::default() };
            let (models, _) = tobj::load_obj_buf(&mut std::io::Cursor::new(&bytes), &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .expect("tobj parses");
            assert!(!models.is_empty());
        }
        "import" => {
            mesh::import(&bytes, MeshFormat::Obj, &ImportOptions::default()).expect("import");
        }
        "import+topo" => {
            let mesh = mesh::import(&bytes, MeshFormat::Obj, &ImportOptions::default()).expect("import");
            topological_cut(mesh);
        }
        other => panic!("unknown step {other}"),
    }
    let seconds = clock.elapsed().as_secs_f64();
    println!("{seconds} {}", peak_mib());
}

fn topological_cut(mesh: SdqMesh) {
    let mesh = std::sync::Arc::new(mesh);
    let partition = shellflow_nodes::partition::topological_cut(&mesh, &Default::default()).expect("topological cut");
    std::hint::black_box(partition);
}

fn peak_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}
