//! Geometric partitioning (the paper's Section 4.2): size cuts and angle cuts, added to a
//! topologically feasible [`Partition`] so that every piece fits the robot's box and no piece's
//! print direction turns by more than γ.
//!
//! Both stages work per side and per patch, add cuts, re-derive the patches and repeat until
//! every patch satisfies its bound (bounded rounds). Vocabulary for a patch of side U (mirror
//! everything for V): its **strips** are its U strips (print paths run along them); its
//! **chains** are its V strips, the transversal chains of faces that cross the stack; the print
//! direction **T** of a face is its rung direction (along its V-coloured edges), oriented along
//! the chain, so consecutive T along a chain are comparable. Two kinds of cut exist:
//!
//! - a **stack cut** between two consecutive strips: every U-coloured edge the two strips share
//!   (it runs along the paths and always splits a simple stack in two);
//! - an **across cut** through the strips: a straight line of rungs (V-coloured edges) traced
//!   through regular vertices from one patch boundary (mesh boundary, singular vertex, a cut of
//!   this side) to another.
//!
//! A cut line is never used when any of its edges is cut on the other side ("shift to the
//! nearest free line"); a rung line along which the other side's print direction turns
//! sharply in one step (a crease, [`SizeOptions::reserve_crease_deg`]) is used only when no
//! other line is free, since the other side's angle cut can remove that step only there; so the two sides never share an edge beyond what the topological cut
//! already shared (the bounded D2 overlaps); and a cut is kept only when every part of the
//! patch still stacks in a simple path, so both stages keep every patch topologically feasible.
//!
//! **Size** ([`size_cut`]): per patch the principal axes of its vertices' covariance and its
//! extents along them ([`pca`]). Extents sorted largest first are compared with the box's
//! dimensions sorted largest first (rank against rank: the piece may be turned so its longest
//! axis lies along the box's longest side). Each principal axis is matched with the patch's
//! largest-area strip or its largest-area chain, whichever spans more of it (the extent of the
//! strip's or chain's polyline along the axis: the one whose cutting shortens the patch along
//! it); an axis matched with the strip is shortened by across cuts, one matched with the chain by
//! stack cuts. When the matched kind is impossible (a single strip has no stack boundary, a
//! strip one quad long has no rung line), the other kind is used. [`Strategy::Paper`] cuts the matched strip or chain into
//! ⌈extent / bound⌉ equal parts counted in quads; [`Strategy::Greedy`] chooses, per patch and
//! round, among grids of cuts at equal measured lengths, sweeps that grow each piece as far as
//! it fits, and the paper's plan, by measuring every piece each would leave (and, for the whole
//! stage, keeps the paper's result when that has fewer pieces).
//!
//! **Angle** ([`angle_cut`]): per patch, per chain, A = Σ|α| of the angles between consecutive
//! T along the chain (accumulated, so a chain turning through 180° has A ≈ 180°); A_max is the
//! largest. Angle variation only accumulates across the strips, so angle cuts are stack cuts.
//! [`Strategy::Paper`] is the paper's rule read literally: k = ⌈A_max / γ⌉ equidistant cuts
//! (k cuts, so k + 1 parts) along the chain of A_max. [`Strategy::Greedy`] sweeps the stack and
//! cuts just before the accumulated angle along any chain would pass γ (a step larger than γ
//! is therefore always cut exactly where it is, which removes it), which needs the fewest
//! pieces a stack of strips can be cut into and can beat ⌈A_max / γ⌉.
//!
//! **Blocked** patches (a single quad wider than the box, every cut line taken by the other
//! side): with `refine_when_blocked` (default) the whole mesh is refined once
//! ([`crate::generate::refine`], keeping the U choice) and the partition is mapped onto it
//! (every cut edge becomes its two child edges, so seams stay where they were and the D2
//! overlaps keep their length in millimetres, i.e. `d_q` doubles in edges: see
//! [`SizeReport::d_q_factor`]); the report says so. Otherwise, or after `max_refinements`, the
//! stage fails with an error naming the patch and the bound. An angle step larger than γ
//! between two strips the other side has cut apart cannot be helped by refining and fails.
//!
//! This module does not trace print paths, orient pieces or check topology beyond the simple
//! stack test it needs to keep patches feasible (the partition module's `check_feasibility` is
//! the independent judge).

mod angle;
pub mod pca;
mod refine;
mod size;
mod tilt;
mod work;

use std::sync::Arc;

