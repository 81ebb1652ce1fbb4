//! Specifications of the SDQ mesh model on real meshes: every valid mesh of the shared data
//! folder (skipped with a note when absent) and the project's own MIT-licensed copies in
//! `tests/data` (always present) build, with the properties recorded in SOURCES.md, a proper
//! edge colouring, and strips that cover every face once per family.

mod common;

use std::collections::BTreeMap;
use std::path::PathBuf;

use shellflow_nodes::mesh::{BuildOptions, Family, ImportOptions, SdqMesh, UChoice};

/// A row of the SOURCES.md table.
struct Expected {
    file: &'static str,
    vertices: usize,
    faces: usize,
    /// valence → number of singular (interior) vertices of that valence
    singular: &'static [(u32, usize)],
    loops: usize,
    genus: u32,
    /// bounding-box extents as recorded (rounded)
    bbox: [f64; 3],
    /// closed strips over both families, where recorded
    closed_strips: Option<usize>,
}

const TABLE: &[Expected] = &[
    Expected {
        file: "enneper_d6.obj",
        vertices: 427,
        faces: 378,
        singular: &[(6, 1)],
        loops: 1,
        genus: 0,
        bbox: [1.73, 1.99, 1.07],
        closed_strips: None,
    },
    Expected {
        file: "six_2xd6.off",
        vertices: 720,
        faces: 656,
        singular: &[(6, 2)],
        loops: 2,
        genus: 0,
        bbox: [37.0, 20.0, 9.4],
        closed_strips: Some(8),
    },
    Expected {
        file: "complete01_8xd6.obj",
        vertices: 860,
        faces: 768,
        singular: &[(6, 8)],
        loops: 6,
        genus: 0,
        bbox: [4.4, 4.4, 4.4],
        closed_strips: Some(24),
    },
    Expected {
        file: "costa_genus1.obj",
        vertices: 3518,
        faces: 3469,
        singular: &[],
        loops: 3,
        genus: 1,
        bbox: [127.0, 113.0, 80.0],
        closed_strips: Some(82),
    },
    Expected {
        file: "evolute_tube.obj",
        vertices: 1088,
        faces: 1024,
        singular: &[],
        loops: 2,
        genus: 0,
        bbox: [49.0, 63.0, 77.0],
        closed_strips: None,
    },
    Expected {
        file: "inspired_conjugate.off",
        vertices: 1749,
        faces: 1633,
        singular: &[],
        loops: 1,
        genus: 0,
        bbox: [42.0, 25.0, 12.0],
        closed_strips: None,
    },
    Expected {
        file: "bar2d_flat.off",
        vertices: 1111,
        faces: 1000,
        singular: &[],
        loops: 1,
        genus: 0,
        bbox: [50.0, 5.0, 0.0],
        closed_strips: None,
    },
    Expected {
        file: "wave_cablenet.obj",
        vertices: 441,
        faces: 400,
        singular: &[],
        loops: 1,
        genus: 0,
        bbox: [10.0, 10.0, 2.6],
        closed_strips: None,
    },
    Expected {
        file: "gnet1_annulus.obj",
        vertices: 1680,
        faces: 1600,
        singular: &[],
        loops: 2,
        genus: 0,
        bbox: [31.0, 24.0, 17.0],
        closed_strips: Some(20),
    },
    Expected {
        file: "conical1.obj",
        vertices: 1147,
        faces: 1080,
        singular: &[],
        loops: 1,
        genus: 0,
        bbox: [28.0, 30.0, 16.0],
        closed_strips: None,
    },
];

/// Every valid mesh we have: the shared folder's (if present) and the project's copies.
fn all_meshes() -> Vec<(PathBuf, SdqMesh)> {
    let mut paths = Vec::new();
    if let Some(dir) = common::shared_dir("sdq") {
        let mut shared: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
        shared.sort();
        paths.extend(shared);
    }
    let mut own: Vec<PathBuf> =
        std::fs::read_dir(common::repo_data().join("sdq")).unwrap().map(|e| e.unwrap().path()).collect();
    own.sort();
    paths.extend(own);
    paths
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "obj" || e == "off"))
        .map(|p| {
            let m = common::load(&p).unwrap_or_else(|e| panic!("{} should build: {e}", p.display()));
            (p, m)
        })
        .collect()
}

