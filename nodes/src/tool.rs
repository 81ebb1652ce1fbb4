//! The print tool's shape, for keeping it off the build plate and out of the printed material.
//!
//! The tool is a nozzle cone of free length `nozzle_length_mm` (radius `tip_radius_mm` at the
//! tip, widening at `nozzle_half_angle_deg`) under a cylinder of radius `body_radius_mm` that
//! runs up to the flange, `tcp_mm` from the tip. Its axis is the print direction T: the body
//! runs from the tip along +T (away from the layers it lays), so a tilted tool reaches below its
//! tip by the amount [`ToolModel::reach_below_tip`] gives. `Support` lifts each piece far enough
//! that no wall pose brings the tool below the plate; the robot export checks poses sampled
//! along every move it writes against the plate with the same model (`export::motion`); both,
//! and the robot preflight, sample a move by [`samples_along`]. This module only describes the
//! shape and how finely its moves are looked at.

use glam::DVec3;

/// How many equal steps a move of `distance_mm` that turns the tool by `turn_deg` is looked at
/// in, so that samples are at most `max_mm` and `max_deg` apart (at least 1, at most 10,000). A
/// move within 0.01 % of a multiple of the bound counts one step more, so the count does not
/// depend on how its ends were rounded (a program's poses are written to 0.1 µm).
pub fn samples_along(distance_mm: f64, turn_deg: f64, max_mm: f64, max_deg: f64) -> usize {
    ((distance_mm / max_mm).max(turn_deg / max_deg) * (1.0 + 1e-4)).ceil().clamp(1.0, 1e4) as usize
}

/// A tool dimension out of its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("tool: parameter `{parameter}` must be {expected}, got {found}")]
pub struct ToolError {
    pub parameter: &'static str,
    pub expected: String,
    pub found: String,
}

impl ToolError {
    fn invalid(parameter: &'static str, expected: impl Into<String>, found: impl std::fmt::Display) -> ToolError {
        ToolError { parameter, expected: expected.into(), found: found.to_string() }
    }
}

/// The tool's dimensions, mm and degrees (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ToolModel {
    /// From the nozzle tip to the flange along the tool axis (the TCP offset).
    pub tcp_mm: f64,
    /// Free length of the nozzle cone.
    pub nozzle_length_mm: f64,
    /// Half-angle of the nozzle cone.
    pub nozzle_half_angle_deg: f64,
    /// Outer radius of the nozzle at its tip.
    pub tip_radius_mm: f64,
    /// Radius of the tool body above the cone, up to the flange.
    pub body_radius_mm: f64,
    /// Distance kept from the build plate and from printed material.
    pub clearance_mm: f64,
}

impl Default for ToolModel {
    fn default() -> Self {
        ToolModel {
            tcp_mm: 150.0,
            nozzle_length_mm: 25.0,
            nozzle_half_angle_deg: 30.0,
            tip_radius_mm: 2.5,
            body_radius_mm: 40.0,
            clearance_mm: 1.0,
        }
    }
}

impl ToolModel {
    /// The tool's radius `s` mm from the tip along its axis (0 beyond the flange).
    pub fn radius_at(&self, s: f64) -> f64 {
        if s < 0.0 || s > self.tcp_mm {
            0.0
        } else if s < self.nozzle_length_mm {
            self.tip_radius_mm + s * self.nozzle_half_angle_deg.to_radians().tan()
        } else {
            self.body_radius_mm
        }
    }

    /// How far below the tip (in −z) the tool reaches with its body along the unit `axis`: the
    /// lowest point over the cone and the cylinder (≥ 0 for a tool pointing down at the plate).
    pub fn reach_below_tip(&self, axis: DVec3) -> f64 {
        self.reach().below_tip(axis.z)
    }

    /// [`ToolModel::reach_below_tip`] with the cone's slope computed once, for many axes.
    pub fn reach(&self) -> Reach {
        Reach { tool: *self, tan: self.nozzle_half_angle_deg.to_radians().tan() }
    }

