//! The smallest spherical cap around a set of directions: the orientation that minimises the
//! largest tilt of a piece's print directions from the vertical.
//!
//! A piece printed with its axis `u` pointing up tilts each print direction `T` by the angle
//! between `T` and `u`; the axis minimising the largest of those angles is the centre of the
//! smallest spherical cap holding every `T`, and the cap's angular radius is that largest tilt.
//! For unit vectors whose smallest cap is less than a hemisphere, its axis is the direction of
//! the centre of the smallest Euclidean ball enclosing them (for a ball centred at `r·u` the
//! largest squared distance is `1 + r² − 2r·min(u·T)`, smallest at `r = min(u·T)`, where it is
//! `1 − min(u·T)²`; so the best ball maximises `min(u·T)`, which is the best cap). The ball is
//! found with Welzl's randomised incremental algorithm in its iterative form (each recursion
//! adds a point to the support set, so the depth is at most four; expected linear time after a
//! shuffle with a fixed seed, so results are deterministic).
//!
//! When the directions surround the origin (no cap smaller than a hemisphere holds them), the
//! ball's centre is at or near the origin and its direction means little: the cap reported is
//! then around the normalised mean direction (or `+z`), with the radius it needs, which is at
//! least 90°.
//!
//! The `miniball` crate computes Euclidean balls too, but pulls nalgebra without the feature
//! that makes `f64` usable, and says nothing about caps; this module is the one place the
//! orientation rule lives. It knows nothing of meshes, pieces or cuts.

use glam::DVec3;

/// A spherical cap: every direction within `radius_deg` of `axis`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cap {
    /// Unit axis.
    pub axis: DVec3,
    /// Angular radius, degrees (0 for a single direction, 180 at most).
    pub radius_deg: f64,
}

impl Cap {
    /// The angle between `d` and the axis, degrees (accurate near 0 and 180°).
    pub fn angle_deg(&self, d: DVec3) -> f64 {
        angle_deg(self.axis, d)
    }

    /// Whether the cap holds `d` (with a small angular tolerance).
    pub fn contains(&self, d: DVec3) -> bool {
        self.angle_deg(d) <= self.radius_deg + ANGLE_EPS_DEG
    }
}

/// Angles closer than this are equal, degrees.
pub const ANGLE_EPS_DEG: f64 = 1e-9;

/// The angle between two vectors in degrees (accurate near 0 and 180°).
pub fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

/// A Euclidean ball: centre and squared radius.
#[derive(Clone, Copy, Debug)]
struct Ball {
    centre: DVec3,
    r2: f64,
}

/// Relative slack of the containment test (the points are unit vectors, so distances are O(1)).
const BALL_EPS: f64 = 1e-12;

impl Ball {
    const EMPTY: Ball = Ball { centre: DVec3::ZERO, r2: -1.0 };

    fn contains(&self, p: DVec3) -> bool {
        self.r2 >= 0.0 && p.distance_squared(self.centre) <= self.r2 + BALL_EPS
    }
}

/// The smallest ball with all of `support` (at most four points) on its boundary; `None` when
/// the points are degenerate (collinear three, coplanar four).
fn circumball(support: &[DVec3]) -> Option<Ball> {
    match *support {
        [] => Some(Ball::EMPTY),
        [a] => Some(Ball { centre: a, r2: 0.0 }),
        [a, b] => {
            let c = 0.5 * (a + b);
            Some(Ball { centre: c, r2: a.distance_squared(c) })
        }
        [a, b, c] => {
            // Circumcentre in the plane of the triangle.
            let (u, v) = (b - a, c - a);
            let n = u.cross(v);
            let d = 2.0 * n.length_squared();
            if d <= 1e-24 {
                return None;
            }
            let x = (v.length_squared() * n.cross(u) + u.length_squared() * v.cross(n)) / d;
            Some(Ball { centre: a + x, r2: x.length_squared() })
        }
        [a, b, c, d] => {
            let (u, v, w) = (b - a, c - a, d - a);
            let det = 2.0 * u.dot(v.cross(w));
            if det.abs() <= 1e-18 {
                return None;
            }
            let x =
                (u.length_squared() * v.cross(w) + v.length_squared() * w.cross(u) + w.length_squared() * u.cross(v))
                    / det;
            Some(Ball { centre: a + x, r2: x.length_squared() })
        }
        _ => None,
    }
}

/// The ball of a support set, falling back to the largest ball of a subset when the set is
/// degenerate (a point of a degenerate set lies on the circle or sphere of the others).
fn support_ball(support: &[DVec3]) -> Ball {
    if let Some(b) = circumball(support) {
        return b;
    }
    let n = support.len();
    let mut best = Ball::EMPTY;
    for skip in 0..n {
        let sub: Vec<DVec3> = (0..n).filter(|&i| i != skip).map(|i| support[i]).collect();
        let b = support_ball(&sub);
        if support.iter().all(|&p| b.contains(p)) && (best.r2 < 0.0 || b.r2 < best.r2) {
            best = b;
        }
    }
    best
}

