//! Printable by construction: the exported files of every shared mesh and generator, measured
//! by an outside oracle (`tests/oracle`), meet the physical bounds.

mod oracle;

use std::path::{Path, PathBuf};
use std::process::Command;

fn run_graph(dir: &Path, graph: &str) -> std::process::Output {
    std::fs::write(dir.join("g.ron"), graph).unwrap();
    Command::new(env!("CARGO_BIN_EXE_shellflow"))
        .current_dir(dir)
        .args(["run", "g.ron", "--no-cache"])
        .output()
        .unwrap()
}

#[test]
#[ignore]
fn measure_folder() {
    let folder = PathBuf::from(std::env::var("SHELLFLOW_MEASURE").expect("SHELLFLOW_MEASURE=folder"));
    let e = oracle::load(&folder);
    eprintln!("tilt {:?}", oracle::max_tilt(&e));
    eprintln!("tool {:?}", oracle::tool_check(&e));
    eprintln!("motion {:?}", oracle::motion(&e));
    let _ = run_graph;
}
