//! The generalized Enneper surfaces: singularities, topology, orientation, size, embedding,
//! curvature-line alignment and parameter checks.

use glam::DVec3;
use shellflow_nodes::generate::GenerateError;
use shellflow_nodes::generate::{enneper, enneper_with_radius, height_field, inspect, HeightShape};
use shellflow_nodes::mesh::RawMesh;

fn extent(raw: &RawMesh) -> DVec3 {
    let lo = raw.positions.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
    let hi = raw.positions.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p));
    hi - lo
}

fn corners(raw: &RawMesh, f: usize) -> [DVec3; 4] {
    let q = &raw.faces[f];
    [0, 1, 2, 3].map(|k| raw.positions[q[k] as usize])
}

fn face_normal(raw: &RawMesh, f: usize) -> DVec3 {
    let [a, b, c, d] = corners(raw, f);
    (c - a).cross(d - b).normalize()
}

/// |(p0 − p1 + p2 − p3) · n| / h²: zero for a planar quad, → 0 with h on a conjugate net.
fn relative_twist(raw: &RawMesh, f: usize) -> f64 {
    let [a, b, c, d] = corners(raw, f);
    let h = ((b - a).length() + (c - b).length() + (d - c).length() + (a - d).length()) / 4.0;
    (a - b + c - d).dot(face_normal(raw, f)).abs() / (h * h)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The boundary as a closed vertex loop (assumes exactly one boundary loop).
fn boundary_loop(raw: &RawMesh) -> Vec<u32> {
    use std::collections::{HashMap, HashSet};
    let mut directed = HashSet::new();
    for q in &raw.faces {
        for k in 0..q.len() {
            directed.insert((q[k], q[(k + 1) % q.len()]));
        }
    }
    let next: HashMap<u32, u32> =
        directed.iter().filter(|(a, b)| !directed.contains(&(*b, *a))).map(|&(a, b)| (a, b)).collect();
    let start = *next.keys().min().unwrap();
    let mut lp = vec![start];
    let mut v = next[&start];
    while v != start {
        lp.push(v);
        v = next[&v];
    }
    assert_eq!(lp.len(), next.len(), "one boundary loop");
    lp
}

fn segments_cross(a: glam::DVec2, b: glam::DVec2, c: glam::DVec2, d: glam::DVec2) -> bool {
    let orient = |p: glam::DVec2, q: glam::DVec2, r: glam::DVec2| (q - p).perp_dot(r - p);
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    o1 * o2 < 0.0 && o3 * o4 < 0.0
}

#[test]
fn order_one_is_the_classical_enneper_surface_with_no_singularity() {
    let raw = enneper(1, 300.0, 8).unwrap();
    let t = inspect(&raw);
    assert!(t.singular.is_empty(), "{:?}", t.singular);
    assert_eq!(t.interior_valences.keys().copied().collect::<Vec<_>>(), vec![4]);
}

#[test]
fn order_two_has_exactly_one_d6_at_vertex_zero() {
    let raw = enneper(2, 300.0, 8).unwrap();
    let t = inspect(&raw);
    assert_eq!(t.singular, vec![(0, 6)]);
}

#[test]
fn order_three_has_exactly_one_d8_at_vertex_zero() {
    let raw = enneper(3, 300.0, 8).unwrap();
    let t = inspect(&raw);
    assert_eq!(t.singular, vec![(0, 8)]);
}

#[test]
fn higher_orders_have_one_vertex_of_valence_two_order_plus_two() {
    for order in 4..=6 {
        let t = inspect(&enneper(order, 100.0, 3).unwrap());
        assert_eq!(t.singular, vec![(0, 2 * order as usize + 2)], "order {order}");
    }
}

#[test]
fn enneper_is_an_all_quad_disc_with_the_documented_counts() {
    for order in 1..=3u32 {
        let r = 6u32;
        let raw = enneper(order, 300.0, r).unwrap();
        let t = inspect(&raw);
        let sectors = (2 * order + 2) as usize;
        let r = r as usize;
        assert!(t.all_quads);
        assert_eq!(t.faces, sectors * r * r);
        assert_eq!(t.vertices, 1 + sectors * r * (r + 1));
        assert_eq!(t.components, 1);
        assert_eq!(t.boundary_loops, 1);
        assert_eq!(t.euler, 1);
        assert_eq!(t.genus, Some(0));
        assert_eq!(t.non_manifold_edges, 0);
    }
}

#[test]
fn enneper_faces_are_consistently_oriented_and_face_up() {
    for order in 1..=3 {
        let raw = enneper(order, 300.0, 10).unwrap();
        assert!(inspect(&raw).consistently_oriented);
        for f in 0..raw.faces.len() {
            assert!(face_normal(&raw, f).z > 0.0, "order {order}, face {f}");
        }
    }
}

#[test]
fn enneper_largest_extent_is_size_mm() {
    for (order, size) in [(1, 50.0), (2, 300.0), (3, 1234.5)] {
        let e = extent(&enneper(order, size, 7).unwrap());
        assert!((e.max_element() - size).abs() < 1e-9 * size, "{e}");
    }
}

#[test]
fn enneper_is_a_graph_over_the_xy_plane_so_it_does_not_self_intersect() {
    for order in 1..=3 {
        let raw = enneper(order, 300.0, 8).unwrap();
        // Every face projects with positive orientation...
        for q in &raw.faces {
            let p: Vec<_> = q.iter().map(|&v| raw.positions[v as usize].truncate()).collect();
            let area: f64 = (0..4).map(|k| p[k].perp_dot(p[(k + 1) % 4])).sum();
            assert!(area > 0.0);
        }
        // ...and the boundary projects to a simple polygon, so the projection is one-to-one.
        let lp: Vec<_> = boundary_loop(&raw).iter().map(|&v| raw.positions[v as usize].truncate()).collect();
        let n = lp.len();
        for i in 0..n {
            for j in i + 2..n {
                if i == 0 && j == n - 1 {
                    continue;
                }
                assert!(
                    !segments_cross(lp[i], lp[(i + 1) % n], lp[j], lp[(j + 1) % n]),
                    "order {order}: boundary edges {i} and {j} cross"
                );
            }
        }
    }
}

#[test]
fn enneper_order_two_has_threefold_symmetry_about_z() {
    // Rotating by 120° about z maps the surface onto itself (z ↦ e^(2πi/3) z rotates X).
    let raw = enneper(2, 300.0, 6).unwrap();
    let rot = glam::DQuat::from_rotation_z(std::f64::consts::TAU / 3.0);
    let tol = 1e-6 * 300.0;
    for p in raw.positions.iter().step_by(7) {
        let q = rot * *p;
        let nearest = raw.positions.iter().map(|r| (*r - q).length()).fold(f64::INFINITY, f64::min);
        assert!(nearest < tol, "{p} rotated has no counterpart ({nearest})");
    }
}

#[test]
fn enneper_quads_follow_curvature_lines_so_they_flatten_under_refinement() {
    // On a conjugate (here principal) net the relative twist of a quad falls like h; on a grid
    // that is not conjugate it stays put. The wave height field is the control.
    let twist = |raw: &RawMesh| median((0..raw.faces.len()).map(|f| relative_twist(raw, f)).collect());
    let coarse = twist(&enneper(2, 300.0, 8).unwrap());
    let fine = twist(&enneper(2, 300.0, 32).unwrap());
    assert!(fine < 0.4 * coarse, "enneper twist {coarse} -> {fine}");
    let coarse = twist(&height_field(HeightShape::Wave, 16, 16, 300.0, 80.0).unwrap());
    let fine = twist(&height_field(HeightShape::Wave, 64, 64, 300.0, 80.0).unwrap());
    assert!(fine > 0.7 * coarse, "wave twist {coarse} -> {fine}");
}

#[test]
fn enneper_quad_corners_become_right_angles_away_from_the_singularity() {
    let raw = enneper(3, 300.0, 24).unwrap();
    let mut worst = Vec::new();
    for (f, q) in raw.faces.iter().enumerate() {
        if q.contains(&0) {
            continue;
        }
        let c = corners(&raw, f);
        let cos = (c[1] - c[0]).normalize().dot((c[3] - c[0]).normalize()).abs();
        worst.push(cos);
    }
    assert!(median(worst) < 0.02);
}

#[test]
fn enneper_is_deterministic() {
    let a = enneper(2, 300.0, 12).unwrap();
    let b = enneper(2, 300.0, 12).unwrap();
    assert_eq!(a, b);
    let bits = |m: &RawMesh| m.positions.iter().map(|p| p.to_array().map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn enneper_refuses_bad_parameters_with_a_typed_error() {
    let bad = [
        enneper(0, 300.0, 8),
        enneper(17, 300.0, 8),
        enneper(2, 0.0, 8),
        enneper(2, -1.0, 8),
        enneper(2, f64::NAN, 8),
        enneper(2, f64::INFINITY, 8),
        enneper(2, 300.0, 0),
        enneper(2, 300.0, 100_000),
        enneper_with_radius(2, 300.0, 8, 0.0),
        enneper_with_radius(2, 300.0, 8, 1.5),
        enneper_with_radius(2, 300.0, 8, f64::NAN),
    ];
    for r in bad {
        match r {
            Err(GenerateError::InvalidParameter { generator, .. }) => assert_eq!(generator, "enneper"),
            other => panic!("expected a parameter error, got {other:?}"),
        }
    }
    let msg = enneper(0, 300.0, 8).unwrap_err().to_string();
    assert!(msg.contains("order") && msg.contains('0'), "{msg}");
}

#[test]
fn a_smaller_radius_gives_a_flatter_surface() {
    let e = extent(&enneper_with_radius(2, 300.0, 8, 0.5).unwrap());
    let f = extent(&enneper(2, 300.0, 8).unwrap());
    assert!(e.z / e.x < f.z / f.x);
}
