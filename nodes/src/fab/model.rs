//! The data every fabrication stage reads and writes: print points and paths, a piece's strips
//! and rungs, its wall mesh, its transform, its totals and its checks.
//!
//! All of it is plain serde data (vectors and structs, no maps), so a stage's output encodes
//! deterministically. This module only defines the types and small helpers on them; the stages
//! that fill them are in the sibling modules.

use glam::{DMat3, DVec3};

use super::verdicts::{LayerCheck, OrientCheck, RibCheck, SeamCheck, SupportCheck, WallCheck};
use crate::mesh::Family;

/// What a move does. Every [`PrintPoint`] carries the type of the move that **ends** at it (from
/// the previous point of the piece's sequence), so a piece's points read as one list of moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum SegmentType {
    /// The first point of a piece's sequence: nothing arrives there.
    Start,
    /// A print move along a wall path (the shell itself).
    Wall,
    /// A print move of a rib excursion, part of a wall path (see `ribs`).
    Rib,
    /// A move without extrusion between two paths of the piece (at piece speed).
    Transition,
    /// A print move of the support platform (layered offsets of the first path's base).
    Platform,
    /// A print move of the support scaffolding (the linear hatch on the build plate).
    Scaffold,
    /// A move without extrusion between two support paths (at support speed).
    SupportTransition,
}

impl SegmentType {
    pub const ALL: [SegmentType; 7] = [
        SegmentType::Start,
        SegmentType::Wall,
        SegmentType::Rib,
        SegmentType::Transition,
        SegmentType::Platform,
        SegmentType::Scaffold,
        SegmentType::SupportTransition,
    ];

    /// Whether material is extruded during the move.
    pub fn extrudes(self) -> bool {
        matches!(self, SegmentType::Wall | SegmentType::Rib | SegmentType::Platform | SegmentType::Scaffold)
    }

    /// Whether the move belongs to the sacrificial support.
    pub fn is_support(self) -> bool {
        matches!(self, SegmentType::Platform | SegmentType::Scaffold | SegmentType::SupportTransition)
    }

    pub fn name(self) -> &'static str {
        match self {
            SegmentType::Start => "start",
            SegmentType::Wall => "wall",
            SegmentType::Rib => "rib",
            SegmentType::Transition => "transition",
            SegmentType::Platform => "platform",
            SegmentType::Scaffold => "scaffold",
            SegmentType::SupportTransition => "support_transition",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }
}

/// One point of a print sequence, with everything the robot export needs.
///
/// Units: millimetres, mm/s, mm³/s. `flow`, `speed`, `h` and `w` describe the move that ends
/// here (the convention of compas_slicer's `layer_height`: the destination's values), so the
/// material of a move is `h · w · length` and takes `length / speed` seconds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PrintPoint {
    pub position: DVec3,
    /// The print direction (unit): the direction the layers stack in, the tool axis.
    pub t: DVec3,
    /// The unit surface normal of the wall here (front side of the mesh, whatever the side).
    pub normal: DVec3,
    /// Layer height: the distance to the path below along `t` (see the `paths` module docs).
    pub h: f64,
    /// Layer width (constant on a piece's walls).
    pub w: f64,
    /// Tool speed of the move ending here.
    pub speed: f64,
    /// Volume flow of the move ending here: `h · w · speed` while extruding, 0 otherwise.
    pub flow: f64,
    pub segment: SegmentType,
    /// For wall points, the index of the rung of the piece's strip this point lies on.
    pub rung: Option<u32>,
}

/// What a path is part of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum PathKind {
    /// A layer of the piece's wall, along one of its strips.
    Wall,
    /// A layer of the support platform.
    Platform,
    /// A layer of the support scaffolding.
    Scaffold,
}

/// One path: a polyline printed in one go. A closed path repeats its first point at the end, so
/// every move is explicit.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PrintPath {
    pub kind: PathKind,
    /// For wall paths, the index of the piece's strip (print order); `None` for support.
    pub strip: Option<u32>,
    /// The layer within its strip (1..=N for walls, the subdivision index `j` of `j / N`), or
    /// within the platform / scaffolding (1 = lowest).
    pub layer: u32,
    pub closed: bool,
    pub points: Vec<PrintPoint>,
}

impl PrintPath {
    /// The path's length (sum of its moves, not counting the move into its first point).
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| w[0].position.distance(w[1].position)).sum()
    }

    /// Its layer points: every point but those of rib excursions (the rib points and the wall
    /// point where an excursion leaves the wall).
    pub fn layer_points(&self) -> impl Iterator<Item = &PrintPoint> {
        let pts = &self.points;
        pts.iter()
            .enumerate()
            .filter(move |&(i, p)| {
                p.segment != SegmentType::Rib && pts.get(i + 1).is_none_or(|q| q.segment != SegmentType::Rib)
            })
            .map(|(_, p)| p)
    }
}

