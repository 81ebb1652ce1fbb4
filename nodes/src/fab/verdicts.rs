//! What the fabrication checks found, as data: one verdict per check and piece (numbers, an
//! `ok()` and the problems in plain words), with the thresholds that decide it. The pieces store
//! these (`PieceChecks`), the export and the tests read them. Measuring is elsewhere (the check
//! functions of `checks` and the stages); this module depends on no other part of `fab`.

/// Distances below this are zero (mm).
pub const EPS_MM: f64 = 1e-6;

/// What [`check_layers`](super::checks::check_layers) found on one piece's wall paths.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayerCheck {
    /// Wall points (rib excursion points are not layer points).
    pub points: u64,
    /// Of those, points of the first strip's first layer (they rest on the support, see
    /// [`check_support`](super::checks::check_support)).
    pub first_path_points: u64,
    pub min_h: f64,
    pub max_h: f64,
    /// The bounds the layer heights were traced for.
    pub min_allowed_h: f64,
    pub max_allowed_h: f64,
    /// Points with `h ≤ 0` or not finite (never expected).
    pub nonpositive_h: u64,
    /// Points with `h` outside the layer-height bounds.
    pub out_of_bounds: u64,
    /// Length of the wall beads (extruding wall moves), and of those whose layer height (the
    /// height of the point each move ends at) is outside the bounds, mm.
    pub bead_length_mm: f64,
    pub out_of_bounds_length_mm: f64,
    /// Rungs (over all strips) narrower than the smallest layer (see `paths`).
    pub out_of_bounds_rungs: u64,
    /// Faces (over all strips) the layers do not cross because they would run along T there
    /// (see `paths`).
    #[serde(default)]
    pub faces_not_crossed: u64,
    /// Points whose rung is not supported by the previous strip (printed on air).
    pub unsupported: u64,
    /// Largest distance between `p − h·T` and the layer below it (the point of the layer below
    /// on the same rung, or the nearest point of that layer's paths for points between rungs).
    pub max_rest_error_mm: f64,
    /// The same for points between rungs (the ends of partial paths, paths stopped short of a
    /// cut): the layer below is a polyline there, the point a straight-line estimate.
    pub max_rest_error_between_rungs_mm: f64,
    /// Points with `|T| ≠ 1`.
    pub t_not_unit: u64,
    /// Largest angle between consecutive T along a path (away from singular vertices).
    pub max_t_turn_deg: f64,
    /// Consecutive T along a path pointing apart (`T_i · T_{i+1} ≤ 0`), away from singular
    /// vertices.
    pub t_reversals: u64,
    /// The same two at rungs ending on a singular vertex (reported, not judged: a D2 vertex
    /// turns its strips' sides through a half turn within two faces, and the offset there can
    /// fold).
    pub max_t_turn_at_singularities_deg: f64,
    pub t_reversals_at_singularities: u64,
}

/// Largest share of a piece's wall bead length with a layer height outside the bounds (the
/// rungs of strips narrower than the smallest layer: adaptive paths keep every other layer in
/// bounds). Beyond it the piece is refused; the goal, checked on every shared mesh and
/// generator, is 5 % of a model's bead length.
pub const MAX_OUT_OF_BOUNDS_SHARE: f64 = 0.15;

/// Largest rest error between rungs, as a share of the layer height.
pub const MAX_REST_ERROR_BETWEEN_RUNGS: f64 = 0.25;

impl LayerCheck {
    pub fn ok(&self) -> bool {
        self.problems().is_empty()
    }

    /// Share of layer points outside the bounds.
    pub fn out_of_bounds_share(&self) -> f64 {
        self.out_of_bounds as f64 / self.points.max(1) as f64
    }

    /// Share of wall bead length with a layer height outside the bounds.
    pub fn out_of_bounds_length_share(&self) -> f64 {
        if self.bead_length_mm > 0.0 {
            self.out_of_bounds_length_mm / self.bead_length_mm
        } else {
            0.0
        }
    }

