//! Quad midpoint refinement: counts, numbering, preserved singularities, topology and U choice,
//! errors, determinism, and speed.

use glam::DVec3;
use shellflow_nodes::generate::{catenoid, ellipsoid_umbilic, enneper, inspect, refine, torus, GenerateError};
use shellflow_nodes::mesh::{BuildOptions, Family, RawMesh, SdqMesh};

fn build(raw: RawMesh) -> SdqMesh {
    SdqMesh::build(raw, &BuildOptions::default()).unwrap()
}

fn samples() -> Vec<(&'static str, RawMesh)> {
    vec![
        ("enneper 2", enneper(2, 300.0, 5).unwrap()),
        ("enneper 3", enneper(3, 300.0, 4).unwrap()),
        ("ellipsoid", ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 5, 200.0).unwrap()),
        ("catenoid", catenoid(40.0, 120.0, 12, 5).unwrap()),
        ("torus", torus(100.0, 30.0, 12, 6).unwrap()),
    ]
}

#[test]
fn refine_makes_four_faces_per_face_and_one_vertex_per_vertex_edge_and_face() {
    for (name, raw) in samples() {
        let before = inspect(&raw);
        let after = inspect(&refine(&raw).unwrap());
        assert_eq!(after.faces, 4 * before.faces, "{name}");
        assert_eq!(after.vertices, before.vertices + before.edges + before.faces, "{name}");
        assert_eq!(after.edges, 2 * before.edges + 4 * before.faces, "{name}");
        assert!(after.all_quads && after.consistently_oriented, "{name}");
    }
}

#[test]
fn refine_keeps_singularities_boundary_loops_and_genus() {
    for (name, raw) in samples() {
        let before = inspect(&raw);
        let after = inspect(&refine(&raw).unwrap());
        assert_eq!(after.singular, before.singular, "{name}");
        assert_eq!(after.boundary_loops, before.boundary_loops, "{name}");
        assert_eq!(after.genus, before.genus, "{name}");
        assert_eq!(after.euler, before.euler, "{name}");
        let (m0, m1) = (build(raw.clone()), build(refine(&raw).unwrap()));
        assert_eq!(m1.singularities, m0.singularities, "{name}");
        assert_eq!(m1.genus, m0.genus, "{name}");
        assert_eq!(m1.boundary_loops.len(), m0.boundary_loops.len(), "{name}");
    }
}

#[test]
fn refined_face_4f_plus_k_starts_at_corner_k_and_runs_along_edge_k() {
    let raw = enneper(2, 300.0, 3).unwrap();
    let fine = refine(&raw).unwrap();
    for (f, q) in raw.faces.iter().enumerate() {
        let centre = q.iter().map(|&v| raw.positions[v as usize]).sum::<DVec3>() / 4.0;
        for k in 0..4 {
            let sub = &fine.faces[4 * f + k];
            assert_eq!(sub[0], q[k]);
            let a = raw.positions[q[k] as usize];
            let b = raw.positions[q[(k + 1) % 4] as usize];
            let z = raw.positions[q[(k + 3) % 4] as usize];
            assert!((fine.positions[sub[1] as usize] - 0.5 * (a + b)).length() < 1e-12);
            assert!((fine.positions[sub[2] as usize] - centre).length() < 1e-12);
            assert!((fine.positions[sub[3] as usize] - 0.5 * (z + a)).length() < 1e-12);
        }
    }
    // Original vertices keep their indices and positions.
    assert_eq!(&fine.positions[..raw.positions.len()], &raw.positions[..]);
}

#[test]
fn refine_keeps_the_default_u_family() {
    for (name, raw) in samples() {
        let coarse = build(raw.clone());
        let fine = build(refine(&raw).unwrap());
        for (f, q) in coarse.faces.iter().enumerate() {
            for k in 0..4 {
                let e0 = coarse.edge_between(q[k], q[(k + 1) % 4]).unwrap();
                let sub = fine.faces[4 * f + k];
                let e1 = fine.edge_between(sub[0], sub[1]).unwrap();
                assert_eq!(fine.edge_family[e1 as usize], coarse.edge_family[e0 as usize], "{name}: face {f} edge {k}");
            }
        }
        // Each strip is split in two lengthwise, and twice as long.
        for family in Family::BOTH {
            let (s0, s1) = (coarse.strips(family), fine.strips(family));
            assert_eq!(s1.len(), 2 * s0.len(), "{name} {family:?}");
        }
    }
}

#[test]
fn refining_twice_stays_sdq() {
    let raw = ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 3, 200.0).unwrap();
    let twice = refine(&refine(&raw).unwrap()).unwrap();
    assert_eq!(twice.faces.len(), 16 * raw.faces.len());
    let mesh = build(twice);
    assert_eq!(mesh.singularities.len(), 1);
    assert_eq!(mesh.singularities[0].valence, 2);
}

#[test]
fn refine_is_deterministic() {
    let raw = enneper(3, 300.0, 6).unwrap();
    assert_eq!(refine(&raw).unwrap(), refine(&raw).unwrap());
}

#[test]
fn refine_refuses_what_is_not_a_quad_mesh() {
    let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::ONE, DVec3::Z];
    let tri = RawMesh { positions: p.clone(), faces: vec![vec![0, 1, 2, 3], vec![1, 4, 2]] };
    assert_eq!(refine(&tri), Err(GenerateError::NotQuad { face: 1, sides: 3 }));
    let out = RawMesh { positions: p.clone(), faces: vec![vec![0, 1, 9, 3]] };
    assert_eq!(refine(&out), Err(GenerateError::VertexOutOfRange { face: 0, vertex: 9, vertices: 5 }));
    let rep = RawMesh { positions: p, faces: vec![vec![0, 1, 1, 3]] };
    assert_eq!(refine(&rep), Err(GenerateError::RepeatedVertex { face: 0, vertex: 1 }));
    assert_eq!(refine(&RawMesh::default()), Ok(RawMesh::default()));
}

/// `cargo test --release -p shellflow-nodes --test generate_refine -- --ignored --nocapture`
#[test]
#[ignore = "timing; run in release"]
fn refine_to_a_million_quads_takes_well_under_a_second_in_release() {
    let raw = enneper(2, 300.0, 205).unwrap();
    let start = std::time::Instant::now();
    let fine = refine(&raw).unwrap();
    let elapsed = start.elapsed();
    println!("refine: {} -> {} quads in {elapsed:?}", raw.faces.len(), fine.faces.len());
    assert!(fine.faces.len() >= 1_000_000);
    assert!(elapsed.as_secs_f64() < 0.5, "{elapsed:?}");
}