/// A rung of a strip: the edge of the other family's colour a strip crosses, oriented from the
/// side the strip rests on (the previous strip, or the support) to the side the next strip
/// rests on.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rung {
    /// The mesh edge.
    pub edge: u32,
    /// Its vertex on the previous strip's side (compact numbering).
    pub a: u32,
    /// Its vertex on the next strip's side.
    pub b: u32,
    /// Whether the path points on it rest on the previous strip (always true on the first
    /// strip, which rests on the support).
    pub supported: bool,
    /// Whether an end of it is a singular vertex (where T may turn abruptly: at a D2 vertex the
    /// strip's side turns through a half turn within two faces).
    pub singular: bool,
}

/// A strip of a piece with what paths needs to know about it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StripGeom {
    /// Faces in order along the strip.
    pub faces: Vec<u32>,
    pub closed: bool,
    /// `faces.len() + 1` rungs for an open strip (rung `i` before face `i`), `faces.len()` for
    /// a closed one (rung 0 between the last face and the first).
    pub rungs: Vec<Rung>,
    /// The most layers any rung of the strip is divided into (on the surface it was last traced
    /// on): the number of its layers, some of them partial (see `paths`).
    pub n_paths: u32,
    /// Per rung, the number of layers it is divided into (all equal in `PathMode::Uniform`).
    pub layers: Vec<u32>,
    /// Rungs on which no N kept `h` within the layer-height bounds (see `paths`).
    pub out_of_bounds_rungs: u32,
    /// Faces its layers (from the second on in a piece's first strip) do not cross because one
    /// would run along T there (a sheared face: see `paths`).
    #[serde(default)]
    pub faces_not_crossed: u32,
    /// Whether no side edge of this strip touches the previous strip (or, for the first strip,
    /// the next one), so the orientation of its rungs was a default.
    pub orientation_guessed: bool,
    /// Per rung, the rib coordinate: rungs on one rung line of the patch share it, and it
    /// increases by one from rung to rung along every strip (see `ribs`).
    pub rung_coord: Vec<i64>,
}

/// A piece's wall surface for viewing: the piece's faces with their vertices moved to the
/// wall's bead centre (the surface the wall paths lie on).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallMesh {
    pub positions: Vec<DVec3>,
    pub faces: Vec<[u32; 4]>,
    /// For each wall vertex, the mesh vertex it is the offset of.
    pub mesh_vertex: Vec<u32>,
    /// For each wall face, the mesh face.
    pub mesh_face: Vec<u32>,
}

/// A rigid motion `p ↦ rotation · p + translation`, from mesh coordinates to the print frame
/// (build plate at `z = 0`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Transform {
    pub rotation: DMat3,
    pub translation: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform { rotation: DMat3::IDENTITY, translation: DVec3::ZERO }
    }
}

impl Transform {
    pub fn apply(&self, p: DVec3) -> DVec3 {
        self.rotation * p + self.translation
    }

    pub fn apply_vector(&self, v: DVec3) -> DVec3 {
        self.rotation * v
    }

    /// `other` after `self`.
    pub fn then(&self, other: &Transform) -> Transform {
        Transform {
            rotation: other.rotation * self.rotation,
            translation: other.rotation * self.translation + other.translation,
        }
    }

    pub fn inverse(&self) -> Transform {
        let r = self.rotation.transpose();
        Transform { rotation: r, translation: -(r * self.translation) }
    }
}

/// A rib of a piece: a rung line of the patch along which every wall path makes an excursion
/// into the hollow between the walls.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RibLine {
    /// The rib coordinate (see [`StripGeom::rung_coord`]).
    pub coord: i64,
    /// Per strip of the piece crossed, `(strip, rung index)`.
    pub rungs: Vec<(u32, u32)>,
    /// Wall points on this line that make no excursion because another side's rib crosses
    /// there (the interruptions).
    pub interrupted_points: u32,
    /// Wall points on this line that make an excursion.
    pub excursions: u32,
}

/// A screw point: where a U rib and a V rib cross, drilled by hand on assembly.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScrewPoint {
    /// The mesh vertex at the crossing.
    pub vertex: u32,
    /// Its position on the mid surface, mesh coordinates.
    pub position: DVec3,
    /// The screw axis (the mesh's vertex normal), mesh coordinates.
    pub axis: DVec3,
    /// Index (into the stage's `pieces`) of the U piece and the V piece it joins.
    pub pieces: [u32; 2],
}

/// Totals of one segment type in a piece.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SegmentTotals {
    pub moves: u64,
    pub length_mm: f64,
    /// Σ h · w · length.
    pub volume_mm3: f64,
    /// Σ length / speed.
    pub time_s: f64,
}

/// What printing a piece costs.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PieceSummary {
    pub wall_paths: u32,
    pub support_paths: u32,
    pub points: u64,
    /// Per [`SegmentType`], in the order of [`SegmentType::ALL`].
    pub by_segment: Vec<SegmentTotals>,
}

impl PieceSummary {
    pub fn get(&self, s: SegmentType) -> SegmentTotals {
        self.by_segment.get(s.index()).copied().unwrap_or_default()
    }

