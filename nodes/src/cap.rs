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

use glam::{DMat3, DVec3};

/// Default largest tilt of a print direction from the vertical after orientation, degrees.
pub const DEFAULT_MAX_TILT_DEG: f64 = 60.0;

/// The turn about `+z` laying the principal axis of the points' `xy` spread along `x` (the turn
/// `Orient` gives a piece after tilting its axis up: it changes no print angle).
pub fn principal_spin(points: impl Iterator<Item = DVec3>) -> DMat3 {
    let (mut n, mut mean) = (0.0, glam::DVec2::ZERO);
    let pts: Vec<glam::DVec2> = points.map(|p| p.truncate()).collect();
    for p in &pts {
        mean += *p;
        n += 1.0;
    }
    if n < 2.0 {
        return DMat3::IDENTITY;
    }
    mean /= n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in &pts {
        let d = *p - mean;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    DMat3::from_rotation_z(-theta)
}

/// The box (x, y, z extents) of `points` printed with `axis` up: turned by the shortest rotation
/// taking `axis` to `+z`, then by [`principal_spin`], as `Orient` places a piece.
pub fn oriented_extent(points: &[DVec3], axis: DVec3) -> [f64; 3] {
    let tilt = glam::DQuat::from_rotation_arc(axis.normalize(), DVec3::Z);
    let up: Vec<DVec3> = points.iter().map(|&p| tilt * p).collect();
    let spin = principal_spin(up.iter().copied());
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for p in &up {
        let q = spin * *p;
        lo = lo.min(q);
        hi = hi.max(q);
    }
    if lo.is_finite() {
        (hi - lo).to_array()
    } else {
        [0.0; 3]
    }
}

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

/// Which of the axes that keep every print direction within the tilt bound a piece is printed
/// along.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum OrientRule {
    /// The axis that leaves the piece's base (its first strip's side on the support) flattest:
    /// the least mean height of the base above its lowest point, so the least support under it.
    #[default]
    LeastSupport,
    /// The centre of the smallest cap: the least largest tilt.
    LeastTilt,
}

/// Steps of the search for the flattest base: rings every 2°, points about 2° apart on each,
/// then six halvings around the best (to 1/32°).
const SEARCH_STEP_DEG: f64 = 2.0;

/// What the support under a piece costs for an axis: what [`print_axis`] minimises.
pub struct SupportEstimate<'a> {
    /// The base: the first strip's side on the support, in print order.
    pub base: &'a [DVec3],
    /// Wall points with their print directions (samples of the whole piece).
    pub samples: &'a [(DVec3, DVec3)],
    /// The tool, kept clear of the plate.
    pub tool: &'a crate::tool::ToolModel,
    /// The least height of the base above the plate (platform and scaffold).
    pub base_clearance_mm: f64,
}

impl SupportEstimate<'_> {
    /// The mean height of the base above the plate with `u` up (the plate as low as the base's
    /// clearance and the tool's reach below every sample ask; a support's volume grows with it).
    /// `reach` bounds each sample's reach for the axes near its cone; it changes no result,
    /// only how many samples are measured.
    pub fn mean_height(&self, u: DVec3, reach: &ReachBounds) -> f64 {
        let h: Vec<f64> = self.base.iter().map(|p| p.dot(u)).collect();
        let mut plate = h.iter().copied().fold(f64::INFINITY, f64::min) - self.base_clearance_mm;
        // The tool's body along T: its vertical component with `u` up is `u · T`. A sample
        // that could not lower the plate even with the farthest reach it can have for `u` is
        // skipped (the same minimum: the bound is never below the reach).
        let tool_reach = self.tool.reach();
        let near = u.dot(reach.axis) >= reach.cos_radius;
        for (k, &(p, t)) in self.samples.iter().enumerate() {
            let height = p.dot(u);
            let most = if near { reach.per_sample[k] } else { reach.anywhere };
            if height - most - self.tool.clearance_mm >= plate {
                continue;
            }
            plate = plate.min(height - tool_reach.below_tip(u.dot(t).clamp(-1.0, 1.0)) - self.tool.clearance_mm);
        }
        let (mut sum, mut len) = (0.0, 0.0);
        for i in 1..self.base.len() {
            let l = self.base[i].distance(self.base[i - 1]);
            sum += l * (0.5 * (h[i] + h[i - 1]) - plate);
            len += l;
        }
        if len > 0.0 {
            sum / len
        } else {
            h.first().map(|x| x - plate).unwrap_or(0.0)
        }
    }

    /// Per sample, the farthest the tool can reach below it for an axis within `radius_deg`
    /// of `axis` (its print direction's tilt from such an axis is known to a range).
    pub fn reach_bounds(&self, axis: DVec3, radius_deg: f64) -> ReachBounds {
        let reach = self.tool.reach();
        // Widened a little, so that rounding in `u · T` never leaves the range.
        let radius = radius_deg.to_radians() + 1e-6;
        let per_sample = self
            .samples
            .iter()
            .map(|&(_, t)| {
                let theta = if t.length_squared() > 0.0 { axis.angle_between(t) } else { std::f64::consts::FRAC_PI_2 };
                let lo = (theta + radius).min(std::f64::consts::PI).cos() - 1e-9;
                let hi = (theta - radius).max(0.0).cos() + 1e-9;
                reach.most_below_tip_between(lo.max(-1.0), hi.min(1.0))
            })
            .collect();
        ReachBounds { axis, cos_radius: radius.cos(), per_sample, anywhere: reach.most_below_tip() }
    }
}

