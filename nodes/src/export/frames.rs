//! Tool frames along a print sequence and their axis-angle (rotation vector) form.
//!
//! **Frame.** At every point the tool's z axis is `−T` (the nozzle points into the layers, the
//! compas_slicer convention: frame z = −up) or `+T` ([`ToolAxis`]). The x axis is the previous
//! point's x projected onto the plane ⟂ z and normalised (parallel transport: the wrist does not
//! turn about the tool axis unless T makes it), falling back to the path tangent projected onto
//! that plane where the projection vanishes (and at the first point), then to the world x or y
//! axis. `y = z × x`, so `[x y z]` is a right-handed rotation matrix.
//!
//! **Rotation vectors.** A rotation matrix is converted to a unit quaternion (Shepperd's method:
//! the largest of the four diagonal combinations, so no precision is lost near any angle), and
//! then to `θ·â` with `θ = 2·atan2(|v|, w) ∈ [0, π]` from the quaternion `(w, v)`, `w ≥ 0`. Near
//! θ = π the vectors `θ·â` and `(θ − 2π)·â` describe the same rotation but lie 2π apart; of the
//! representatives `(θ + 2πk)·â`, k ∈ {−1, 0, 1}, the one nearest the previous rotation vector
//! is taken, so consecutive vectors never jump by 2π (their length may then exceed π a little:
//! the controller accepts any length). Nothing here differences or interpolates rotation
//! vectors; only matrices are compared.
//!
//! This module knows nothing of robots or file formats.

use glam::{DMat3, DQuat, DVec3};

/// Which way the tool's z axis points relative to the print direction T.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ToolAxis {
    /// Tool z = −T: the nozzle points against the stacking direction, into the printed layers
    /// (the usual convention; compas_slicer's frame z = −up).
    #[default]
    AgainstT,
    /// Tool z = +T.
    AlongT,
}

impl ToolAxis {
    /// The tool's z axis for print direction `t`.
    pub fn z(self, t: DVec3) -> DVec3 {
        match self {
            ToolAxis::AgainstT => -t,
            ToolAxis::AlongT => t,
        }
    }
}

/// How the tool's spin about its own axis is chosen (the nozzle is round, so the spin is free;
/// it decides the wrist's turns).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ToolSpin {
    /// Parallel transport first; where the piece's robot preflight fails with it, a fixed
    /// heading, trying [`HEADINGS`] in turn and keeping the first that passes (else the one
    /// with the fewest failed checks).
    #[default]
    Auto,
    /// x carried along the sequence by parallel transport ([`tool_frames`]): the wrist turns
    /// about the tool axis only as T makes it, but over closed paths the turns add up.
    Transported,
    /// x is this direction of the print frame's xy plane (degrees from +x about +z) projected
    /// onto the plane ⟂ the tool axis ([`heading_frames`]): the spin is a function of the tool
    /// axis alone, so wrist 3 winds by nothing over a closed path.
    Heading(f64),
}

/// The headings [`ToolSpin::Auto`] tries after parallel transport, degrees.
pub const HEADINGS: [f64; 8] = [0.0, 90.0, 180.0, 270.0, 45.0, 135.0, 225.0, 315.0];

impl ToolSpin {
    /// The spins to try, in order.
    pub fn candidates(self) -> Vec<ToolSpin> {
        match self {
            ToolSpin::Auto => {
                std::iter::once(ToolSpin::Transported).chain(HEADINGS.iter().map(|&d| ToolSpin::Heading(d))).collect()
            }
            other => vec![other],
        }
    }

    /// The frames of a sequence of tool axes `z` with path directions `tangent` under this spin
    /// (`Auto` is parallel transport).
    pub fn frames(self, z: &[DVec3], tangent: &[DVec3]) -> Vec<DMat3> {
        match self {
            ToolSpin::Auto | ToolSpin::Transported => tool_frames(z, tangent, None),
            ToolSpin::Heading(deg) => heading_frames(z, deg),
        }
    }

    /// In words, for the program's header and the manifest.
    pub fn describe(self) -> String {
        match self {
            ToolSpin::Auto | ToolSpin::Transported => "transported".to_string(),
            ToolSpin::Heading(d) => format!("heading {d}"),
        }
    }
}

