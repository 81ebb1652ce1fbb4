//! The parameters of the stages that lay beads (`Paths`, `Offset`, `Support`), with the rules
//! they carry (the layer-height bounds, the walls' offsets and the ribs' depth, where the plate
//! lies under a piece): below the stages, so the stages and the checks of what they made read
//! the same rules without depending on each other. Depends only on `model`.

use glam::DVec3;

use super::model::Piece;
use super::FabError;
use crate::mesh::Family;
use crate::tool::ToolModel;

/// How strips are divided into layers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum PathMode {
    /// Each rung gets the number of layers that keeps its layer height nearest the target
    /// within the bounds; where a strip widens or narrows, layers start and end inside it
    /// (partial paths), so every layer height stays within the bounds.
    #[default]
    Adaptive,
    /// The paper's subdivision: every strip into N paths (N per strip), whatever its rungs'
    /// lengths do along it.
    Uniform,
}

/// Parameters of [`paths()`](super::paths()). Units mm and mm/s.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct PathOptions {
    /// Target layer height (default 2.0 mm, the example graph's).
    pub layer_height_mm: f64,
    /// Smallest layer height wanted; `None` is half the target (1.0 mm by default).
    pub min_layer_height_mm: Option<f64>,
    /// Largest layer height allowed; `None` is the layer width (a bead is not laid taller than
    /// it is wide: 2.5 mm by default).
    pub max_layer_height_mm: Option<f64>,
    /// How strips are divided (default [`PathMode::Adaptive`]).
    pub mode: PathMode,
    /// Layer width before `Offset` sets it to the nozzle diameter (default 2.5 mm).
    pub width_mm: f64,
    /// Tool speed on the piece (default 15 mm/s, the paper's).
    pub speed_mm_s: f64,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            layer_height_mm: 2.0,
            min_layer_height_mm: None,
            max_layer_height_mm: None,
            width_mm: 2.5,
            speed_mm_s: 15.0,
            mode: PathMode::Adaptive,
        }
    }
}

impl PathOptions {
    /// The smallest layer height wanted.
    pub fn min_h(&self) -> f64 {
        self.min_layer_height_mm.unwrap_or(0.5 * self.layer_height_mm)
    }

    /// The largest layer height allowed.
    pub fn max_h(&self) -> f64 {
        self.max_layer_height_mm.unwrap_or(self.width_mm)
    }

    pub fn validate(&self) -> Result<(), FabError> {
        let positive = |parameter: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FabError::invalid("paths", parameter, "a finite number > 0", v))
            }
        };
        positive("layer_height_mm", self.layer_height_mm)?;
        positive("min_layer_height_mm", self.min_h())?;
        positive("max_layer_height_mm", self.max_h())?;
        positive("width_mm", self.width_mm)?;
        positive("speed_mm_s", self.speed_mm_s)?;
        if self.min_h() > self.max_h() {
            return Err(FabError::invalid(
                "paths",
                "min_layer_height_mm",
                format!("at most max_layer_height_mm = {}", self.max_h()),
                self.min_h(),
            ));
        }
        if !(self.min_h()..=self.max_h()).contains(&self.layer_height_mm) {
            return Err(FabError::invalid(
                "paths",
                "layer_height_mm",
                format!("within [{}, {}]", self.min_h(), self.max_h()),
                self.layer_height_mm,
            ));
        }
        Ok(())
    }
}

/// Slack on the layer-height bounds (relative), so that a rung exactly at a bound counts as in.
pub(crate) const BOUND_SLACK: f64 = 1e-9;

/// Whether a layer height lies within the bounds of `opts` (with [`BOUND_SLACK`]).
pub(crate) fn in_bounds(h: f64, opts: &PathOptions) -> bool {
    h >= opts.min_h() * (1.0 - BOUND_SLACK) && h <= opts.max_h() * (1.0 + BOUND_SLACK)
}

/// Which side of the mesh the U wall goes to (the V wall goes to the other).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum UWall {
    /// `+o` along the normals, the side the faces wind counter-clockwise around.
    #[default]
    Front,
    Back,
}