    /// What is wrong, in words (empty when [`LayerCheck::ok`]).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.nonpositive_h > 0 {
            out.push(format!("{} wall points have a layer height of zero or less", self.nonpositive_h));
        }
        if self.t_not_unit > 0 {
            out.push(format!("{} wall points have a print direction that is not a unit vector", self.t_not_unit));
        }
        if self.t_reversals > 0 {
            out.push(format!(
                "the print direction reverses {} times between neighbouring points of a path",
                self.t_reversals
            ));
        }
        if self.max_rest_error_mm > 1e-6 {
            out.push(format!(
                "a layer does not rest on the layer below it (its points are up to {:.3} mm off)",
                self.max_rest_error_mm
            ));
        }
        if self.max_rest_error_between_rungs_mm > MAX_REST_ERROR_BETWEEN_RUNGS * self.max_allowed_h {
            out.push(format!(
                "the end of a partial layer does not rest on the layer below it (up to {:.2} mm off)",
                self.max_rest_error_between_rungs_mm
            ));
        }
        if self.out_of_bounds_length_share() > MAX_OUT_OF_BOUNDS_SHARE {
            out.push(format!(
                "{:.1} % of the wall bead length has a layer height outside [{}, {}] mm (at most {:.0} % allowed; the narrowest rungs are narrower than the smallest layer)",
                100.0 * self.out_of_bounds_length_share(),
                self.min_allowed_h,
                self.max_allowed_h,
                100.0 * MAX_OUT_OF_BOUNDS_SHARE
            ));
        }
        out
    }
}

/// What [`check_walls`](super::checks::check_walls) found for one piece.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallCheck {
    /// Faces where this piece's wall and the other side's wall both exist.
    pub faces_compared: u64,
    /// `t − n` (the distance between the bead centres).
    pub expected_mm: f64,
    pub min_distance_mm: f64,
    pub max_distance_mm: f64,
    /// Faces where this piece's wall lies on the wrong side of the other one.
    pub wrong_side: u64,
}

impl WallCheck {
    /// Relative tolerance of [`WallCheck::ok`] on the wall distance.
    pub const TOLERANCE: f64 = 0.05;

    pub fn ok(&self) -> bool {
        self.problems().is_empty()
    }

    /// What is wrong, in words (empty when [`WallCheck::ok`]).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.wrong_side > 0 {
            out.push(format!("on {} faces the wall lies on the wrong side of the other side's wall", self.wrong_side));
        }
        let off = |d: f64| (d - self.expected_mm).abs() > Self::TOLERANCE * self.expected_mm;
        if self.faces_compared > 0 && (off(self.min_distance_mm) || off(self.max_distance_mm)) {
            out.push(format!(
                "the two walls are {:.2}–{:.2} mm apart, not {:.2} mm (± {:.0} %)",
                self.min_distance_mm,
                self.max_distance_mm,
                self.expected_mm,
                100.0 * Self::TOLERANCE
            ));
        }
        out
    }
}

/// What `orient` found for one piece (in its print frame).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrientCheck {
    /// The bounding box size of the piece's points (walls, and support once it exists).
    pub extent_mm: [f64; 3],
    pub box_mm: [f64; 3],
    pub fits_box: bool,
    /// Angle between the piece's print axis ([`Piece::up`](super::Piece::up)) in the print frame
    /// and `+z` (0 up to rounding).
    pub up_error_deg: f64,
    /// Largest angle between a wall or rib point's T and `+z`.
    pub max_tilt_deg: f64,
    /// The tilt bound (the tilt cut's).
    pub max_tilt_allowed_deg: f64,
    /// Whether the first strip's lowest point is the piece's lowest wall point.
    pub first_strip_lowest: bool,
    /// How far the lowest wall point lies below the first path's lowest point (0 when none).
    pub below_first_path_mm: f64,
}

impl OrientCheck {
    /// The piece fits the box with its print axis vertical and no print direction beyond the
    /// tilt bound.
    pub fn ok(&self) -> bool {
        self.problems().is_empty()
    }