/// Frames whose x axis is the print-frame direction at `heading_deg` about +z projected onto the
/// plane ⟂ each tool axis (the direction 90° further where the axis is parallel to it, which a
/// tool within 90° of vertical never is).
pub fn heading_frames(z: &[DVec3], heading_deg: f64) -> Vec<DMat3> {
    let (s, c) = heading_deg.to_radians().sin_cos();
    let d = DVec3::new(c, s, 0.0);
    let d_perp = DVec3::new(-s, c, 0.0);
    z.iter()
        .map(|&zi| {
            let zi = zi.normalize();
            let x = project(d, zi)
                .or_else(|| project(d_perp, zi))
                .expect("an axis parallel to the heading is perpendicular to the direction 90° from it");
            DMat3::from_cols(x, zi.cross(x), zi)
        })
        .collect()
}

/// Smallest length of a projected vector still used as an axis.
const MIN_PROJECTION: f64 = 1e-6;

fn project(v: DVec3, z: DVec3) -> Option<DVec3> {
    let p = v - z * v.dot(z);
    let l = p.length();
    (l > MIN_PROJECTION && l.is_finite()).then(|| p / l)
}

/// The tool frames `[x y z]` of a sequence of points: `z[i]` the (unit) tool axes, `tangent[i]`
/// the path direction at point `i` (any length, zero where unknown). See the module docs.
pub fn tool_frames(z: &[DVec3], tangent: &[DVec3], start_x: Option<DVec3>) -> Vec<DMat3> {
    let mut out = Vec::with_capacity(z.len());
    let mut prev_x = start_x;
    for (i, &zi) in z.iter().enumerate() {
        let zi = zi.normalize();
        let x = prev_x
            .and_then(|x| project(x, zi))
            .or_else(|| project(tangent[i], zi))
            .or_else(|| project(DVec3::X, zi))
            .unwrap_or_else(|| project(DVec3::Y, zi).expect("x and y cannot both be parallel to a unit z"));
        let y = zi.cross(x);
        out.push(DMat3::from_cols(x, y, zi));
        prev_x = Some(x);
    }
    out
}