/// Welzl's algorithm, iterative form: the smallest ball enclosing `points[..end]` with `support`
/// on its boundary.
fn welzl(points: &[DVec3], end: usize, support: &mut Vec<DVec3>) -> Ball {
    let mut ball = support_ball(support);
    if support.len() == 4 {
        return ball;
    }
    for i in 0..end {
        if !ball.contains(points[i]) {
            support.push(points[i]);
            ball = welzl(points, i, support);
            support.pop();
        }
    }
    ball
}

/// The smallest cap holding every direction (module docs). Zero vectors are ignored; `None`
/// when no direction is left.
pub fn smallest_cap(directions: impl IntoIterator<Item = DVec3>) -> Option<Cap> {
    let mut points: Vec<DVec3> = directions.into_iter().filter_map(|d| d.try_normalize()).collect();
    if points.is_empty() {
        return None;
    }
    points.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap_or(std::cmp::Ordering::Equal));
    points.dedup_by(|a, b| a.distance_squared(*b) < 1e-24);
    let mut rng = fastrand::Rng::with_seed(0x5eed_cafe);
    rng.shuffle(&mut points);
    let ball = welzl(&points, points.len(), &mut Vec::with_capacity(4));
    let mean = points.iter().copied().sum::<DVec3>();
    let axis = ball
        .centre
        .try_normalize()
        .filter(|_| ball.centre.length() > 1e-9)
        .or_else(|| mean.try_normalize())
        .unwrap_or(DVec3::Z);
    let radius_deg = points.iter().map(|&p| angle_deg(axis, p)).fold(0.0, f64::max);
    Some(Cap { axis, radius_deg })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tilt_deg: f64, azimuth_deg: f64) -> DVec3 {
        let (t, a) = (tilt_deg.to_radians(), azimuth_deg.to_radians());
        DVec3::new(t.sin() * a.cos(), t.sin() * a.sin(), t.cos())
    }

    #[test]
    fn a_ring_of_directions_is_held_by_the_cap_around_its_centre() {
        let ring: Vec<DVec3> = (0..36).map(|k| dir(40.0, 10.0 * k as f64)).collect();
        let cap = smallest_cap(ring).unwrap();
        assert!(angle_deg(cap.axis, DVec3::Z) < 1e-6, "{cap:?}");
        assert!((cap.radius_deg - 40.0).abs() < 1e-6);
    }

    #[test]
    fn the_cap_minimises_the_largest_angle_better_than_the_mean() {
        // Many directions near +z and one far away: the mean sits near +z, the best axis halfway.
        let mut d: Vec<DVec3> = (0..100).map(|k| dir(1.0, 3.6 * k as f64)).collect();
        d.push(dir(80.0, 0.0));
        let cap = smallest_cap(d.clone()).unwrap();
        let mean = d.iter().copied().sum::<DVec3>().normalize();
        let worst_mean = d.iter().map(|&x| angle_deg(mean, x)).fold(0.0, f64::max);
        assert!(cap.radius_deg < 41.0, "{cap:?}");
        assert!(cap.radius_deg < worst_mean - 30.0);
        for x in &d {
            assert!(cap.contains(*x));
        }
    }

    #[test]
    fn the_cap_is_exact_on_random_sets_checked_by_local_search() {
        let mut rng = fastrand::Rng::with_seed(7);
        for _ in 0..50 {
            let n = 3 + rng.usize(..200);
            let spread = 10.0 + rng.f64() * 70.0;
            let d: Vec<DVec3> = (0..n).map(|_| dir(rng.f64() * spread, rng.f64() * 360.0)).collect();
            let cap = smallest_cap(d.clone()).unwrap();
            for x in &d {
                assert!(cap.contains(*x));
            }
            // No nearby axis does better.
            let worst = |u: DVec3| d.iter().map(|&x| angle_deg(u, x)).fold(0.0, f64::max);
            for k in 0..64 {
                let (t, a) = (0.2f64.to_radians(), (k as f64 * 5.625).to_radians());
                let (e1, e2) = (cap.axis.any_orthonormal_pair().0, cap.axis.any_orthonormal_pair().1);
                let u = (cap.axis * t.cos() + (e1 * a.cos() + e2 * a.sin()) * t.sin()).normalize();
                assert!(worst(u) >= cap.radius_deg - 1e-6, "axis {u} beats {cap:?}");
            }
        }
    }

    #[test]
    fn directions_all_around_need_more_than_a_hemisphere() {
        let d = vec![DVec3::X, -DVec3::X, DVec3::Y, -DVec3::Y, DVec3::Z, -DVec3::Z];
        let cap = smallest_cap(d).unwrap();
        assert!(cap.radius_deg >= 90.0);
        assert!(smallest_cap([DVec3::ZERO]).is_none());
        let one = smallest_cap([DVec3::new(0.0, 3.0, 0.0)]).unwrap();
        assert_eq!(one.radius_deg, 0.0);
        assert!((one.axis - DVec3::Y).length() < 1e-12);
    }
}