/// Parameters of [`offset()`](super::offset()). Units mm.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct OffsetOptions {
    /// Nozzle diameter `n`, also the layer width (default 2.5 mm, the paper's).
    pub nozzle_mm: f64,
    /// Total thickness `t`; `None` is `4n` (the paper's default).
    pub thickness_mm: Option<f64>,
    /// Offset of each side from the mid surface; `None` is `t/2 − 0.5n`.
    pub offset_mm: Option<f64>,
    pub u_wall: UWall,
}

impl Default for OffsetOptions {
    fn default() -> Self {
        OffsetOptions { nozzle_mm: 2.5, thickness_mm: None, offset_mm: None, u_wall: UWall::Front }
    }
}

impl OffsetOptions {
    pub fn thickness(&self) -> f64 {
        self.thickness_mm.unwrap_or(4.0 * self.nozzle_mm)
    }

    /// The distance of each wall's bead centre from the mid surface.
    pub fn offset(&self) -> f64 {
        self.offset_mm.unwrap_or(0.5 * self.thickness() - 0.5 * self.nozzle_mm)
    }

    /// The signed offset of a side's wall along the mesh normals.
    pub fn signed_offset(&self, side: Family) -> f64 {
        let front = match (self.u_wall, side) {
            (UWall::Front, Family::U) | (UWall::Back, Family::V) => 1.0,
            _ => -1.0,
        };
        front * self.offset()
    }

    /// Distance between the two walls' bead centres (`t − n` by default).
    pub fn wall_distance(&self) -> f64 {
        2.0 * self.offset()
    }

    /// Width of the hollow between the walls' inner faces (`t − 2n` by default): the height of
    /// a rib.
    pub fn hollow(&self) -> f64 {
        self.wall_distance() - self.nozzle_mm
    }

    pub fn validate(&self) -> Result<(), FabError> {
        let n = self.nozzle_mm;
        if !(n.is_finite() && n > 0.0) {
            return Err(FabError::invalid("offset", "nozzle_mm", "a finite number > 0", n));
        }
        if let Some(t) = self.thickness_mm {
            if !(t.is_finite() && t > 0.0) {
                return Err(FabError::invalid("offset", "thickness_mm", "a finite number > 0", t));
            }
        }
        let o = self.offset();
        if !(o.is_finite() && o > 0.0) {
            return Err(FabError::invalid("offset", "offset_mm", "a finite number > 0", o));
        }
        if self.hollow() < 0.0 {
            return Err(FabError::invalid(
                "offset",
                "thickness_mm",
                format!("at least 2 × nozzle = {} (with offset t/2 − n/2 the walls would overlap)", 2.0 * n),
                self.thickness(),
            ));
        }
        Ok(())
    }
}

/// Parameters of [`support()`](super::support()) (and of the support `Orient` plans). Units mm and mm/s.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SupportOptions {
    /// Tool speed on support (default 23 mm/s, the paper's).
    pub speed_mm_s: f64,
    /// Target, smallest and largest support layer height (defaults 2, 1, 2.5 mm).
    pub layer_height_mm: f64,
    pub min_layer_height_mm: f64,
    pub max_layer_height_mm: f64,
    /// Bead width; `None` is the wall's width.
    pub width_mm: Option<f64>,
    /// Fewest platform layers (default 3).
    pub min_platform_layers: u32,
    /// Least scaffolding height under the platform (default 4 mm).
    pub min_scaffold_height_mm: f64,
    /// Least distance between the plate and the bottom of any wall bead (default 5 mm).
    pub clearance_mm: f64,
    /// Distance between the scaffold's corners along the base curve (default 5 mm = 2n, so the
    /// platform crosses the scaffold at least every bead width).
    pub hatch_spacing_mm: f64,
    /// Least width of the scaffold across the base curve (default 15 mm = 6n).
    pub hatch_width_mm: f64,
    /// The tool the plate must be kept clear of.
    pub tool: ToolModel,
}

impl Default for SupportOptions {
    fn default() -> Self {
        SupportOptions {
            speed_mm_s: 23.0,
            layer_height_mm: 2.0,
            min_layer_height_mm: 1.0,
            max_layer_height_mm: 2.5,
            width_mm: None,
            min_platform_layers: 3,
            min_scaffold_height_mm: 4.0,
            clearance_mm: 5.0,
            hatch_spacing_mm: 15.0,
            hatch_width_mm: 15.0,
            tool: ToolModel::default(),
        }
    }
}