use crate::mesh::Family;
use crate::partition::{Partition, PartitionError};
use work::Work;

/// The robot's reachable box of the paper's setup, mm.
pub const DEFAULT_BOX_MM: [f64; 3] = [500.0; 3];
/// The paper's maximum print angle variation, degrees.
pub const DEFAULT_GAMMA_DEG: f64 = 90.0;
/// Default bound on rounds of cutting and re-checking.
pub const DEFAULT_MAX_ROUNDS: u32 = 64;
/// Default bound on global refinements when blocked (each multiplies the faces by 4).
pub const DEFAULT_MAX_REFINEMENTS: u32 = 2;
pub use crate::cap::DEFAULT_MAX_TILT_DEG;
/// Default distance of the walls from the mid surface the tilt is measured at, mm: the
/// default `Offset` (`t/2 − n/2` with `n` = 2.5 mm, `t` = 4n).
pub const DEFAULT_WALL_OFFSET_MM: f64 = 3.75;

/// Where cuts go.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Strategy {
    /// The paper's rules: size, ⌈extent / bound⌉ equal parts of the matched strip; angle,
    /// k = ⌈A_max / γ⌉ equidistant cuts (k + 1 parts) along the chain of A_max.
    #[default]
    Paper,
    /// Cuts placed by what the pieces measure: each piece is extended as far as it still fits
    /// (size: its own PCA extents; angle: the accumulated angle along every chain).
    Greedy,
}

impl Strategy {
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Paper => "paper",
            Strategy::Greedy => "greedy",
        }
    }
}

/// Parameters of [`size_cut`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SizeOptions {
    /// The reachable box, mm (any order: compared sorted with the sorted extents).
    pub box_mm: [f64; 3],
    pub strategy: Strategy,
    /// Refine the whole mesh when no cut can make a patch fit (else fail).
    pub refine_when_blocked: bool,
    pub max_refinements: u32,
    pub max_rounds: u32,
    /// A cut across one side's strips runs along the boundary between two of the other side's
    /// strips, where the other side's angle cut may later need to cut (a step of its print
    /// direction larger than its γ can only be removed there). Rung lines along which the
    /// other side's print direction turns by more than this in one step, degrees, are used only
    /// when no other line is free. Default 30°.
    pub reserve_crease_deg: f64,
}

/// Default [`SizeOptions::reserve_crease_deg`].
pub const DEFAULT_RESERVE_CREASE_DEG: f64 = 30.0;

impl Default for SizeOptions {
    fn default() -> Self {
        SizeOptions {
            box_mm: DEFAULT_BOX_MM,
            reserve_crease_deg: DEFAULT_RESERVE_CREASE_DEG,
            strategy: Strategy::Paper,
            refine_when_blocked: true,
            max_refinements: DEFAULT_MAX_REFINEMENTS,
            max_rounds: DEFAULT_MAX_ROUNDS,
        }
    }
}

/// Parameters of [`angle_cut`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct AngleOptions {
    /// The maximum print angle variation γ, degrees.
    pub gamma_deg: f64,
    pub strategy: Strategy,
    /// When given, pieces that the angle cuts leave larger than this box (a part's PCA box can
    /// be larger than its parent's) are size-cut again with the same strategy; size cuts never
    /// increase a patch's angle variation. Default: the default box.
    pub box_mm: Option<[f64; 3]>,
    /// When given, patches are cut further until each can be oriented with every wall print
    /// direction within this angle of the vertical (the tilt cut, see the module docs);
    /// degrees, default [`DEFAULT_MAX_TILT_DEG`].
    pub max_tilt_deg: Option<f64>,
    /// The walls' distance from the mid surface at which the tilt is measured (both sides:
    /// the bound holds for any `Offset` up to this distance), mm.
    pub wall_offset_mm: f64,
    /// Which axis within the tilt bound each patch is recorded to be printed along.
    pub orient_for: crate::cap::OrientRule,
    pub refine_when_blocked: bool,
    pub max_refinements: u32,
    pub max_rounds: u32,
}

impl Default for AngleOptions {
    fn default() -> Self {
        AngleOptions {
            gamma_deg: DEFAULT_GAMMA_DEG,
            strategy: Strategy::Paper,
            box_mm: Some(DEFAULT_BOX_MM),
            max_tilt_deg: Some(DEFAULT_MAX_TILT_DEG),
            wall_offset_mm: DEFAULT_WALL_OFFSET_MM,
            orient_for: crate::cap::OrientRule::LeastSupport,
            refine_when_blocked: true,
            max_refinements: DEFAULT_MAX_REFINEMENTS,
            max_rounds: DEFAULT_MAX_ROUNDS,
        }
    }
}