    /// What is wrong, in words (empty when [`OrientCheck::ok`]).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if !self.fits_box {
            let [x, y, z] = self.extent_mm;
            let [a, b, c] = self.box_mm;
            out.push(format!(
                "the piece with its support measures {x:.0} × {y:.0} × {z:.0} mm, larger than the reachable box of {a:.0} × {b:.0} × {c:.0} mm"
            ));
        }
        if self.up_error_deg >= 1e-6 {
            out.push(format!("its print axis is {:.3}° off the vertical", self.up_error_deg));
        }
        if !self.tilt_ok() {
            out.push(format!(
                "a print direction tilts {:.1}° from the vertical, more than the bound of {}°",
                self.max_tilt_deg, self.max_tilt_allowed_deg
            ));
        }
        out
    }

    /// No T tilts more than the allowed angle from the vertical.
    pub fn tilt_ok(&self) -> bool {
        self.max_tilt_deg <= self.max_tilt_allowed_deg + 1e-9
    }
}

/// What [`check_support`](super::checks::check_support) found for one piece (in its print frame).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SupportCheck {
    pub platform_layers: u32,
    pub scaffold_layers: u32,
    /// Lowest bottom of any support bead (`z − h`): 0 when the support stands on the plate.
    pub min_bottom_z_mm: f64,
    /// Lowest wall point bottom (`z − h`): above the plate.
    pub min_piece_z_mm: f64,
    /// Largest distance from a first-path point's `p − h·T` to the support's beads.
    pub max_gap_to_first_path_mm: f64,
    /// Range of the support's layer heights.
    pub min_h: f64,
    pub max_h: f64,
    /// Support points whose `p − h·ẑ` is farther than half a bead from every support bead
    /// printed before (or from the plate, for the first layer).
    pub unsupported: u64,
    /// The largest such distance (the worst overhang), mm.
    pub max_overhang_mm: f64,
    /// Bead width of the support.
    pub width_mm: f64,
    /// The support's height above the plate and the narrowest width of its footprint (the
    /// convex hull of its first layer in plan), mm.
    pub height_mm: f64,
    pub footprint_width_mm: f64,
    pub extent_mm: [f64; 3],
    pub fits_box: bool,
}

impl SupportCheck {
    pub fn reaches_plate(&self) -> bool {
        self.min_bottom_z_mm.abs() <= 1e-6
    }

    pub fn meets_first_path(&self) -> bool {
        self.max_gap_to_first_path_mm <= 1e-6
    }

    /// Whether the support is at most [`MAX_HEIGHT_TO_WIDTH`] times as tall as
    /// its narrowest footprint.
    pub fn stands(&self) -> bool {
        self.height_mm <= MAX_HEIGHT_TO_WIDTH * self.footprint_width_mm + 1e-6
    }

    pub fn ok(&self) -> bool {
        self.problems().is_empty()
    }

    /// What is wrong, in words (empty when [`SupportCheck::ok`]).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if !self.reaches_plate() {
            out.push(format!("the support's lowest bead is {:.2} mm off the build plate", self.min_bottom_z_mm));
        }
        if !self.meets_first_path() {
            out.push(format!(
                "the first wall path does not rest on the platform (up to {:.2} mm away)",
                self.max_gap_to_first_path_mm
            ));
        }
        if self.unsupported > 0 {
            out.push(format!(
                "{} support points overhang the support below them by more than half a bead (up to {:.2} mm)",
                self.unsupported, self.max_overhang_mm
            ));
        }
        if !self.stands() {
            out.push(format!(
                "the support is {:.0} mm tall on a footprint {:.0} mm wide (at most {}× its width stands)",
                self.height_mm, self.footprint_width_mm, MAX_HEIGHT_TO_WIDTH
            ));
        }
        if self.min_piece_z_mm <= 0.0 {
            out.push(format!("the piece reaches {:.2} mm, down to or below the build plate", self.min_piece_z_mm));
        }
        if !self.fits_box {
            let [x, y, z] = self.extent_mm;
            out.push(format!(
                "the piece with its support ({x:.0} × {y:.0} × {z:.0} mm) does not fit the reachable box"
            ));
        }
        if self.min_h <= 0.0 {
            out.push("a support layer has a height of zero or less".to_string());
        }
        out
    }
}