impl SupportOptions {
    pub fn validate(&self) -> Result<(), FabError> {
        let positive = |parameter: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FabError::invalid("support", parameter, "a finite number > 0", v))
            }
        };
        positive("speed_mm_s", self.speed_mm_s)?;
        positive("layer_height_mm", self.layer_height_mm)?;
        positive("min_layer_height_mm", self.min_layer_height_mm)?;
        positive("max_layer_height_mm", self.max_layer_height_mm)?;
        positive("hatch_spacing_mm", self.hatch_spacing_mm)?;
        positive("hatch_width_mm", self.hatch_width_mm)?;
        if let Some(w) = self.width_mm {
            positive("width_mm", w)?;
        }
        if self.min_layer_height_mm >= self.max_layer_height_mm {
            return Err(FabError::invalid(
                "support",
                "min_layer_height_mm",
                format!("less than max_layer_height_mm = {}", self.max_layer_height_mm),
                self.min_layer_height_mm,
            ));
        }
        if !(self.min_layer_height_mm..=self.max_layer_height_mm).contains(&self.layer_height_mm) {
            return Err(FabError::invalid(
                "support",
                "layer_height_mm",
                format!("within [{}, {}]", self.min_layer_height_mm, self.max_layer_height_mm),
                self.layer_height_mm,
            ));
        }
        if !(self.min_scaffold_height_mm.is_finite() && self.min_scaffold_height_mm >= self.min_layer_height_mm) {
            return Err(FabError::invalid(
                "support",
                "min_scaffold_height_mm",
                format!("at least min_layer_height_mm = {}", self.min_layer_height_mm),
                self.min_scaffold_height_mm,
            ));
        }
        if !(self.clearance_mm.is_finite() && self.clearance_mm >= 0.0) {
            return Err(FabError::invalid("support", "clearance_mm", "a finite number ≥ 0", self.clearance_mm));
        }
        if self.min_platform_layers == 0 {
            return Err(FabError::invalid("support", "min_platform_layers", "at least 1", 0));
        }
        Ok(self.tool.validate()?)
    }

    /// The layer options the support walls are laid with (bead width `w`).
    pub(crate) fn layers(&self, w: f64) -> PathOptions {
        PathOptions {
            layer_height_mm: self.layer_height_mm,
            min_layer_height_mm: Some(self.min_layer_height_mm),
            max_layer_height_mm: Some(self.max_layer_height_mm),
            width_mm: w,
            speed_mm_s: self.speed_mm_s,
            mode: PathMode::Adaptive,
        }
    }

    /// The platform's thickness: its fewest layers at the target height.
    pub fn platform_mm(&self) -> f64 {
        self.min_platform_layers as f64 * self.layer_height_mm
    }

    /// The least height of the base curve above the plate: the platform and the least
    /// scaffold under it.
    pub fn base_clearance_mm(&self) -> f64 {
        self.platform_mm() + self.min_scaffold_height_mm
    }
}

/// The height of the build plate in a piece's current frame (see `support`): below every wall
/// point by the tool's reach below its tip there plus the clearances, and at least
/// `min_scaffold_height_mm` below the platform's bottom.
pub(crate) fn plate_height(piece: &Piece, base: &[DVec3], opts: &SupportOptions) -> f64 {
    let tool = &opts.tool;
    let mut z = f64::INFINITY;
    for p in piece.wall_paths().flat_map(|p| p.points.iter()) {
        let below = tool.reach_below_tip(p.t).max(p.h) + tool.clearance_mm;
        z = z.min(p.position.z - below).min(p.position.z - p.h - opts.clearance_mm);
    }
    let base_low = base.iter().map(|b| b.z).fold(f64::INFINITY, f64::min);
    let z = z.min(base_low - opts.base_clearance_mm());
    if z.is_finite() {
        z
    } else {
        0.0
    }
}

/// The rib excursion depth `H = 2o − w` (see `ribs`).
pub fn rib_depth(offset: &OffsetOptions) -> f64 {
    offset.wall_distance() - offset.nozzle_mm
}