fn check_row(m: &SdqMesh, row: &Expected, what: &str) {
    assert_eq!((m.num_vertices(), m.num_faces()), (row.vertices, row.faces), "{what}: V/F");
    let mut sing = BTreeMap::new();
    for s in &m.singularities {
        *sing.entry(s.valence).or_insert(0usize) += 1;
    }
    assert_eq!(sing, row.singular.iter().copied().collect::<BTreeMap<_, _>>(), "{what}: singularities");
    assert_eq!(m.boundary_loops.len(), row.loops, "{what}: boundary loops");
    assert_eq!(m.genus, row.genus, "{what}: genus");
    assert_eq!(m.components, 1, "{what}: components");
    let (lo, hi) = m.bbox();
    let ext = hi - lo;
    for (got, want) in ext.to_array().into_iter().zip(row.bbox) {
        assert!((got - want).abs() <= 0.025 * want + 0.05, "{what}: bbox {ext:?} vs {:?}", row.bbox);
    }
    if let Some(c) = row.closed_strips {
        let closed: usize = Family::BOTH.iter().map(|&f| m.strips(f).iter().filter(|s| s.closed).count()).sum();
        assert_eq!(closed, c, "{what}: closed strips");
    }
}

#[test]
fn every_shared_sdq_mesh_builds_with_the_properties_recorded_in_sources_md() {
    let Some(dir) = common::shared_dir("sdq") else { return };
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".obj") || n.ends_with(".off"))
        .collect();
    files.sort();
    for name in &files {
        let row = TABLE.iter().find(|r| r.file == name).unwrap_or_else(|| panic!("{name} is not in the test table"));
        let m = common::load(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        check_row(&m, row, name);
    }
    assert_eq!(files.len(), TABLE.len(), "every table row has its file");
}

#[test]
fn the_projects_own_mesh_copies_build_with_the_same_properties() {
    let dir = common::repo_data().join("sdq");
    let mut n = 0;
    for row in TABLE {
        let p = dir.join(row.file);
        if p.exists() {
            let m = common::load(&p).unwrap_or_else(|e| panic!("{}: {e}", row.file));
            check_row(&m, row, row.file);
            n += 1;
        }
    }
    assert_eq!(n, 6, "the six MIT-licensed meshes are in tests/data/sdq");
}

#[test]
fn edge_colouring_is_proper_opposite_edges_equal_and_neighbours_differ() {
    for (p, m) in all_meshes() {
        for f in 0..m.num_faces() as u32 {
            let fam = |k: u32| m.edge_family[m.edge(4 * f + k) as usize];
            for k in 0..4 {
                assert_eq!(fam(k), fam((k + 2) % 4), "{}: face {f}", p.display());
                assert_ne!(fam(k), fam((k + 1) % 4), "{}: face {f}", p.display());
            }
        }
    }
}