/// What one patch measures.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PatchMeasure {
    pub faces: usize,
    pub strips: usize,
    /// PCA extents, largest first, mm.
    pub extents_mm: [f64; 3],
    /// The principal axes of `extents_mm` (unit vectors).
    pub axes: [[f64; 3]; 3],
    /// A_max: the largest total angle variation of T along one of its chains, degrees.
    pub angle_variation_deg: f64,
}

/// A global refinement made because a patch was blocked.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Refinement {
    pub faces_before: usize,
    pub faces_after: usize,
    /// The blocked patch that asked for it, in words.
    pub reason: String,
}

/// What [`size_cut`] did.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SizeReport {
    pub box_mm: [f64; 3],
    pub strategy: Strategy,
    /// Cut lines added per side (U, V): the paper's "#geometric cuts" of this stage.
    pub cuts: [usize; 2],
    /// Patches per side before and after.
    pub input_pieces: [usize; 2],
    pub pieces: [usize; 2],
    /// Per side Σ over the input patches of max over axes ⌈extent / bound⌉: a naive bound on
    /// the pieces, not a proof (PCA boxes of parts are not parts of PCA boxes).
    pub naive_bound: [usize; 2],
    pub rounds: u32,
    pub refinements: Vec<Refinement>,
    /// 2^refinements: one edge of the input mesh is this many edges of the output mesh, so the
    /// D2 overlap bound for `check_feasibility` is `d_q × d_q_factor`.
    pub d_q_factor: u32,
    /// Per side, per patch of the output partition (same order).
    pub patches: [Vec<PatchMeasure>; 2],
    /// The largest PCA extent of any piece, mm.
    pub largest_extent_mm: f64,
    /// With [`Strategy::Greedy`]: the pieces per side the paper's rule gives on the same input
    /// (it is run too), and whether its result was returned because it had fewer pieces.
    pub paper_pieces: Option<[usize; 2]>,
    pub used_paper_rule: bool,
}

/// What [`angle_cut`] did.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AngleReport {
    pub gamma_deg: f64,
    pub strategy: Strategy,
    /// Angle cut lines added per side (U, V): the paper's "#geometric cuts" of this stage.
    pub cuts: [usize; 2],
    /// Size cut lines added afterwards to keep pieces inside `AngleOptions::box_mm`.
    pub size_recuts: [usize; 2],
    /// Tilt cut lines added per side (counted apart from the paper's geometric cuts).
    pub tilt_cuts: [usize; 2],
    pub input_pieces: [usize; 2],
    pub pieces: [usize; 2],
    /// Per side Σ over the input patches of max(1, ⌈A_max / γ⌉): a naive bound (a cut at a
    /// crease removes the crease's step and can beat it).
    pub naive_bound: [usize; 2],
    pub rounds: u32,
    pub refinements: Vec<Refinement>,
    /// See [`SizeReport::d_q_factor`] (relative to this stage's input mesh).
    pub d_q_factor: u32,
    pub patches: [Vec<PatchMeasure>; 2],
    /// Per side, the largest A_max over its pieces, degrees.
    pub max_angle_variation_deg: [f64; 2],
    /// Per side, the largest tilt any piece is left with once oriented, degrees (0 without a
    /// tilt bound), and per patch its orientation.
    pub max_tilt_deg: [f64; 2],
    pub orientations: [Vec<crate::partition::PatchOrientation>; 2],
    pub largest_extent_mm: f64,
}

