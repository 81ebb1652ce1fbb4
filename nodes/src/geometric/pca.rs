//! Principal component analysis of a point set: the eigenvectors of its covariance (a 3 × 3
//! symmetric matrix, diagonalised with cyclic Jacobi rotations) and the point set's extent along
//! each of them.
//!
//! The extents are what the size cut compares with the robot's box: the length of the point
//! set's bounding box in the frame of its principal axes (the paper's "maximum extent of each
//! patch using PCA"). That box is not the smallest enclosing box, only a well-defined and
//! orientation-independent one. This module knows nothing about meshes or patches.

use glam::DVec3;

/// The principal frame of a point set and its extents, largest extent first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Principal {
    /// The mean of the points.
    pub center: DVec3,
    /// Unit principal axes, orthonormal, ordered by `extents` (largest first).
    pub axes: [DVec3; 3],
    /// `max − min` of the points projected on each axis, largest first.
    pub extents: [f64; 3],
    /// The covariance eigenvalue of each axis (same order as `axes`).
    pub variances: [f64; 3],
}

/// The eigen-decomposition of a symmetric 3 × 3 matrix `m` (row-major; only the upper triangle
/// is read): eigenvalues and unit eigenvectors (columns), in no particular order. Cyclic Jacobi
/// rotations until the off-diagonal part is below `1e-15` of the matrix norm, at most 64 sweeps
/// (it converges quadratically; a handful of sweeps suffice).
pub fn symmetric_eigen(m: [[f64; 3]; 3]) -> ([f64; 3], [DVec3; 3]) {
    let mut a = [[m[0][0], m[0][1], m[0][2]], [m[0][1], m[1][1], m[1][2]], [m[0][2], m[1][2], m[2][2]]];
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let norm: f64 = a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 && norm.is_finite() {
        for _sweep in 0..64 {
            let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
            if off.sqrt() <= 1e-15 * norm {
                break;
            }
            for (p, q) in [(0, 1), (0, 2), (1, 2)] {
                if a[p][q] == 0.0 {
                    continue;
                }
                // The rotation that zeroes a[p][q] (Golub & Van Loan, Algorithm 8.4.1).
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (rp, rq) = (a[p], a[q]);
                a[p] = [0, 1, 2].map(|k| c * rp[k] - s * rq[k]);
                a[q] = [0, 1, 2].map(|k| s * rp[k] + c * rq[k]);
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let values = [a[0][0], a[1][1], a[2][2]];
    let vectors = [0, 1, 2].map(|j| DVec3::new(v[0][j], v[1][j], v[2][j]).normalize_or_zero());
    (values, vectors)
}

/// The principal frame and extents of `points` (see the module docs). For fewer than two
/// distinct points the axes are the coordinate axes and the extents zero. Non-finite points
/// are the caller's business (they make every extent NaN).
pub fn principal(points: impl Iterator<Item = DVec3> + Clone) -> Principal {
    let (mut n, mut sum) = (0usize, DVec3::ZERO);
    for p in points.clone() {
        n += 1;
        sum += p;
    }
    if n == 0 {
        return Principal {
            center: DVec3::ZERO,
            axes: [DVec3::X, DVec3::Y, DVec3::Z],
            extents: [0.0; 3],
            variances: [0.0; 3],
        };
    }
    let center = sum / n as f64;
    let mut c = [[0.0f64; 3]; 3];
    for p in points.clone() {
        let d = (p - center).to_array();
        for i in 0..3 {
            for j in i..3 {
                c[i][j] += d[i] * d[j];
            }
        }
    }
    for row in c.iter_mut() {
        for x in row.iter_mut() {
            *x /= n as f64;
        }
    }
    let (values, mut axes) = symmetric_eigen(c);
    // Make the frame right-handed and each axis point to a positive hemisphere (deterministic).
    for a in axes.iter_mut() {
        let k = if a.x.abs() >= a.y.abs() && a.x.abs() >= a.z.abs() {
            a.x
        } else if a.y.abs() >= a.z.abs() {
            a.y
        } else {
            a.z
        };
        if k < 0.0 {
            *a = -*a;
        }
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        let d = p - center;
        for k in 0..3 {
            let x = d.dot(axes[k]);
            lo[k] = lo[k].min(x);
            hi[k] = hi[k].max(x);
        }
    }
    let mut order = [0usize, 1, 2];
    let ext = [0, 1, 2].map(|k| (hi[k] - lo[k]).max(0.0));
    order.sort_by(|&i, &j| ext[j].total_cmp(&ext[i]).then(values[j].total_cmp(&values[i])));
    Principal {
        center,
        axes: order.map(|k| axes[k]),
        extents: order.map(|k| ext[k]),
        variances: order.map(|k| values[k]),
    }
}

/// Whether extents (largest first) fit a box of dimensions `box_sorted` (largest first): each
/// extent at most the box dimension of the same rank, within [`within`]'s tolerance. Rank against
/// rank is the right test for a box the piece may be turned in: the largest extent goes along
/// the longest box side.
pub fn fits(extents: &[f64; 3], box_sorted: &[f64; 3]) -> bool {
    (0..3).all(|k| within(extents[k], box_sorted[k]))
}

/// The relative tolerance of every bound comparison: one part per million. Far below any print
/// tolerance (0.5 µm on 500 mm), and above the rounding of mesh files written with 6
/// significant digits (a 25-quad piece of a file grid can measure 500.0004 mm).
pub const TOLERANCE: f64 = 1e-6;

/// `x ≤ bound` up to [`TOLERANCE`] relative (and `1e-9` absolute).
#[inline]
pub fn within(x: f64, bound: f64) -> bool {
    x <= bound * (1.0 + TOLERANCE) + 1e-9
}

/// A box's dimensions sorted largest first.
pub fn sorted_box(box_mm: [f64; 3]) -> [f64; 3] {
    let mut b = box_mm;
    b.sort_by(|x, y| y.total_cmp(x));
    b
}