    pub fn validate(&self) -> Result<(), ToolError> {
        let positive = |parameter: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ToolError::invalid(parameter, "a finite number > 0", v))
            }
        };
        positive("tcp_mm", self.tcp_mm)?;
        positive("nozzle_length_mm", self.nozzle_length_mm)?;
        positive("tip_radius_mm", self.tip_radius_mm)?;
        positive("body_radius_mm", self.body_radius_mm)?;
        if !(self.nozzle_half_angle_deg.is_finite() && (0.0..90.0).contains(&self.nozzle_half_angle_deg)) {
            return Err(ToolError::invalid(
                "nozzle_half_angle_deg",
                "an angle in [0, 90) degrees",
                self.nozzle_half_angle_deg,
            ));
        }
        if !(self.clearance_mm.is_finite() && self.clearance_mm >= 0.0) {
            return Err(ToolError::invalid("clearance_mm", "a finite number ≥ 0", self.clearance_mm));
        }
        if self.nozzle_length_mm > self.tcp_mm {
            return Err(ToolError::invalid(
                "nozzle_length_mm",
                format!("at most the TCP length {}", self.tcp_mm),
                self.nozzle_length_mm,
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vertical_tool_reaches_only_its_tip_radius_below_nothing_and_a_tilted_one_its_body_edge() {
        let t = ToolModel::default();
        assert_eq!(t.reach_below_tip(DVec3::Z), 0.0);
        // 60° from vertical: the body's lower edge at the top of the cone.
        let a = DVec3::new(60f64.to_radians().sin(), 0.0, 60f64.to_radians().cos());
        let want = -25.0 * 0.5 + 40.0 * 60f64.to_radians().sin();
        assert!((t.reach_below_tip(a) - want).abs() < 1e-9, "{}", t.reach_below_tip(a));
        assert!(t.reach_below_tip(-DVec3::Z) >= 150.0, "pointing up, the flange is below");
    }

    #[test]
    fn no_axis_reaches_farther_below_the_tip_than_the_most_and_some_nearly_does_on_any_range_of_tilts() {
        for tool in [
            ToolModel::default(),
            ToolModel { nozzle_half_angle_deg: 70.0, body_radius_mm: 5.0, ..ToolModel::default() },
        ] {
            let reach = tool.reach();
            let most = reach.most_below_tip();
            let sampled = (0..=20_000).map(|k| reach.below_tip(-1.0 + k as f64 / 10_000.0)).fold(0.0, f64::max);
            assert!(sampled <= most && most - sampled < 1e-3, "{sampled} against {most}");
            for (lo, hi) in [(-1.0, -0.5), (-0.3, 0.2), (0.6, 1.0), (0.95, 1.0), (0.2, 0.2)] {
                let most = reach.most_below_tip_between(lo, hi);
                let sampled =
                    (0..=2_000).map(|k| reach.below_tip(lo + (hi - lo) * k as f64 / 2_000.0)).fold(0.0, f64::max);
                assert!(sampled <= most && most - sampled < 1e-3, "[{lo}, {hi}]: {sampled} against {most}");
            }
        }
    }
}

/// The tool's reach below its tip as a function of its axis's vertical component
/// ([`ToolModel::reach`]).
#[derive(Clone, Copy, Debug)]
pub struct Reach {
    tool: ToolModel,
    tan: f64,
}

impl Reach {
    /// How far below the tip the tool reaches when its body's unit axis has vertical component
    /// `axis_z` (whatever its direction across).
    pub fn below_tip(&self, axis_z: f64) -> f64 {
        let across = (1.0 - axis_z * axis_z).max(0.0).sqrt();
        self.edges().into_iter().map(|(along, across_k)| along * axis_z + across_k * across).fold(0.0, f64::max)
    }

    /// The most [`Reach::below_tip`] gives for any axis, rounded up: the farthest the tool
    /// reaches below its tip however it is turned.
    pub fn most_below_tip(&self) -> f64 {
        self.most_below_tip_between(-1.0, 1.0)
    }

    /// The most [`Reach::below_tip`] gives for an axis whose vertical component lies in
    /// `[lo, hi]` (within [−1, 1]), rounded up.
    pub fn most_below_tip_between(&self, lo: f64, hi: f64) -> f64 {
        // Each edge's depth `a·z + b·√(1 − z²)` (b ≥ 0) is concave in z, largest at
        // z = a / √(a² + b²): on an interval, at that point clamped into it.
        let most = self
            .edges()
            .into_iter()
            .map(|(a, b)| {
                let norm = a.hypot(b);
                let z = if norm > 0.0 { (a / norm).clamp(lo, hi) } else { lo };
                a * z + b * (1.0 - z * z).max(0.0).sqrt()
            })
            .fold(0.0, f64::max);
        most * (1.0 + 1e-12) + 1e-9
    }

    /// The tool's lowest edges as the coefficients (of the axis's vertical component, of its
    /// horizontal one) of their depth below the tip: the tip's rim, the cone's top rim (the
    /// cone's own slope and the body's radius), the flange's rim.
    fn edges(&self) -> [(f64, f64); 4] {
        let t = &self.tool;
        let cone_top = t.nozzle_length_mm;
        [
            (0.0, t.tip_radius_mm),
            (-cone_top, t.tip_radius_mm + cone_top * self.tan),
            (-cone_top, t.body_radius_mm),
            (-t.tcp_mm, t.body_radius_mm),
        ]
    }
}