/// Why a geometric stage failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeometricError {
    #[error("{stage}: option `{option}` must be {expected}, got {found}")]
    BadOption { stage: &'static str, option: &'static str, expected: &'static str, found: String },
    #[error("{stage}: input side {} patch {patch} ({faces} faces) is not topologically feasible: its strips do not stack in a simple path", side.name())]
    InfeasibleInput { stage: &'static str, side: Family, patch: usize, faces: usize },
    #[error(
        "size cut, side {}: the patch with lowest face {first_face} ({faces} faces, part of input patch \
         {input_patch}) measures {extent_mm:.1} mm along its principal axis {axis}, more than the box bound \
         {bound_mm:.1} mm, and {why}{}", side.name(), refined_note(*refinements)
    )]
    SizeBlocked {
        side: Family,
        first_face: u32,
        faces: usize,
        input_patch: usize,
        axis: usize,
        extent_mm: f64,
        bound_mm: f64,
        why: String,
        refinements: u32,
    },
    #[error(
        "angle cut, side {}: the patch with lowest face {first_face} ({faces} faces, part of input patch \
         {input_patch}) has an angle variation of {a_max_deg:.1}°, more than γ = {gamma_deg}°, and {why}{}",
        side.name(), refined_note(*refinements)
    )]
    AngleBlocked {
        side: Family,
        first_face: u32,
        faces: usize,
        input_patch: usize,
        a_max_deg: f64,
        gamma_deg: f64,
        why: String,
        refinements: u32,
    },
    #[error(
        "tilt cut, side {}: the patch with lowest face {first_face} ({faces} faces, part of input patch \
         {input_patch}) needs its print directions tilted up to {tilt_deg:.1}° from the vertical however it is \
         oriented, more than the bound of {bound_deg}°, and {why}{}",
        side.name(), refined_note(*refinements)
    )]
    TiltBlocked {
        side: Family,
        first_face: u32,
        faces: usize,
        input_patch: usize,
        tilt_deg: f64,
        bound_deg: f64,
        why: String,
        refinements: u32,
    },
    #[error("{stage}: still cutting after {rounds} rounds (side {}, patch with lowest face {first_face})", side.name())]
    NotConverged { stage: &'static str, rounds: u32, side: Family, first_face: u32 },
    #[error("{stage}: refining the blocked mesh failed: {message}")]
    Refine { stage: &'static str, message: String },
    #[error(transparent)]
    Partition(#[from] PartitionError),
}

fn refined_note(refinements: u32) -> String {
    match refinements {
        0 => String::new(),
        n => format!(" (after {n} refinement{} of the mesh)", if n == 1 { "" } else { "s" }),
    }
}

/// Options shared by both stages' loops.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rounds {
    pub refine_when_blocked: bool,
    pub max_refinements: u32,
    pub max_rounds: u32,
}

/// What a stage did with one patch in one round.
pub(crate) enum Outcome {
    Fits,
    Cut,
    Blocked(Block),
}

/// A patch no cut can help (in this mesh).
pub(crate) struct Block {
    pub side: Family,
    pub first_face: u32,
    pub faces: usize,
    pub what: BlockKind,
    pub why: String,
    /// Whether a finer mesh gives new cut lines that can help.
    pub refine_helps: bool,
}

pub(crate) enum BlockKind {
    Size { axis: usize, extent_mm: f64, bound_mm: f64 },
    Angle { a_max_deg: f64, gamma_deg: f64 },
    Tilt { tilt_deg: f64, bound_deg: f64 },
}

impl Block {
    fn describe(&self) -> String {
        let what = match self.what {
            BlockKind::Size { extent_mm, bound_mm, .. } => format!("{extent_mm:.1} mm > {bound_mm:.1} mm"),
            BlockKind::Angle { a_max_deg, gamma_deg } => format!("A_max {a_max_deg:.1}° > γ {gamma_deg}°"),
            BlockKind::Tilt { tilt_deg, bound_deg } => format!("tilt {tilt_deg:.1}° > {bound_deg}°"),
        };
        format!(
            "side {} patch with lowest face {} ({} faces): {what}, {}",
            self.side.name(),
            self.first_face,
            self.faces,
            self.why
        )
    }

    fn into_error(self, input: &Partition, refinements: u32) -> GeometricError {
        let input_face = self.first_face >> (2 * refinements);
        let input_patch =
            input.sides[self.side.index()].face_patch.get(input_face as usize).copied().unwrap_or(0) as usize;
        match self.what {
            BlockKind::Size { axis, extent_mm, bound_mm } => GeometricError::SizeBlocked {
                side: self.side,
                first_face: self.first_face,
                faces: self.faces,
                input_patch,
                axis,
                extent_mm,
                bound_mm,
                why: self.why,
                refinements,
            },
            BlockKind::Angle { a_max_deg, gamma_deg } => GeometricError::AngleBlocked {
                side: self.side,
                first_face: self.first_face,
                faces: self.faces,
                input_patch,
                a_max_deg,
                gamma_deg,
                why: self.why,
                refinements,
            },
            BlockKind::Tilt { tilt_deg, bound_deg } => GeometricError::TiltBlocked {
                side: self.side,
                first_face: self.first_face,
                faces: self.faces,
                input_patch,
                tilt_deg,
                bound_deg,
                why: self.why,
                refinements,
            },
        }
    }
}

/// Runs rounds of `per_patch` over every patch of both sides (U first) until a round changes
/// nothing; refines when only blocked patches are left and refining may help. Returns the
/// number of rounds.
pub(crate) fn run_rounds(
    w: &mut Work,
    stage: &'static str,
    input: &Partition,
    opts: Rounds,
    refinements: &mut Vec<Refinement>,
    mut per_patch: impl FnMut(&mut Work, Family, &[u32]) -> Outcome,
) -> Result<u32, GeometricError> {
    let mut last_cut_face = (Family::U, 0u32);
    // Patches that fitted last round and were not cut are unchanged (cuts of one side only
    // change the patches they are made in): (lowest face, faces) per side.
    let mut settled: [Vec<(u32, usize)>; 2] = [Vec::new(), Vec::new()];
    let mut mesh_faces = w.mesh.num_faces();
    for round in 1..=opts.max_rounds {
        if w.mesh.num_faces() != mesh_faces {
            settled = [Vec::new(), Vec::new()];
            mesh_faces = w.mesh.num_faces();
        }
        let mut cut_any = false;
        let mut blocks: Vec<Block> = Vec::new();
        for side in Family::BOTH {
            let before = std::mem::take(&mut settled[side.index()]);
            for faces in w.patches(side) {
                let key = (faces[0], faces.len());
                if before.binary_search(&key).is_ok() {
                    settled[side.index()].push(key);
                    continue;
                }
                match per_patch(w, side, &faces) {
                    Outcome::Fits => settled[side.index()].push(key),
                    Outcome::Cut => {
                        cut_any = true;
                        last_cut_face = (side, faces[0]);
                    }
                    Outcome::Blocked(b) => blocks.push(b),
                }
            }
            settled[side.index()].sort_unstable();
        }
        let levels = w.edge_maps.len() as u32;
        if let Some(i) = blocks.iter().position(|b| !b.refine_helps) {
            return Err(blocks.swap_remove(i).into_error(input, levels));
        }
        if cut_any {
            continue;
        }
        let Some(block) = blocks.into_iter().next() else { return Ok(round) };
        let room = (w.mesh.num_faces() as u64) * 4 <= crate::generate::MAX_FACES;
        if opts.refine_when_blocked && (refinements.len() as u32) < opts.max_refinements && room {
            let before = w.mesh.num_faces();
            w.refine().map_err(|message| GeometricError::Refine { stage, message })?;
            refinements.push(Refinement {
                faces_before: before,
                faces_after: w.mesh.num_faces(),
                reason: block.describe(),
            });
            continue;
        }
        return Err(block.into_error(input, levels));
    }
    Err(GeometricError::NotConverged {
        stage,
        rounds: opts.max_rounds,
        side: last_cut_face.0,
        first_face: last_cut_face.1,
    })
}

/// The working state for a partition: its mesh and both sides' cut masks. Fails when a patch
/// of the input is not a simple stack.
fn start(stage: &'static str, p: &Partition) -> Result<Work, GeometricError> {
    let n_e = p.mesh.num_edges();
    let masks = [0, 1].map(|k| {
        let mut m = vec![false; n_e];
        for &e in &p.sides[k].cut {
            if let Some(x) = m.get_mut(e as usize) {
                *x = true;
            }
        }
        m
    });
    let mut w = Work::new(p.mesh.clone(), masks);
    for side in Family::BOTH {
        for (i, patch) in p.sides[side.index()].patches.iter().enumerate() {
            if !w.feasible(side, &patch.faces) {
                return Err(GeometricError::InfeasibleInput { stage, side, patch: i, faces: patch.faces.len() });
            }
        }
    }
    Ok(w)
}

/// The output partition: the input's cuts (mapped through any refinements, with its seams and
/// D2 overlap records) plus the cuts this stage added.
fn finish(w: &Work, input: &Partition) -> Result<Partition, GeometricError> {
    if w.edge_maps.is_empty() {
        return Ok(input.with_added_cuts([&w.added[0], &w.added[1]])?);
    }
    let base = refine::map_partition(input, &w.mesh, &w.edge_maps)?;
    Ok(base.with_added_cuts([&w.added[0], &w.added[1]])?)
}

/// Per side, per patch of `p`, what it measures (PCA extents and axes, A_max).
pub fn measure_partition(p: &Partition) -> [Vec<PatchMeasure>; 2] {
    let n_e = p.mesh.num_edges();
    let masks = [0, 1].map(|k| {
        let mut m = vec![false; n_e];
        for &e in &p.sides[k].cut {
            if let Some(x) = m.get_mut(e as usize) {
                *x = true;
            }
        }
        m
    });
    let mut w = Work::new(p.mesh.clone(), masks);
    measure_all(&mut w, p)
}

fn measure_all(w: &mut Work, p: &Partition) -> [Vec<PatchMeasure>; 2] {
    [Family::U, Family::V].map(|side| {
        p.sides[side.index()]
            .patches
            .iter()
            .map(|patch| {
                let m = w.measure(side, &patch.faces);
                PatchMeasure {
                    faces: patch.faces.len(),
                    strips: patch.strips.len(),
                    extents_mm: m.principal.extents,
                    axes: m.principal.axes.map(|a| a.to_array()),
                    angle_variation_deg: m.a_max,
                }
            })
            .collect()
    })
}

fn largest_extent(patches: &[Vec<PatchMeasure>; 2]) -> f64 {
    patches.iter().flatten().map(|m| m.extents_mm[0]).fold(0.0, f64::max)
}

fn check_box(stage: &'static str, box_mm: [f64; 3]) -> Result<(), GeometricError> {
    if box_mm.iter().all(|b| b.is_finite() && *b > 0.0) {
        Ok(())
    } else {
        Err(GeometricError::BadOption {
            stage,
            option: "box_mm",
            expected: "three finite lengths > 0",
            found: format!("{box_mm:?}"),
        })
    }
}

fn check_rounds(stage: &'static str, max_rounds: u32) -> Result<(), GeometricError> {
    if max_rounds >= 1 {
        Ok(())
    } else {
        Err(GeometricError::BadOption { stage, option: "max_rounds", expected: "at least 1", found: "0".into() })
    }
}

/// Adds size cuts to `p` until every patch's PCA extents fit the box (see the module docs).
/// The result keeps every patch a simple stack and adds no edge cut on both sides. When the
/// mesh had to be refined, the returned partition is on the refined mesh. The result's
/// `record` is the input's with this stage added (its `d_q` scaled by
/// [`SizeReport::d_q_factor`], its size cuts, refinements and largest extent).
///
/// With [`Strategy::Greedy`] the paper's rule is run on the same input as well, and its result
/// is returned instead when it has fewer pieces in total (the report says so): the two sides
/// compete for cut lines, and a search that is better patch by patch is not always better for
/// the whole.
pub fn size_cut(p: &Partition, opts: &SizeOptions) -> Result<(Partition, SizeReport), GeometricError> {
    if opts.strategy == Strategy::Paper {
        return size_cut_with(p, opts);
    }
    let greedy = size_cut_with(p, opts);
    let paper = size_cut_with(p, &SizeOptions { strategy: Strategy::Paper, ..*opts });
    let total = |r: &SizeReport| r.pieces[0] + r.pieces[1];
    match (greedy, paper) {
        (Ok((gp, mut gr)), Ok((pp, pr))) => {
            gr.paper_pieces = Some(pr.pieces);
            if total(&pr) < total(&gr) {
                let report = SizeReport {
                    strategy: Strategy::Greedy,
                    paper_pieces: Some(pr.pieces),
                    used_paper_rule: true,
                    ..pr
                };
                Ok((pp, report))
            } else {
                Ok((gp, gr))
            }
        }
        (Ok(g), Err(_)) => Ok(g),
        (Err(_), Ok((pp, pr))) => {
            let report =
                SizeReport { strategy: Strategy::Greedy, paper_pieces: Some(pr.pieces), used_paper_rule: true, ..pr };
            Ok((pp, report))
        }
        (Err(e), Err(_)) => Err(e),
    }
}

fn size_cut_with(p: &Partition, opts: &SizeOptions) -> Result<(Partition, SizeReport), GeometricError> {
    const STAGE: &str = "size cut";
    check_box(STAGE, opts.box_mm)?;
    check_rounds(STAGE, opts.max_rounds)?;
    let mut w = start(STAGE, p)?;
    w.reserve_crease_deg = opts.reserve_crease_deg;
    let bounds = pca::sorted_box(opts.box_mm);
    let input_measures = measure_all(&mut w, p);
    let naive_bound = [0, 1].map(|k| {
        input_measures[k]
            .iter()
            .map(|m| (0..3).map(|i| parts_needed(m.extents_mm[i], bounds[i])).max().unwrap_or(1))
            .sum()
    });
    let mut refinements = Vec::new();
    let rounds_opts = Rounds {
        refine_when_blocked: opts.refine_when_blocked,
        max_refinements: opts.max_refinements,
        max_rounds: opts.max_rounds,
    };
    let strategy = opts.strategy;
    let rounds = run_rounds(&mut w, STAGE, p, rounds_opts, &mut refinements, |w, side, faces| {
        size::size_patch(w, side, faces, &bounds, strategy)
    })?;
    let mut out = finish(&w, p)?;
    let patches = measure_all(&mut w, &out);
    let record = &mut out.record;
    *record = p.record.clone();
    record.d_q *= 1 << refinements.len();
    record.refinements += refinements.len() as u32;
    for (total, n) in record.size_cuts.iter_mut().zip(w.lines) {
        *total += n as u32;
    }
    record.largest_extent_mm = Some(largest_extent(&patches));
    let report = SizeReport {
        box_mm: opts.box_mm,
        strategy,
        cuts: w.lines,
        input_pieces: p.patch_counts(),
        pieces: out.patch_counts(),
        naive_bound,
        rounds,
        d_q_factor: 1 << refinements.len(),
        refinements,
        largest_extent_mm: largest_extent(&patches),
        patches,
        paper_pieces: None,
        used_paper_rule: false,
    };
    Ok((out, report))
}

/// Adds angle cuts to `p` until no patch's A_max exceeds γ (see the module docs), then, when
/// `opts.box_mm` is given, size cuts for pieces that no longer fit the box. The result's
/// `record` is the input's with this stage added (angle cuts, size re-cuts, refinements, A_max
/// per side, largest extent).
pub fn angle_cut(p: &Partition, opts: &AngleOptions) -> Result<(Partition, AngleReport), GeometricError> {
    const STAGE: &str = "angle cut";
    let gamma = opts.gamma_deg;
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(GeometricError::BadOption {
            stage: STAGE,
            option: "gamma_deg",
            expected: "a finite angle > 0",
            found: gamma.to_string(),
        });
    }
    if let Some(b) = opts.box_mm {
        check_box(STAGE, b)?;
    }
    check_rounds(STAGE, opts.max_rounds)?;
    if let Some(t) = opts.max_tilt_deg {
        if !(t.is_finite() && t > 0.0 && t < 90.0) {
            return Err(GeometricError::BadOption {
                stage: STAGE,
                option: "max_tilt_deg",
                expected: "an angle in (0, 90) degrees",
                found: t.to_string(),
            });
        }
    }
    if !(opts.wall_offset_mm.is_finite() && opts.wall_offset_mm >= 0.0) {
        return Err(GeometricError::BadOption {
            stage: STAGE,
            option: "wall_offset_mm",
            expected: "a finite distance ≥ 0",
            found: opts.wall_offset_mm.to_string(),
        });
    }
    let mut w = start(STAGE, p)?;
    let input_measures = measure_all(&mut w, p);
    let naive_bound =
        [0, 1].map(|k| input_measures[k].iter().map(|m| parts_needed(m.angle_variation_deg, gamma)).sum());
    let mut refinements = Vec::new();
    let rounds_opts = Rounds {
        refine_when_blocked: opts.refine_when_blocked,
        max_refinements: opts.max_refinements,
        max_rounds: opts.max_rounds,
    };
    let strategy = opts.strategy;
    let offset = opts.wall_offset_mm;
    // Angle rounds, then tilt rounds, then size rounds for the box. Each kind of cut only
    // splits patches, which never widens another kind's measure (an angle variation, a cap of
    // print directions, a box), but a refinement one of them needs may (a finer chain follows
    // the surface's turn more closely), so all run again after one; refinements are bounded,
    // so this ends.
    let mut rounds = 0;
    let mut angle_lines = [0usize; 2];
    let mut tilt_lines = [0usize; 2];
    let count = |w: &Work, before: [usize; 2], total: &mut [usize; 2]| {
        for (k, t) in total.iter_mut().enumerate() {
            *t += w.lines[k] - before[k];
        }
    };
    loop {
        let refined = refinements.len();
        let before = w.lines;
        rounds += run_rounds(&mut w, STAGE, p, rounds_opts, &mut refinements, |w, side, faces| {
            angle::angle_patch(w, side, faces, gamma, strategy)
        })?;
        count(&w, before, &mut angle_lines);
        if let Some(bound) = opts.max_tilt_deg {
            let before = w.lines;
            rounds += run_rounds(&mut w, STAGE, p, rounds_opts, &mut refinements, |w, side, faces| {
                tilt::tilt_patch(w, side, faces, bound, offset)
            })?;
            count(&w, before, &mut tilt_lines);
        }
        if let Some(b) = opts.box_mm {
            let bounds = pca::sorted_box(b);
            w.reserve_crease_deg = gamma;
            // Each patch fits the box along its principal axes, then (with the tilt bound, where
            // its orientation is known) printed along its axis with its support.
            rounds += run_rounds(&mut w, STAGE, p, rounds_opts, &mut refinements, |w, side, faces| {
                match (size::size_patch(w, side, faces, &bounds, strategy), opts.max_tilt_deg) {
                    (Outcome::Fits, Some(bound)) => {
                        tilt::fit_oriented(w, side, faces, b, bound, offset, opts.orient_for, strategy)
                    }
                    (outcome, _) => outcome,
                }
            })?;
            w.reserve_crease_deg = f64::INFINITY;
        }
        if refinements.len() == refined {
            break;
        }
    }
    let mut out = finish(&w, p)?;
    let patches = measure_all(&mut w, &out);
    let max_angle = [0, 1].map(|k| patches[k].iter().map(|m| m.angle_variation_deg).fold(0.0, f64::max));
    let orientations = match opts.max_tilt_deg {
        Some(bound) => orientations(&mut w, &out, offset, bound, opts.orient_for),
        None => [Vec::new(), Vec::new()],
    };
    let max_tilt = [0, 1].map(|k| orientations[k].iter().map(|o| o.tilt_deg).fold(0.0, f64::max));
    let record = &mut out.record;
    *record = p.record.clone();
    record.d_q *= 1 << refinements.len();
    record.refinements += refinements.len() as u32;
    for k in 0..2 {
        record.angle_cuts[k] += angle_lines[k] as u32;
        record.tilt_cuts[k] += tilt_lines[k] as u32;
        record.size_cuts[k] += (w.lines[k] - angle_lines[k] - tilt_lines[k]) as u32;
    }
    record.max_angle_variation_deg = Some(max_angle);
    record.max_tilt_deg = opts.max_tilt_deg;
    record.orientations = orientations.clone();
    record.largest_extent_mm = Some(largest_extent(&patches));
    let report = AngleReport {
        gamma_deg: gamma,
        strategy,
        cuts: angle_lines,
        size_recuts: [0, 1].map(|k| w.lines[k] - angle_lines[k] - tilt_lines[k]),
        tilt_cuts: tilt_lines,
        input_pieces: p.patch_counts(),
        pieces: out.patch_counts(),
        naive_bound,
        rounds,
        d_q_factor: 1 << refinements.len(),
        refinements,
        max_angle_variation_deg: max_angle,
        max_tilt_deg: max_tilt,
        orientations,
        largest_extent_mm: largest_extent(&patches),
        patches,
    };
    Ok((out, report))
}