/// How far the tool can reach below each sample of a [`SupportEstimate`]: for axes within a
/// cone (`per_sample`), else for any axis (`anywhere`).
pub struct ReachBounds {
    axis: DVec3,
    cos_radius: f64,
    per_sample: Vec<f64>,
    anywhere: f64,
}

/// The axis to print along (see [`OrientRule`]), given the print directions `dirs` (their
/// smallest cap `cap`) and the tilt bound.
///
/// For [`OrientRule::LeastSupport`] the axis is searched on rings around the cap's axis out to
/// `bound − radius` (every axis there keeps every direction within the bound), then refined
/// around the best one among axes that still do; the cap's axis when nothing needs less support.
pub fn print_axis(dirs: &[DVec3], cap: &Cap, bound_deg: f64, rule: OrientRule, support: &SupportEstimate<'_>) -> DVec3 {
    let slack = bound_deg - cap.radius_deg;
    if rule == OrientRule::LeastTilt || support.base.len() < 2 || slack <= SEARCH_STEP_DEG {
        return cap.axis;
    }
    // Every axis searched lies within `slack` of the cap's axis, plus the refinement's steps.
    let reach = support.reach_bounds(cap.axis, slack + SEARCH_STEP_DEG);
    let cost = |u: DVec3| support.mean_height(u, &reach);
    // The axis `r` degrees from `c`, at azimuth `a` degrees around it.
    let around = |c: DVec3, a: f64, r: f64| -> DVec3 {
        let (x, y) = c.any_orthonormal_pair();
        let (a, r) = (a.to_radians(), r.to_radians());
        (c * r.cos() + (x * a.cos() + y * a.sin()) * r.sin()).normalize()
    };
    let mut best = (cost(cap.axis), cap.axis);
    let rings = (slack / SEARCH_STEP_DEG).floor() as usize;
    for k in 1..=rings {
        let r = k as f64 * SEARCH_STEP_DEG;
        let n = ((360.0 * r.to_radians().sin() / SEARCH_STEP_DEG).ceil() as usize).clamp(6, 360);
        for j in 0..n {
            let u = around(cap.axis, 360.0 * j as f64 / n as f64, r);
            let f = cost(u);
            if f < best.0 {
                best = (f, u);
            }
        }
    }
    // Refine around the best where every direction is still within the bound.
    let within = |u: DVec3| dirs.iter().all(|&d| angle_deg(u, d) <= bound_deg - ANGLE_EPS_DEG);
    let mut step = SEARCH_STEP_DEG;
    for _ in 0..6 {
        step *= 0.5;
        let centre = best.1;
        for j in 0..8 {
            let u = around(centre, 45.0 * j as f64, step);
            let f = cost(u);
            if f < best.0 && within(u) {
                best = (f, u);
            }
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tilt_deg: f64, azimuth_deg: f64) -> DVec3 {
        let (t, a) = (tilt_deg.to_radians(), azimuth_deg.to_radians());
        DVec3::new(t.sin() * a.cos(), t.sin() * a.sin(), t.cos())
    }

    #[test]
    fn the_support_estimate_skipping_samples_by_their_reach_gives_exactly_what_measuring_all_does() {
        let mut rng = fastrand::Rng::with_seed(7);
        let mut unit = || dir(180.0 * rng.f64(), 360.0 * rng.f64());
        let base: Vec<DVec3> =
            (0..40).map(|k| DVec3::new(k as f64 * 5.0, 30.0 * (k as f64 * 0.3).sin(), 0.0)).collect();
        let samples: Vec<(DVec3, DVec3)> = (0..600).map(|_| (unit() * 300.0, unit())).collect();
        let tool = crate::tool::ToolModel::default();
        let estimate = SupportEstimate { base: &base, samples: &samples, tool: &tool, base_clearance_mm: 2.5 };
        let measure_all = ReachBounds {
            axis: DVec3::Z,
            cos_radius: -2.0,
            per_sample: vec![f64::INFINITY; samples.len()],
            anywhere: f64::INFINITY,
        };
        let cone = estimate.reach_bounds(DVec3::Z, 30.0);
        for k in 0..400 {
            // Inside the cone, on its rim and outside it.
            let u = dir(40.0 * k as f64 / 400.0, 137.0 * k as f64);
            assert_eq!(
                estimate.mean_height(u, &cone).to_bits(),
                estimate.mean_height(u, &measure_all).to_bits(),
                "{u}"
            );
        }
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