    fn sum(&self, keep: impl Fn(SegmentType) -> bool) -> SegmentTotals {
        let mut t = SegmentTotals::default();
        for s in SegmentType::ALL {
            if keep(s) {
                let x = self.get(s);
                t.moves += x.moves;
                t.length_mm += x.length_mm;
                t.volume_mm3 += x.volume_mm3;
                t.time_s += x.time_s;
            }
        }
        t
    }

    /// Wall and rib moves (the piece itself) and its transitions.
    pub fn piece(&self) -> SegmentTotals {
        self.sum(|s| !s.is_support())
    }

    /// Platform, scaffolding and the moves between them.
    pub fn support(&self) -> SegmentTotals {
        self.sum(|s| s.is_support())
    }

    pub fn total(&self) -> SegmentTotals {
        self.sum(|_| true)
    }

    /// Support volume / total extruded volume (0 when nothing is extruded).
    pub fn support_share(&self) -> f64 {
        let total = self.total().volume_mm3;
        if total > 0.0 {
            self.support().volume_mm3 / total
        } else {
            0.0
        }
    }

    /// Printed length (extruding moves only).
    pub fn print_length_mm(&self) -> f64 {
        self.sum(|s| s.extrudes()).length_mm
    }

    pub fn time_h(&self) -> f64 {
        self.total().time_s / 3600.0
    }
}

/// The checks each stage ran on a piece (`None` before the stage).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PieceChecks {
    pub layers: Option<LayerCheck>,
    pub walls: Option<WallCheck>,
    pub orient: Option<OrientCheck>,
    pub support: Option<SupportCheck>,
    pub ribs: Option<RibCheck>,
    /// Against the other pieces of its side on the assembled model (after `Ribs`).
    #[serde(default)]
    pub seams: Option<SeamCheck>,
}

impl PieceChecks {
    /// Every failed check, as `(check name, what is wrong)` in plain words.
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        let mut add = |name: &'static str, problems: Option<Vec<String>>| {
            out.extend(problems.into_iter().flatten().map(|p| (name, p)));
        };
        add("layers", self.layers.as_ref().map(|c| c.problems()));
        add("walls", self.walls.as_ref().map(|c| c.problems()));
        add("orient", self.orient.as_ref().map(|c| c.problems()));
        add("support", self.support.as_ref().map(|c| c.problems()));
        add("ribs", self.ribs.as_ref().map(|c| c.problems()));
        add("seams", self.seams.as_ref().map(|c| c.problems()));
        out
    }
}

/// One piece: a patch of one side with its fabrication data.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Piece {
    /// The side: the strip family its paths run along.
    pub side: Family,
    /// The index of its patch in the partition's side.
    pub patch: u32,
    /// The patch's faces in the input mesh, sorted (all of them, also those `Tolerance` removed).
    pub faces: Vec<u32>,
    /// Faces removed by `Tolerance` (sorted); the piece prints `faces` minus these.
    pub removed_faces: Vec<u32>,
    /// Its strips in print order (after `Tolerance`, without the removed faces).
    pub strips: Vec<StripGeom>,
    /// Its paths in print order: support first (after `Support`), then the wall paths strip by
    /// strip. Consecutive paths are joined end to start (see `paths`).
    pub paths: Vec<PrintPath>,
    /// The wall surface (after `Offset`), in the piece's current frame.
    pub wall: Option<WallMesh>,
    /// Mesh coordinates → the frame its paths are in (identity before `Orient`).
    pub transform: Transform,
    /// The direction, in mesh coordinates, that points up in the print frame: the axis `Orient`
    /// printed it along (`+z` before).
    pub up: DVec3,
    /// Its ribs (after `Ribs`).
    pub ribs: Vec<RibLine>,
    /// Its screw points (after `Ribs`), as indices into the stage's `screws`.
    pub screws: Vec<u32>,
    pub summary: PieceSummary,
    pub checks: PieceChecks,
}

impl Piece {
    /// Its name in files, programs and messages: side and patch, `U00`, `V12`.
    pub fn name(&self) -> String {
        format!("{}{:02}", self.side.name(), self.patch)
    }

    /// The faces this piece prints: `faces` minus `removed_faces`.
    pub fn printed_faces(&self) -> Vec<u32> {
        self.faces.iter().copied().filter(|&f| self.prints_face(f)).collect()
    }

    /// Whether it prints face `f` (one of its `faces`, not removed).
    pub fn prints_face(&self, f: u32) -> bool {
        self.faces.binary_search(&f).is_ok() && self.removed_faces.binary_search(&f).is_err()
    }

    /// All points in print order.
    pub fn points(&self) -> impl Iterator<Item = &PrintPoint> {
        self.paths.iter().flat_map(|p| p.points.iter())
    }

    /// The wall paths, in print order.
    pub fn wall_paths(&self) -> impl Iterator<Item = &PrintPath> {
        self.paths.iter().filter(|p| p.kind == PathKind::Wall)
    }

    /// The index in `paths` of the first wall path.
    pub fn first_wall_path(&self) -> Option<usize> {
        self.paths.iter().position(|p| p.kind == PathKind::Wall)
    }
}