/// Per side, per patch of `p` (on `w`'s mesh and cuts), the orientation the tilt cut leaves it
/// with (see [`tilt::patch_orientation`]).
fn orientations(
    w: &mut Work,
    p: &Partition,
    offset: f64,
    bound: f64,
    rule: crate::cap::OrientRule,
) -> [Vec<crate::partition::PatchOrientation>; 2] {
    Family::BOTH.map(|side| {
        p.sides[side.index()]
            .patches
            .iter()
            .map(|patch| {
                let first = patch.strips.first().and_then(|s| s.faces.first()).copied().unwrap_or(patch.faces[0]);
                let cap = tilt::patch_orientation(w, side, &patch.faces, first, offset, bound, rule);
                crate::partition::PatchOrientation {
                    first_face: patch.faces[0],
                    faces: patch.faces.len() as u32,
                    up: cap.axis.to_array(),
                    tilt_deg: cap.radius_deg,
                }
            })
            .collect()
    })
}

/// ⌈x / bound⌉ parts, at least 1, with the tolerance of [`pca::within`] (so an extent equal to
/// the bound needs one part).
pub(crate) fn parts_needed(x: f64, bound: f64) -> usize {
    if pca::within(x, bound) {
        return 1;
    }
    let k = (x / bound).ceil().max(1.0);
    let k = if pca::within(x, bound * (k - 1.0)) { k - 1.0 } else { k };
    (k.max(2.0) as usize).min(1 << 20)
}

/// The shared mesh type, for the refinement module.
pub(crate) type MeshArc = Arc<crate::mesh::SdqMesh>;
