//! The ellipsoid patch around an umbilic: one D2, a disc, outward orientation across the fold,
//! points on the ellipsoid, curvature-line alignment, size, determinism and parameter checks.

use glam::DVec3;
use shellflow_nodes::generate::{ellipsoid_umbilic, inspect, GenerateError};
use shellflow_nodes::mesh::{BuildOptions, RawMesh, SdqMesh};

const AXES: [f64; 3] = [3.0, 2.0, 1.0];

fn corners(raw: &RawMesh, f: usize) -> [DVec3; 4] {
    let q = &raw.faces[f];
    [0, 1, 2, 3].map(|k| raw.positions[q[k] as usize])
}

fn face_normal(raw: &RawMesh, f: usize) -> DVec3 {
    let [a, b, c, d] = corners(raw, f);
    (c - a).cross(d - b).normalize()
}

fn extent(raw: &RawMesh) -> DVec3 {
    let lo = raw.positions.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
    let hi = raw.positions.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p));
    hi - lo
}

/// The scale factor the generator applied, recovered from any vertex (all lie on the scaled
/// ellipsoid `Σ (x_i / (k·A_i))² = 1`).
fn scale_of(raw: &RawMesh) -> f64 {
    let p = raw.positions[raw.positions.len() - 1];
    let q = p / DVec3::from_array(AXES);
    q.length()
}

#[test]
fn the_umbilic_patch_has_exactly_one_d2_at_vertex_zero() {
    for (extent, res) in [(0.3, 2), (0.6, 8), (1.0, 13)] {
        let t = inspect(&ellipsoid_umbilic(AXES, extent, res, 200.0).unwrap());
        assert_eq!(t.singular, vec![(0, 2)], "extent {extent}, resolution {res}");
    }
}

#[test]
fn the_umbilic_patch_is_an_all_quad_disc_with_the_documented_counts() {
    let r = 9usize;
    let raw = ellipsoid_umbilic(AXES, 0.7, r as u32, 200.0).unwrap();
    let t = inspect(&raw);
    assert!(t.all_quads);
    assert_eq!(t.faces, 2 * r * r);
    assert_eq!(t.vertices, (r + 1) + r * (2 * r + 1));
    assert_eq!(t.components, 1);
    assert_eq!(t.boundary_loops, 1);
    assert_eq!(t.euler, 1);
    assert_eq!(t.genus, Some(0));
    assert_eq!(t.non_manifold_edges, 0);
}

#[test]
fn the_d2_vertex_sits_on_the_umbilic_with_its_two_faces() {
    let raw = ellipsoid_umbilic(AXES, 0.5, 6, 200.0).unwrap();
    let k = scale_of(&raw);
    let (a, b, c): (f64, f64, f64) = (9.0, 4.0, 1.0);
    let umbilic = k * DVec3::new((a * (a - b) / (a - c)).sqrt(), 0.0, (c * (b - c) / (a - c)).sqrt());
    assert!((raw.positions[0] - umbilic).length() < 1e-9 * k);
    let around: Vec<_> = (0..raw.faces.len()).filter(|&f| raw.faces[f].contains(&0)).collect();
    assert_eq!(around.len(), 2);
}

#[test]
fn every_vertex_lies_on_the_ellipsoid() {
    let raw = ellipsoid_umbilic(AXES, 0.9, 10, 250.0).unwrap();
    let k = scale_of(&raw);
    for p in &raw.positions {
        let q = *p / (k * DVec3::from_array(AXES));
        assert!((q.length_squared() - 1.0).abs() < 1e-9, "{p}");
        assert!(p.x >= -1e-9 && p.z >= -1e-9, "patch stays in the quarter x ≥ 0, z ≥ 0: {p}");
    }
}

#[test]
fn faces_are_consistently_oriented_across_the_fold_and_face_outwards() {
    for extent in [0.2, 0.6, 1.0] {
        let raw = ellipsoid_umbilic(AXES, extent, 10, 200.0).unwrap();
        assert!(inspect(&raw).consistently_oriented);
        let k = scale_of(&raw);
        let axes = k * DVec3::from_array(AXES);
        for f in 0..raw.faces.len() {
            let centre = corners(&raw, f).iter().sum::<DVec3>() / 4.0;
            let outward = centre / (axes * axes);
            assert!(face_normal(&raw, f).dot(outward) > 0.0, "extent {extent}, face {f}");
        }
    }
}

