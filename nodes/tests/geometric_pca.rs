//! Specifications of the principal component analysis the size cut measures patches with.

use glam::DVec3;
use shellflow_nodes::geometric::pca::{fits, principal, sorted_box, symmetric_eigen, within};

/// A small deterministic pseudo-random sequence in [−1, 1).
fn rand(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn jacobi_diagonalises_symmetric_matrices_into_orthonormal_eigenvectors() {
    let mut seed = 7u64;
    for _ in 0..200 {
        let [a, b, c, d, e, f] = [(); 6].map(|_| rand(&mut seed) * 10.0);
        let m = [[a, b, c], [b, d, e], [c, e, f]];
        let (values, vectors) = symmetric_eigen(m);
        for k in 0..3 {
            let v = vectors[k];
            let mv = DVec3::new(
                m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
                m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
            );
            assert!((mv - values[k] * v).length() < 1e-9, "{m:?}: {mv} vs {}", values[k] * v);
            assert!((v.length() - 1.0).abs() < 1e-12);
            for w in &vectors[..k] {
                assert!(v.dot(*w).abs() < 1e-9);
            }
        }
    }
    // Repeated eigenvalues and the zero matrix.
    let (values, _) = symmetric_eigen([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
    assert_eq!(values, [2.0, 2.0, 5.0]);
    let (values, vectors) = symmetric_eigen([[0.0; 3]; 3]);
    assert_eq!(values, [0.0; 3]);
    assert_eq!(vectors, [DVec3::X, DVec3::Y, DVec3::Z]);
}

#[test]
fn the_extents_of_a_turned_box_of_points_are_its_sides_largest_first() {
    // The corners and a grid on the faces of a 400 × 250 × 30 box, turned and moved.
    let rot = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1);
    let mut pts = Vec::new();
    for i in 0..=10 {
        for j in 0..=10 {
            for k in [0, 1] {
                let p = DVec3::new(400.0 * i as f64 / 10.0, 250.0 * j as f64 / 10.0, 30.0 * k as f64);
                pts.push(rot * p + DVec3::new(1000.0, -50.0, 7.0));
            }
        }
    }
    let pr = principal(pts.iter().copied());
    for (e, want) in pr.extents.iter().zip([400.0, 250.0, 30.0]) {
        assert!((e - want).abs() < 1e-6, "{:?}", pr.extents);
    }
    for (a, want) in pr.axes.iter().zip([DVec3::X, DVec3::Y, DVec3::Z]) {
        assert!(a.dot(rot * want).abs() > 1.0 - 1e-9, "{a} vs {}", rot * want);
    }
    assert!(pr.axes[0].cross(pr.axes[1]).dot(pr.axes[2]).abs() > 1.0 - 1e-9);
    assert!(pr.variances[0] >= pr.variances[1] && pr.variances[1] >= pr.variances[2]);
}

#[test]
fn degenerate_point_sets_have_zero_extents() {
    let none = principal(std::iter::empty());
    assert_eq!(none.extents, [0.0; 3]);
    let one = principal([DVec3::new(1.0, 2.0, 3.0)].into_iter());
    assert_eq!(one.extents, [0.0; 3]);
    let line = principal([DVec3::ZERO, DVec3::new(3.0, 4.0, 0.0), DVec3::new(6.0, 8.0, 0.0)].into_iter());
    assert!((line.extents[0] - 10.0).abs() < 1e-12 && line.extents[1] < 1e-12 && line.extents[2] < 1e-12);
}

#[test]
fn a_piece_fits_when_each_extent_is_within_the_box_side_of_the_same_rank() {
    let b = sorted_box([300.0, 500.0, 400.0]);
    assert_eq!(b, [500.0, 400.0, 300.0]);
    assert!(fits(&[500.0, 400.0, 300.0], &b));
    assert!(fits(&[480.0, 390.0, 10.0], &b));
    assert!(!fits(&[450.0, 450.0, 10.0], &b), "the second extent needs the second side");
    assert!(!fits(&[501.0, 10.0, 10.0], &b));
    // One part per million of tolerance: below any print tolerance, above 6-digit file rounding.
    assert!(within(500.0004, 500.0));
    assert!(!within(500.01, 500.0));
}
