//! Helpers shared by the mesh tests: where the test meshes are, loading them, and small meshes
//! built in code for the cases no file has.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::DVec3;
use shellflow_nodes::mesh::{import, ImportOptions, MeshError, MeshFormat, RawMesh, SdqMesh};

/// The workspace root (the parent of this crate's folder).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the nodes crate sits inside the workspace").to_path_buf()
}

/// The team's shared data folder: `$SHELLFLOW_SHARED_DATA`, or else
/// `<workspace root>/../shared/data`. `None` (after printing a note) when it is absent.
pub fn shared_data() -> Option<PathBuf> {
    let dir = match std::env::var_os("SHELLFLOW_SHARED_DATA") {
        Some(d) => PathBuf::from(d),
        None => workspace_root().join("..").join("shared").join("data"),
    };
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: shared data not found at {}", dir.display());
        None
    }
}

/// The project's own copies of the MIT-licensed meshes (`tests/data`).
pub fn repo_data() -> PathBuf {
    workspace_root().join("tests").join("data")
}

/// Imports a file with the default options.
pub fn load(path: &Path) -> Result<SdqMesh, MeshError> {
    load_with(path, &ImportOptions::default())
}

pub fn load_with(path: &Path, opts: &ImportOptions) -> Result<SdqMesh, MeshError> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    let format = MeshFormat::from_path(path).expect("an .obj or .off file");
    import(&bytes, format, opts)
}

/// A flat grid of `nx` × `ny` unit quads, counter-clockwise seen from +z.
pub fn grid(nx: u32, ny: u32) -> RawMesh {
    let mut positions = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            positions.push(DVec3::new(i as f64, j as f64, 0.0));
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut faces = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    RawMesh { positions, faces }
}

/// A closed ring of `n` quads around the z axis (a tube one strip wide and `n` long).
pub fn ring(n: u32) -> RawMesh {
    let mut positions = Vec::new();
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        positions.push(DVec3::new(a.cos(), a.sin(), 0.0));
        positions.push(DVec3::new(a.cos(), a.sin(), 1.0));
    }
    let faces = (0..n)
        .map(|k| {
            let k1 = (k + 1) % n;
            vec![2 * k, 2 * k1, 2 * k1 + 1, 2 * k + 1]
        })
        .collect();
    RawMesh { positions, faces }
}

/// A flat annulus of 15 quads around a pentagonal hole, with no interior vertex at all (so
/// every interior valence is trivially even) but odd holonomy around the hole: a pentagon cut
/// into 5 quads from its centre, each cut 2 × 2, minus the 5 small quads at the centre. Going
/// around the hole the strip directions turn by a quarter turn, because the hole's boundary has
/// 5 vertices with 3 faces (an odd count).
pub fn pentagon_annulus() -> RawMesh {
    let mut positions: Vec<DVec3> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut vid = |p: DVec3, positions: &mut Vec<DVec3>| -> u32 {
        let key = ((p.x * 1e6).round() as i64, (p.y * 1e6).round() as i64);
        *index.entry(key).or_insert_with(|| {
            positions.push(p);
            positions.len() as u32 - 1
        })
    };
    let corner = |k: i32| {
        let a = std::f64::consts::TAU * k as f64 / 5.0;
        DVec3::new(a.cos(), a.sin(), 0.0)
    };
    let c = DVec3::ZERO;
    let mut faces = Vec::new();
    for k in 0..5 {
        // big quad k: centre, midpoint of edge (k-1, k), corner k, midpoint of edge (k, k+1)
        let q = [c, (corner(k - 1) + corner(k)) * 0.5, corner(k), (corner(k) + corner(k + 1)) * 0.5];
        let at = |u: f64, v: f64| {
            // bilinear: u from q0→q1 side, v from q0→q3 side
            q[0] * (1.0 - u) * (1.0 - v) + q[1] * u * (1.0 - v) + q[2] * u * v + q[3] * (1.0 - u) * v
        };
        for (i, j) in [(1, 0), (1, 1), (0, 1)] {
            let (u0, v0) = (i as f64 * 0.5, j as f64 * 0.5);
            let pts = [at(u0, v0), at(u0 + 0.5, v0), at(u0 + 0.5, v0 + 0.5), at(u0, v0 + 0.5)];
            faces.push(pts.iter().map(|&p| vid(p, &mut positions)).collect());
        }
    }
    RawMesh { positions, faces }
}

/// The fastest of `runs` runs of `f` (the least disturbed by the rest of the machine), and the
/// last run's result; for the opt-in timing tests.
pub fn best<T>(runs: usize, mut f: impl FnMut() -> T) -> (std::time::Duration, T) {
    let mut best = std::time::Duration::MAX;
    let mut last = None;
    for _ in 0..runs {
        let t = std::time::Instant::now();
        let r = f();
        best = best.min(t.elapsed());
        last = Some(r);
    }
    (best, last.expect("at least one run"))
}
