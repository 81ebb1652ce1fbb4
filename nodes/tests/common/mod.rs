//! Helpers shared by the mesh tests: where the test meshes are, loading them, and small meshes
//! built in code for the cases no file has.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::DVec3;
use shellflow_nodes::mesh::{import, ImportOptions, MeshError, MeshFormat, RawMesh, SdqMesh};

pub mod shared_data;
#[allow(unused_imports)]
pub use shared_data::{shared_dir, shared_file};

/// The workspace root (the parent of this crate's folder).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the nodes crate sits inside the workspace").to_path_buf()
}

/// The project's own copies of the MIT-licensed meshes (`tests/data`).
pub fn repo_data() -> PathBuf {
    workspace_root().join("tests").join("data")
}

/// A mesh of the `sdq/` folders by file name: the shared copy, else the project's own
/// (`tests/data`), else, as [`shared_file`] says, skipped with a note (or a failure when shared
/// data is required).
pub fn sdq_file(name: &str) -> Option<PathBuf> {
    let shared = shared_data::shared_folder().join("sdq").join(name);
    let local = repo_data().join("sdq").join(name);
    if shared.is_file() {
        Some(shared)
    } else if local.is_file() {
        Some(local)
    } else {
        shared_file(&format!("sdq/{name}"))
    }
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

/// A flat mesh with one D8 vertex at the origin and a ring of quads around a hole in each of
/// its four quadrants: four square annuli of 4 quads each (outer square 2 × 2, hole 1 × 1)
/// meeting at the origin, 16 quads, 25 vertices, five boundary loops (the outer square and the
/// four holes). The strips through the rings' radial edges run from one ring into the next
/// across the axes and, once the D8's separatrices are cut, stack around the origin with both
/// neighbours of each axis strip on the same side: the stack folds back.
pub fn d8_four_holes() -> RawMesh {
    let outer =
        [DVec3::new(0.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0), DVec3::new(2.0, 2.0, 0.0), DVec3::new(0.0, 2.0, 0.0)];
    let inner =
        [DVec3::new(0.5, 0.5, 0.0), DVec3::new(1.5, 0.5, 0.0), DVec3::new(1.5, 1.5, 0.0), DVec3::new(0.5, 1.5, 0.0)];
    let mut positions: Vec<DVec3> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut vid = |p: DVec3| -> u32 {
        let key = ((p.x * 1e6).round() as i64, (p.y * 1e6).round() as i64);
        *index.entry(key).or_insert_with(|| {
            positions.push(p);
            positions.len() as u32 - 1
        })
    };
    let mut faces = Vec::new();
    for quadrant in 0..4 {
        // Rotating keeps every quad counter-clockwise seen from +z.
        let rotate = glam::DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2 * quadrant as f64);
        for i in 0..4 {
            let j = (i + 1) % 4;
            let quad = [outer[i], outer[j], inner[j], inner[i]];
            faces.push(quad.iter().map(|&p| vid(rotate * p)).collect());
        }
    }
    RawMesh { positions, faces }
}

/// Asserts, with a rule of its own and from the geometry alone, that every patch of both sides
/// of `p` stacks alternating sides: for each strip, the strip before it touches it on one side
/// only, the strip after it on one side only, and the two are not on the same side. A side is the
/// sign of (strip direction × towards the shared edge) along the face normal, the strip
/// direction from face centroid to the next face's along the strip (for a strip of one face,
/// from one of its rungs to the other).
pub fn assert_stacks_alternate(what: &str, p: &shellflow_nodes::partition::Partition) {
    if let Err(why) = stacks_alternate(p) {
        panic!("{what}: {why}");
    }
}

/// [`assert_stacks_alternate`]'s rule: `Err` naming the first strip (side, patch, strip in print
/// order) whose neighbours do not alternate sides.
pub fn stacks_alternate(p: &shellflow_nodes::partition::Partition) -> Result<(), String> {
    use shellflow_nodes::mesh::Family;
    let mesh = &*p.mesh;
    let mid = |h: u32| (mesh.positions[mesh.origin(h) as usize] + mesh.positions[mesh.target(h) as usize]) * 0.5;
    for family in Family::BOTH {
        let side = p.side(family);
        for (pi, patch) in side.patches.iter().enumerate() {
            let mut position = std::collections::HashMap::new();
            for (k, strip) in patch.strips.iter().enumerate() {
                for &f in &strip.faces {
                    position.insert(f, k);
                }
            }
            for (k, strip) in patch.strips.iter().enumerate() {
                // signs[0]: sides the strip before touches; signs[1]: the strip after.
                let mut signs: [Vec<i8>; 2] = [Vec::new(), Vec::new()];
                for (i, &f) in strip.faces.iter().enumerate() {
                    let c = |g: u32| mesh.face_centroid(g);
                    let direction = match strip.faces.len() {
                        1 => {
                            let rungs: Vec<u32> = (0..4)
                                .map(|j| 4 * f + j)
                                .filter(|&h| mesh.edge_family[mesh.edge(h) as usize] != family)
                                .collect();
                            mid(rungs[1]) - mid(rungs[0])
                        }
                        n if i + 1 < n => c(strip.faces[i + 1]) - c(f),
                        _ => c(f) - c(strip.faces[i - 1]),
                    };
                    for h in (0..4).map(|j| 4 * f + j) {
                        let e = mesh.edge(h);
                        if mesh.edge_family[e as usize] != family || side.is_cut(e) {
                            continue;
                        }
                        let Some(t) = mesh.twin(h) else { continue };
                        let Some(&kg) = position.get(&mesh.face(t)) else { continue };
                        let which = if kg + 1 == k {
                            0
                        } else if kg == k + 1 {
                            1
                        } else {
                            continue;
                        };
                        let s = mesh.face_normal(f).dot(direction.cross(mid(h) - c(f)));
                        signs[which].push(if s > 0.0 { 1 } else { -1 });
                    }
                }
                for list in &mut signs {
                    list.sort_unstable();
                    list.dedup();
                }
                let at = format!("side {family:?} patch {pi} ({} strips) strip {k}", patch.strips.len());
                if signs[0].len() > 1 {
                    return Err(format!("{at}: the strip before touches it on both sides"));
                }
                if signs[1].len() > 1 {
                    return Err(format!("{at}: the strip after touches it on both sides"));
                }
                if let ([a], [b]) = (&signs[0][..], &signs[1][..]) {
                    if a == b {
                        return Err(format!("{at}: the strips before and after touch it on the same side (a fold)"));
                    }
                }
            }
        }
    }
    Ok(())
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