#[test]
fn the_patch_validates_as_an_sdq_mesh_with_one_d2() {
    let raw = ellipsoid_umbilic(AXES, 0.6, 8, 200.0).unwrap();
    let mesh = SdqMesh::build(raw, &BuildOptions::default()).unwrap();
    assert_eq!(mesh.singularities.len(), 1);
    assert_eq!(mesh.singularities[0].valence, 2);
    assert_eq!(mesh.boundary_loops.len(), 1);
    assert_eq!(mesh.genus, 0);
}

#[test]
fn quads_follow_curvature_lines_so_they_are_planar_and_right_angled_in_the_limit() {
    // Confocal coordinates are orthogonal and conjugate: the relative twist of a quad and the
    // cosine of its corner angles both fall with the mesh size (away from the umbilic).
    let measure = |res: u32| {
        let raw = ellipsoid_umbilic(AXES, 0.8, res, 200.0).unwrap();
        let mut twist = Vec::new();
        let mut cos = Vec::new();
        for (f, q) in raw.faces.iter().enumerate() {
            if q.contains(&0) {
                continue;
            }
            let [a, b, c, d] = corners(&raw, f);
            let h = ((b - a).length() + (c - b).length() + (d - c).length() + (a - d).length()) / 4.0;
            twist.push((a - b + c - d).dot(face_normal(&raw, f)).abs() / (h * h));
            cos.push((b - a).normalize().dot((d - a).normalize()).abs());
        }
        twist.sort_by(f64::total_cmp);
        cos.sort_by(f64::total_cmp);
        (twist[twist.len() / 2], cos[cos.len() / 2])
    };
    let (t8, c8) = measure(8);
    let (t32, c32) = measure(32);
    assert!(t32 < 0.4 * t8, "twist {t8} -> {t32}");
    assert!(c32 < 0.05 && c32 <= c8 + 1e-12, "cos {c8} -> {c32}");
}

#[test]
fn the_largest_extent_is_size_mm() {
    for size in [10.0, 200.0, 999.0] {
        let e = extent(&ellipsoid_umbilic(AXES, 0.6, 7, size).unwrap());
        assert!((e.max_element() - size).abs() < 1e-9 * size);
    }
}

#[test]
fn the_patch_is_deterministic() {
    let a = ellipsoid_umbilic([5.0, 3.0, 2.0], 0.55, 11, 300.0).unwrap();
    let b = ellipsoid_umbilic([5.0, 3.0, 2.0], 0.55, 11, 300.0).unwrap();
    assert_eq!(a, b);
}

#[test]
fn bad_parameters_are_refused_with_a_typed_error() {
    let bad = [
        ellipsoid_umbilic([2.0, 3.0, 1.0], 0.5, 8, 200.0),
        ellipsoid_umbilic([3.0, 2.0, 2.0], 0.5, 8, 200.0),
        ellipsoid_umbilic([3.0, 3.0, 3.0], 0.5, 8, 200.0),
        ellipsoid_umbilic([3.0, 2.0, 0.0], 0.5, 8, 200.0),
        ellipsoid_umbilic([3.0, 2.0, -1.0], 0.5, 8, 200.0),
        ellipsoid_umbilic([f64::NAN, 2.0, 1.0], 0.5, 8, 200.0),
        ellipsoid_umbilic(AXES, 0.0, 8, 200.0),
        ellipsoid_umbilic(AXES, 1.5, 8, 200.0),
        ellipsoid_umbilic(AXES, f64::NAN, 8, 200.0),
        ellipsoid_umbilic(AXES, 0.5, 0, 200.0),
        ellipsoid_umbilic(AXES, 0.5, 8, 0.0),
        ellipsoid_umbilic(AXES, 0.5, 8, f64::INFINITY),
    ];
    for r in bad {
        match r {
            Err(GenerateError::InvalidParameter { generator, .. }) => {
                assert_eq!(generator, "ellipsoid_umbilic")
            }
            other => panic!("expected a parameter error, got {other:?}"),
        }
    }
}