#[test]
fn strips_cover_every_face_exactly_once_per_family() {
    for (p, m) in all_meshes() {
        for family in Family::BOTH {
            let mut seen = vec![0u32; m.num_faces()];
            for (si, s) in m.strips(family).iter().enumerate() {
                for (pos, &f) in s.faces.iter().enumerate() {
                    seen[f as usize] += 1;
                    assert_eq!(m.strip_of(family, f), (si, pos), "{}: strip_of", p.display());
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "{}: {family:?} strips cover each face once", p.display());
        }
    }
}

#[test]
fn strip_rungs_are_edges_of_the_other_colour_joining_consecutive_faces() {
    for (p, m) in all_meshes() {
        for family in Family::BOTH {
            for s in m.strips(family) {
                let n = s.faces.len();
                assert_eq!(s.rungs.len(), if s.closed { n } else { n + 1 }, "{}", p.display());
                let m = &m;
                let face_edges = |f: u32| (0..4).map(|k| m.edge(4 * f + k)).collect::<Vec<_>>();
                for (i, &e) in s.rungs.iter().enumerate() {
                    assert_eq!(m.edge_family[e as usize], family.other(), "{}: rung colour", p.display());
                    let after = if i < n { Some(s.faces[i]) } else { None };
                    let before = if i > 0 {
                        Some(s.faces[i - 1])
                    } else if s.closed {
                        Some(s.faces[n - 1])
                    } else {
                        None
                    };
                    for f in [after, before].into_iter().flatten() {
                        assert!(face_edges(f).contains(&e), "{}: rung {i} is an edge of its faces", p.display());
                    }
                    if !s.closed && (i == 0 || i == n) {
                        assert!(m.is_boundary_edge(e), "{}: open strips end on boundary rungs", p.display());
                    } else {
                        assert!(!m.is_boundary_edge(e), "{}: inner rungs are interior edges", p.display());
                    }
                }
            }
        }
    }
}

#[test]
fn singularities_are_interior_vertices_of_even_valence_other_than_four() {
    for (p, m) in all_meshes() {
        let mut expected = Vec::new();
        for v in 0..m.num_vertices() as u32 {
            if !m.is_boundary_vertex(v) && m.valence(v) != 4 {
                expected.push((v, m.valence(v)));
            }
        }
        let got: Vec<_> = m.singularities.iter().map(|s| (s.vertex, s.valence)).collect();
        assert_eq!(got, expected, "{}", p.display());
        assert!(got.iter().all(|&(_, val)| val % 2 == 0));
    }
}

#[test]
fn outgoing_half_edges_go_once_around_each_vertex_starting_at_the_boundary() {
    for (p, m) in all_meshes() {
        for v in 0..m.num_vertices() as u32 {
            let out: Vec<u32> = m.outgoing(v).collect();
            assert_eq!(out.len() as u32, m.valence(v), "{}: vertex {v}", p.display());
            assert!(out.iter().all(|&h| m.origin(h) == v));
            for w in out.windows(2) {
                assert_eq!(m.twin(m.prev(w[0])), Some(w[1]));
            }
            let first_on_boundary = m.twin(out[0]).is_none();
            assert_eq!(first_on_boundary, m.is_boundary_vertex(v));
            if m.is_boundary_vertex(v) {
                assert_eq!(m.twin(m.prev(*out.last().unwrap())), None, "ends at the other boundary edge");
            } else {
                assert_eq!(m.twin(m.prev(*out.last().unwrap())), Some(out[0]), "closes the cycle");
            }
        }
    }
}

#[test]
fn twins_edges_and_half_edges_agree() {
    for (p, m) in all_meshes() {
        for h in 0..m.num_half_edges() as u32 {
            assert_eq!(m.next(m.prev(h)), h);
            assert_eq!(m.target(h), m.origin(m.next(h)));
            assert_eq!(m.face(h), h / 4);
            let e = m.edge(h);
            let [a, b] = m.edges[e as usize];
            assert_eq!([a, b], {
                let mut s = [m.origin(h), m.target(h)];
                s.sort();
                s
            });
            match m.twin(h) {
                Some(t) => {
                    assert_eq!(m.twin(t), Some(h));
                    assert_eq!((m.origin(t), m.target(t)), (m.target(h), m.origin(h)), "{}", p.display());
                    assert_eq!(m.edge(t), e);
                    assert!(!m.is_boundary_edge(e));
                }
                None => assert!(m.is_boundary_edge(e)),
            }
            let (h0, h1) = m.edge_half_edges(e);
            assert!(h0 == h || h1 == Some(h));
            assert_eq!(m.edge_between(m.origin(h), m.target(h)), Some(e));
        }
    }
}

#[test]
fn boundary_loops_are_cycles_of_boundary_half_edges_whose_counts_fit_euler() {
    for (p, m) in all_meshes() {
        let mut total = 0;
        for lp in &m.boundary_loops {
            for (i, &h) in lp.iter().enumerate() {
                assert_eq!(m.twin(h), None);
                assert_eq!(m.target(h), m.origin(lp[(i + 1) % lp.len()]), "{}", p.display());
            }
            total += lp.len();
        }
        let boundary_edges = (0..m.num_edges() as u32).filter(|&e| m.is_boundary_edge(e)).count();
        assert_eq!(total, boundary_edges);
        let chi = m.num_vertices() as i64 - m.num_edges() as i64 + m.num_faces() as i64;
        assert_eq!(chi, 2 - 2 * m.genus as i64 - m.boundary_loops.len() as i64, "{}", p.display());
    }
}

#[test]
fn vertices_keep_their_file_numbers_and_the_enneper_d6_is_file_vertex_201() {
    let Some(path) = common::shared_file("sdq/enneper_d6.obj") else { return };
    let m = common::load(&path).unwrap();
    assert_eq!(m.vertex_source, (0..427).collect::<Vec<u32>>());
    assert_eq!(m.singularities.len(), 1);
    assert_eq!(m.file_vertex(m.singularities[0].vertex), 201, "OBJ vertex 202, 0-based 201");
}

#[test]
fn enneper_d6_separatrices_run_straight_eight_edges_to_the_boundary_keeping_their_colour() {
    let Some(path) = common::shared_file("sdq/enneper_d6.obj") else { return };
    let m = common::load(&path).unwrap();
    let d6 = m.singularities[0].vertex;
    let mut per_family = BTreeMap::new();
    for h in m.outgoing(d6) {
        let family = m.edge_family[m.edge(h) as usize];
        let mut cur = h;
        let mut len = 1;
        while let Some(n) = m.straight(cur) {
            assert_eq!(m.edge_family[m.edge(n) as usize], family, "straight on keeps the colour");
            cur = n;
            len += 1;
            assert!(len < 1000);
        }
        assert!(m.is_boundary_vertex(m.target(cur)), "ends on the boundary");
        assert_eq!(len, 8);
        *per_family.entry(family).or_insert(0) += 1;
    }
    assert_eq!(per_family, BTreeMap::from([(Family::U, 3), (Family::V, 3)]));
}

#[test]
fn straight_is_none_at_boundary_and_singular_vertices_and_opposite_at_regular_ones() {
    for (p, m) in all_meshes() {
        for h in 0..m.num_half_edges() as u32 {
            let b = m.target(h);
            match m.straight(h) {
                None => assert!(m.is_boundary_vertex(b) || m.valence(b) != 4, "{}", p.display()),
                Some(n) => {
                    assert_eq!(m.origin(n), b);
                    // at a valence-4 vertex the straight edge is two steps round from the one we came by
                    let out: Vec<u32> = m.outgoing(b).collect();
                    let back = m.twin(h).expect("interior vertex");
                    let i = out.iter().position(|&o| o == back).unwrap();
                    assert_eq!(out[(i + 2) % 4], n);
                }
            }
        }
    }
}

#[test]
fn u_choice_first_makes_the_first_edge_of_each_components_lowest_face_u() {
    // two grids side by side, not connected; the second's first face starts on a "vertical" edge
    let mut raw = common::grid(3, 2);
    let g2 = common::grid(2, 2);
    let off = raw.positions.len() as u32;
    raw.positions.extend(g2.positions.iter().map(|p| *p + glam::DVec3::new(10.0, 0.0, 0.0)));
    raw.faces.extend(g2.faces.iter().map(|f| vec![f[1] + off, f[2] + off, f[3] + off, f[0] + off]));
    let first = SdqMesh::build(raw.clone(), &BuildOptions { u: UChoice::First }).unwrap();
    let second = SdqMesh::build(raw, &BuildOptions { u: UChoice::Second }).unwrap();
    assert_eq!(first.components, 2);
    for lowest in [0u32, 6] {
        assert_eq!(first.edge_family[first.edge(4 * lowest) as usize], Family::U);
        assert_eq!(second.edge_family[second.edge(4 * lowest) as usize], Family::V);
    }
    for e in 0..first.num_edges() {
        assert_eq!(first.edge_family[e], second.edge_family[e].other());
    }
    assert_eq!(first.strips(Family::U), second.strips(Family::V));
    assert_eq!(first.strips(Family::V), second.strips(Family::U));
}

#[test]
fn a_flat_grid_has_strips_along_both_directions_and_normals_facing_up() {
    let m = SdqMesh::build(common::grid(5, 3), &BuildOptions::default()).unwrap();
    // face 0's edge 0 runs along x, so U edges run along x and U strips run along x
    assert_eq!(m.strips(Family::U).len(), 3);
    assert_eq!(m.strips(Family::V).len(), 5);
    assert_eq!(m.strips(Family::U)[0].faces, vec![0, 1, 2, 3, 4]);
    assert_eq!(m.strips(Family::V)[0].faces, vec![0, 5, 10]);
    assert!(m.strips(Family::U).iter().all(|s| !s.closed && s.rungs.len() == 6));
    for f in 0..m.num_faces() as u32 {
        assert!((m.face_normal(f) - glam::DVec3::Z).length() < 1e-12);
    }
    assert_eq!(m.face_centroid(0), glam::DVec3::new(0.5, 0.5, 0.0));
    assert_eq!(m.bbox(), (glam::DVec3::ZERO, glam::DVec3::new(5.0, 3.0, 0.0)));
    assert_eq!((m.genus, m.components, m.boundary_loops.len()), (0, 1, 1));
    assert_eq!(m.boundary_loops[0].len(), 16);
}

#[test]
fn a_ring_of_quads_is_one_closed_strip_and_a_tube_with_two_boundary_loops() {
    let m = SdqMesh::build(common::ring(7), &BuildOptions::default()).unwrap();
    let closed: Vec<&shellflow_nodes::mesh::Strip> =
        Family::BOTH.iter().flat_map(|&f| m.strips(f)).filter(|s| s.closed).collect();
    assert_eq!(closed.len(), 1);
    assert_eq!(closed[0].faces.len(), 7);
    assert_eq!(closed[0].rungs.len(), 7);
    assert_eq!((m.genus, m.boundary_loops.len()), (0, 2));
}

#[test]
fn flat_bar_normals_all_face_the_same_way() {
    let Some(path) = common::shared_file("sdq/bar2d_flat.off") else { return };
    let m = common::load(&path).unwrap();
    let n0 = m.face_normal(0);
    assert!((n0.z.abs() - 1.0).abs() < 1e-9);
    assert!((0..m.num_faces() as u32).all(|f| m.face_normal(f).dot(n0) > 0.999));
}

#[test]
fn import_options_scale_and_fit_the_mesh() {
    let p = common::repo_data().join("sdq/wave_cablenet.obj");
    let scaled = common::load_with(&p, &ImportOptions { scale: 100.0, ..Default::default() }).unwrap();
    let (lo, hi) = scaled.bbox();
    assert!(((hi - lo).x - 1000.0).abs() < 1e-6);
    let fitted = common::load_with(&p, &ImportOptions { fit_mm: Some(300.0), ..Default::default() }).unwrap();
    let (lo, hi) = fitted.bbox();
    assert!(((hi - lo).max_element() - 300.0).abs() < 1e-9);
}

#[test]
fn a_mesh_serializes_as_its_primary_data_and_rebuilds_identically() {
    let p = common::repo_data().join("sdq/complete01_8xd6.obj");
    let m = common::load_with(&p, &ImportOptions { u: UChoice::Second, ..Default::default() }).unwrap();
    let json = serde_json::to_string(&m).unwrap();
    let back: SdqMesh = serde_json::from_str(&json).unwrap();
    assert_eq!(back, m);
    assert_eq!(back.u, UChoice::Second);
    assert!(!json.contains("twins") && !json.contains("strips"), "derived tables are not stored");
}

#[test]
fn a_d2_vertex_is_a_singularity_with_one_edge_of_each_colour_and_does_not_end_strips() {
    // two quads folded around vertex 0: both of its edges are shared, so it is interior with
    // two faces (a D2, as found around umbilics)
    let raw = shellflow_nodes::mesh::RawMesh {
        positions: vec![
            glam::DVec3::new(0.0, 0.0, 0.0),
            glam::DVec3::new(1.0, 0.0, 0.0),
            glam::DVec3::new(1.0, 1.0, 0.0),
            glam::DVec3::new(0.0, 1.0, 0.0),
            glam::DVec3::new(-1.0, -1.0, 0.0),
        ],
        faces: vec![vec![0, 1, 2, 3], vec![0, 3, 4, 1]],
    };
    let m = SdqMesh::build(raw, &BuildOptions::default()).unwrap();
    assert_eq!(m.singularities, vec![shellflow_nodes::mesh::Singularity { vertex: 0, valence: 2 }]);
    assert!(!m.is_boundary_vertex(0));
    let colours: Vec<Family> = m.outgoing(0).map(|h| m.edge_family[m.edge(h) as usize]).collect();
    assert_eq!(colours.len(), 2);
    assert_ne!(colours[0], colours[1]);
    for family in Family::BOTH {
        let strips = m.strips(family);
        assert_eq!(strips.len(), 1, "the two faces form one strip of each family, through the D2");
        assert_eq!(strips[0].faces.len(), 2);
        assert!(!strips[0].closed);
    }
    assert_eq!((m.genus, m.boundary_loops.len(), m.boundary_loops[0].len()), (0, 1, 4));
}