/// A failed check of a piece, in words.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CheckFailure {
    /// The piece's name ([`Piece::name`](super::Piece::name)).
    pub piece: String,
    /// `check: what is wrong`.
    pub problem: String,
}

/// What [`check_seams`](super::checks::check_seams) found for one piece: how much of its beads another piece of the same
/// side prints again, on the assembled model.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeamCheck {
    /// The distance (centre line to centre line) under which two beads print the same place.
    pub within_mm: f64,
    /// Length of this piece's wall and rib beads within `within_mm` of another same-side
    /// piece's beads.
    pub overlap_mm: f64,
    /// The pieces (names) those beads come near, in piece order.
    pub with: Vec<String>,
}

impl SeamCheck {
    pub fn ok(&self) -> bool {
        self.problems().is_empty()
    }

    /// What is wrong, in words (empty when [`SeamCheck::ok`]).
    pub fn problems(&self) -> Vec<String> {
        if self.overlap_mm > 0.0 {
            vec![format!(
                "{:.1} mm of its beads lie within {} mm of beads of {} (the same side prints that seam twice)",
                self.overlap_mm,
                self.within_mm,
                self.with.join(", ")
            )]
        } else {
            Vec::new()
        }
    }
}

/// What [`check_ribs`](super::ribs::check_ribs) found for one piece.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RibCheck {
    pub every: u32,
    /// Rib lines of the piece.
    pub ribs: u32,
    /// Consecutive rib rungs along a strip not `every` rungs apart (the gap where a closed
    /// strip's rung coordinates wrap around is not counted: it is `every` only when the strip's
    /// length is a multiple of it).
    pub spacing_violations: u32,
    /// Points on a rib line (not a path end) with no excursion and no crossing to excuse it.
    pub missing_excursions: u64,
    pub excursions: u64,
    /// Points left out at crossings (interrupted side only).
    pub interrupted: u64,
    /// Rib-line points with no excursion because nothing below would carry it (`ribs`' standing rule): the
    /// rib ended under them, or never started (a strip reaching past the ones below).
    #[serde(default)]
    pub not_started: u64,
    /// Excursions standing on nothing: not on the first layer, not above a slot, and no excursion
    /// of the layer below within half a bead (`ribs`' standing rule).
    #[serde(default)]
    pub hanging: u64,
    /// Excursions (interrupted side) reaching into the slot of a crossing, or closer than a bead
    /// width plus `gap_mm` (centre line to centre line) to the other side's rib beads.
    pub excursions_in_slots: u64,
    /// Excursions that do not go from this wall towards the other one (by `H` along the
    /// inward normal).
    pub misdirected: u64,
    /// Crossings (screw points) this piece takes part in.
    pub crossings: u32,
    /// `H`, the excursion depth.
    pub rib_height_mm: f64,
}

impl RibCheck {
    pub fn ok(&self) -> bool {
        self.problems().is_empty()
    }

    /// What is wrong, in words (empty when [`RibCheck::ok`]).
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.spacing_violations > 0 {
            out.push(format!(
                "{} pairs of ribs along a strip are not {} rungs apart",
                self.spacing_violations, self.every
            ));
        }
        if self.missing_excursions > 0 {
            out.push(format!("{} wall points on a rib line make no rib excursion", self.missing_excursions));
        }
        if self.excursions_in_slots > 0 {
            out.push(format!(
                "{} rib excursions reach into the slot left for the other side's rib, or come within the gap of it",
                self.excursions_in_slots
            ));
        }
        if self.hanging > 0 {
            out.push(format!("{} rib excursions hang in the hollow with no rib layer under them", self.hanging));
        }
        if self.misdirected > 0 {
            out.push(format!("{} rib excursions do not reach across the hollow to the other wall", self.misdirected));
        }
        out
    }
}

/// The tallest a support may be for its narrowest footprint width.
pub const MAX_HEIGHT_TO_WIDTH: f64 = 4.0;