/// The unit quaternion of a rotation matrix (Shepperd's method), with `w ≥ 0`.
pub fn quaternion(m: &DMat3) -> DQuat {
    let (m00, m11, m22) = (m.x_axis.x, m.y_axis.y, m.z_axis.z);
    // m.col(j).row(i) = m_ij
    let m01 = m.y_axis.x;
    let m02 = m.z_axis.x;
    let m10 = m.x_axis.y;
    let m12 = m.z_axis.y;
    let m20 = m.x_axis.z;
    let m21 = m.y_axis.z;
    let trace = m00 + m11 + m22;
    let q = if trace >= m00 && trace >= m11 && trace >= m22 {
        let s = (1.0 + trace).max(0.0).sqrt() * 2.0;
        DQuat::from_xyzw((m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s)
    } else if m00 >= m11 && m00 >= m22 {
        let s = (1.0 + m00 - m11 - m22).max(0.0).sqrt() * 2.0;
        DQuat::from_xyzw(0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    } else if m11 >= m22 {
        let s = (1.0 + m11 - m00 - m22).max(0.0).sqrt() * 2.0;
        DQuat::from_xyzw((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    } else {
        let s = (1.0 + m22 - m00 - m11).max(0.0).sqrt() * 2.0;
        DQuat::from_xyzw((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)
    };
    let q = q.normalize();
    if q.w < 0.0 {
        -q
    } else {
        q
    }
}

/// The principal rotation vector `θ·â`, θ ∈ [0, π], of a rotation matrix.
pub fn rotation_vector(m: &DMat3) -> DVec3 {
    let q = quaternion(m);
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-300 {
        return DVec3::ZERO;
    }
    let theta = 2.0 * s.atan2(q.w);
    v * (theta / s)
}

/// Of the representatives of the rotation `rv` (a principal rotation vector), the one nearest
/// `prev` (module docs).
pub fn nearest_representative(rv: DVec3, prev: DVec3) -> DVec3 {
    let theta = rv.length();
    if theta < 1e-12 {
        return rv;
    }
    let axis = rv / theta;
    let mut best = rv;
    for k in [-1.0, 1.0] {
        let c = axis * (theta + k * std::f64::consts::TAU);
        if c.distance_squared(prev) < best.distance_squared(prev) {
            best = c;
        }
    }
    best
}

/// Rotation vectors of a sequence of frames, each the representative nearest the previous one
/// (the first is principal).
pub fn continuous_rotation_vectors(frames: &[DMat3]) -> Vec<DVec3> {
    let mut out: Vec<DVec3> = Vec::with_capacity(frames.len());
    for m in frames {
        let rv = rotation_vector(m);
        let rv = match out.last() {
            Some(&prev) => nearest_representative(rv, prev),
            None => rv,
        };
        out.push(rv);
    }
    out
}

/// The rotation matrix of a rotation vector (Rodrigues), for checks.
pub fn matrix_of(rv: DVec3) -> DMat3 {
    let theta = rv.length();
    if theta < 1e-300 {
        return DMat3::IDENTITY;
    }
    DMat3::from_axis_angle(rv / theta, theta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: &DMat3, b: &DMat3) -> f64 {
        (a.x_axis - b.x_axis).length().max((a.y_axis - b.y_axis).length()).max((a.z_axis - b.z_axis).length())
    }

    #[test]
    fn rotation_vectors_round_trip_at_every_angle_including_pi() {
        for &angle in &[0.0, 1e-9, 0.3, 1.0, 2.5, PI - 1e-3, PI - 1e-9, PI] {
            for axis in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(1.0, -2.0, 0.5).normalize()] {
                let m = DMat3::from_axis_angle(axis, angle);
                let rv = rotation_vector(&m);
                assert!(rv.length() <= PI + 1e-12);
                assert!(close(&matrix_of(rv), &m) < 1e-12, "angle {angle} axis {axis}");
            }
        }
    }

    #[test]
    fn a_tool_pointing_down_that_tilts_across_pi_does_not_flip_its_rotation_vector() {
        // Tool z ≈ −Z, tilting from +x to −x through the vertical: θ passes π.
        let z: Vec<DVec3> = (0..=200)
            .map(|i| {
                let a = -0.01 + 0.0001 * i as f64;
                DVec3::new(a.sin(), 0.0, -a.cos())
            })
            .collect();
        let tangent = vec![DVec3::Y; z.len()];
        let frames = tool_frames(&z, &tangent, None);
        let rvs = continuous_rotation_vectors(&frames);
        for (w, m) in rvs.windows(2).zip(&frames[1..]) {
            assert!((w[1] - w[0]).abs().max_element() < 0.01, "{:?} → {:?}", w[0], w[1]);
            assert!(close(&matrix_of(w[1]), m) < 1e-12);
        }
        // Principal vectors would flip: check that the case is really at θ = π.
        let principal: Vec<DVec3> = frames.iter().map(rotation_vector).collect();
        assert!(principal.windows(2).any(|w| (w[1] - w[0]).length() > 6.0));
    }

    #[test]
    fn a_heading_frame_keeps_its_x_in_the_plane_of_the_heading_and_the_axis_and_comes_back_after_a_loop() {
        // A tool tilted 40° going once round the vertical: parallel transport comes back turned
        // about its axis, the heading frame comes back as it left.
        let z: Vec<DVec3> = (0..=72)
            .map(|i| {
                let a = (i as f64 * 5.0).to_radians();
                -DVec3::new(
                    40f64.to_radians().sin() * a.cos(),
                    40f64.to_radians().sin() * a.sin(),
                    40f64.to_radians().cos(),
                )
            })
            .collect();
        let tangent = vec![DVec3::ZERO; z.len()];
        let h = heading_frames(&z, 90.0);
        for (m, zi) in h.iter().zip(&z) {
            assert!(m.x_axis.dot(DVec3::Y.cross(*zi)).abs() < 1e-12, "x stays in the plane of +y and z");
            assert!(m.x_axis.dot(DVec3::Y) > 0.0);
            assert!((m.z_axis - *zi).length() < 1e-12 && (m.determinant() - 1.0).abs() < 1e-12);
        }
        assert!(close(&h[0], &h[72]) < 1e-12);
        let t = tool_frames(&z, &tangent, None);
        assert!(close(&t[0], &t[72]) > 0.1, "parallel transport winds over the loop");
    }

    #[test]
    fn x_follows_the_previous_x_projected_and_z_is_the_given_axis() {
        let z = [DVec3::NEG_Z, DVec3::new(0.2, 0.0, -1.0).normalize(), DVec3::new(0.2, 0.3, -1.0).normalize()];
        let tangent = [DVec3::Y, DVec3::X, DVec3::X];
        let f = tool_frames(&z, &tangent, None);
        assert!((f[0].x_axis - DVec3::Y).length() < 1e-12, "first x is the tangent");
        for (m, zi) in f.iter().zip(&z) {
            assert!((m.z_axis - zi.normalize()).length() < 1e-12);
            assert!((m.determinant() - 1.0).abs() < 1e-12);
            assert!(m.x_axis.dot(m.z_axis).abs() < 1e-12);
        }
        // z[1] tilts about world y, which is x itself: x stays; z[2] tilts about x as well.
        assert!((f[1].x_axis - DVec3::Y).length() < 1e-12);
        let want = (DVec3::Y - z[2] * DVec3::Y.dot(z[2])).normalize();
        assert!((f[2].x_axis - want).length() < 1e-12);
    }
}
