//! Robot export: turns the final fabrication stage, [`FabricatedPieces`], into the
//! files a fabricator takes to the robot and to a viewer, as bytes with relative paths.
//!
//! [`export()`] writes, per piece (named [`piece_name`]: side and patch, e.g. `U00`, `V02`), in
//! a folder of that name:
//!
//! | file | format | module |
//! |---|---|---|
//! | `U00/U00_part01.script`, … | URScript for a UR robot (UR10 by default, or UR10e): poses in metres and axis-angle radians, `movep` with non-overlapping blends, flow on an analog output, split into self-contained parts, every pose checked with the arm's inverse kinematics | [`urscript`], [`preflight`], [`kinematics`] |
//! | `U00/U00_printpoints.json` | compas_slicer `out_printpoints.json` layout (flat `"0".."N"`), readable by `PrintPoint.from_data` | [`printpoints`] |
//! | `U00/U00.obj` | OBJ (mm, print frame): objects `wall` (the offset wall quads), `support` and `ribs` (bead ribbons) | [`obj`] |
//! | `U00/U00.glb` | binary glTF 2.0 (metres, Y up, print frame): the wall as triangles, every path a `LINE_STRIP` with `COLOR_0` and `_LAYER_HEIGHT` | [`glb`] |
//!
//! and for the whole run `assembly.md` and `assembly.json` (the paper's alternating assembly
//! order and the screw points, [`assembly`]), `assembly.glb` (every wall back in model
//! coordinates, screws as points) and `manifest.json` (pieces, files, robot settings, totals).
//! [`ExportOptions::formats`] selects what is written (default: everything).
//! [`ExportOptions::layout`] [`Layout::CompasSlicer`] writes each piece's print points as
//! `U00/output/out_printpoints.json` instead, where compas_slicer's Grasshopper loader
//! (`load_printpoints(path, "U00", "out_printpoints.json")`) looks; `manifest.json` lists the
//! paths written either way.
//!
//! **Preflight.** Every piece's program is solved with the robot's inverse kinematics on one
//! branch ([`preflight`]); the report goes into the piece's `manifest.json` entry (and, through
//! the node, `stats.json`). When a piece fails it, nothing is exported: the error names each
//! failing piece, its poses (print point and position) and the reasons. With
//! [`ExportOptions::strict`] off, everything is written and the failures are only listed.
//!
//! **Motion.** Before its program is made, a piece gets the points the motion rules need
//! ([`motion::plan_moves`]: fast turns split, travels lifted above the print). Its program is
//! then checked with the tool model of the chain (the one `Support` placed the plate with) at
//! poses sampled along every move: nothing of the tool below the plate, and while extruding no
//! turn of the tool frame over [`motion::MotionOptions`]'s bounds (45° between consecutive
//! poses, 90°/s; moves that turn too fast are first slowed down, their flow with them). The
//! result goes into the manifest entry; a piece that fails is refused like a failed check.
//!
//! Units follow `robot-export-conventions.md`: URScript in m, rad, m/s; print points and OBJ in
//! millimetres like the pieces (print frame: build plate at z = 0); glTF in metres, Y up.
//!
//! This module produces bytes only: writing them (atomically) is the engine's job, and so is the
//! node wrapper and `stats.json`. It does not change the pieces: every number comes from the
//! fabrication stages (positions, T, h, w, speed, flow, segment types), except the points the
//! motion rules add (moves split where T turns fast, lifted travels) and the speed and flow of
//! moves slowed down to the turn-rate bound.

use std::path::PathBuf;

use crate::fab::checks::{named_failures, CheckFailure};
use crate::fab::{FabricatedPieces, Piece};

pub mod assembly;
pub mod clearance;
mod decimal;
pub mod frames;
pub mod glb;
pub mod kinematics;
pub mod motion;
pub mod obj;
pub mod preflight;
pub mod printpoints;
pub mod urscript;

pub use assembly::{assembly_order, AssemblyOrder, AssemblyStep};
pub use frames::{ToolAxis, ToolSpin};
pub use kinematics::{Branch, RobotModel};
pub use preflight::{Preflight, PreflightOptions};
pub use urscript::{RobotOptions, ScriptPart};

/// One file of an export: a path relative to the export folder and its content.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExportFile {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
}

/// What can be exported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum Format {
    /// `<piece>/<piece>_partNN.script`.
    #[serde(rename = "urscript")]
    UrScript,
    /// `<piece>/<piece>_printpoints.json` (or where [`ExportOptions::layout`] puts it).
    #[serde(rename = "printpoints")]
    PrintPoints,
    /// `<piece>/<piece>.obj`.
    #[serde(rename = "obj")]
    Obj,
    /// `<piece>/<piece>.glb` and `assembly.glb`.
    #[serde(rename = "gltf")]
    Gltf,
    /// `assembly.md`, `assembly.json`.
    #[serde(rename = "assembly")]
    Assembly,
}

impl Format {
    pub const ALL: [Format; 5] = [Format::UrScript, Format::PrintPoints, Format::Obj, Format::Gltf, Format::Assembly];

    /// The name used in graphs and in `manifest.json`.
    pub fn name(self) -> &'static str {
        match self {
            Format::UrScript => "urscript",
            Format::PrintPoints => "printpoints",
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Assembly => "assembly",
        }
    }

    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// Where each piece's print points go (the other files do not move).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Layout {
    /// `<piece>/<piece>_printpoints.json` (default): every file of a piece in its folder, named
    /// after it.
    #[default]
    PerPiece,
    /// `<piece>/output/out_printpoints.json`: compas_slicer's own layout, which its Grasshopper
    /// loader reads (folder = the piece, file = `out_printpoints.json`).
    CompasSlicer,
}

impl Layout {
    pub const ALL: [Layout; 2] = [Layout::PerPiece, Layout::CompasSlicer];

    /// The name used in graphs.
    pub fn name(self) -> &'static str {
        match self {
            Layout::PerPiece => "PerPiece",
            Layout::CompasSlicer => "CompasSlicer",
        }
    }

    pub fn from_name(name: &str) -> Option<Layout> {
        Layout::ALL.into_iter().find(|l| l.name() == name)
    }

    /// The print points' path of the piece `name`, relative to the export folder.
    pub fn printpoints_path(self, name: &str) -> PathBuf {
        match self {
            Layout::PerPiece => PathBuf::from(name).join(format!("{name}_printpoints.json")),
            Layout::CompasSlicer => PathBuf::from(name).join("output").join("out_printpoints.json"),
        }
    }
}

/// Parameters of [`export()`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ExportOptions {
    /// What to write (default all of [`Format::ALL`]). `manifest.json` is always written.
    pub formats: Vec<Format>,
    /// The robot, tool, build plate and program settings (URScript; also the tool frames and
    /// blend radii written into the print points).
    pub robot: RobotOptions,
    /// Refuse to write anything when a piece fails one of its checks or its robot preflight
    /// (default). With `false` everything is written and the failures are listed in
    /// `manifest.json`.
    pub strict: bool,
    /// Where the print points go (default [`Layout::PerPiece`]).
    pub layout: Layout,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            formats: Format::ALL.to_vec(),
            robot: RobotOptions::default(),
            strict: true,
            layout: Layout::default(),
        }
    }
}

/// What an export produced: the files, each piece's preflight (in piece order), and every
/// failed check (the pieces' stored checks, then a line per failed preflight), empty unless
/// [`ExportOptions::strict`] was off.
/// `F` is how each file is kept (as made, [`ExportFile`], unless [`export_with`] says otherwise).
#[derive(Clone, Debug, PartialEq)]
pub struct Export<F = ExportFile> {
    pub files: Vec<F>,
    pub preflight: Vec<(String, Preflight)>,
    pub check_failures: Vec<CheckFailure>,
}

impl<F> Export<F> {
    /// The pieces whose preflight failed.
    pub fn failed(&self) -> impl Iterator<Item = &(String, Preflight)> {
        self.preflight.iter().filter(|(_, p)| !p.passed)
    }
}

impl ExportOptions {
    /// Only `formats`, everything else default.
    pub fn only(formats: &[Format]) -> ExportOptions {
        ExportOptions { formats: formats.to_vec(), ..Default::default() }
    }

    pub fn wants(&self, f: Format) -> bool {
        self.formats.contains(&f)
    }

    pub fn validate(&self) -> Result<(), ExportError> {
        self.robot.validate()
    }
}

/// Why an export failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExportError {
    #[error("export: parameter `{parameter}` must be {expected}, got {found}")]
    InvalidParameter { parameter: &'static str, expected: String, found: String },
    #[error("{}", preflight_failures(.pieces, *.total))]
    PreflightFailed { pieces: Vec<(String, Preflight)>, total: usize },
    #[error(
        "piece {piece}: point {point} has flow {flow_mm3_s:.2} mm³/s, above the analog output's full scale of \
         {full_scale_mm3_s} mm³/s (raise `robot.flow_full_scale_mm3_s`)"
    )]
    FlowAboveFullScale { piece: String, point: usize, flow_mm3_s: f64, full_scale_mm3_s: f64 },
    #[error("piece {piece}: point {point} has a non-finite or invalid {field}")]
    InvalidPoint { piece: String, point: usize, field: &'static str },
    #[error("piece {piece} has no print points")]
    EmptyPiece { piece: String },
    #[error("two pieces are both named {name}")]
    DuplicateName { name: String },
    #[error(
        "{} of the pieces fail their checks, so no robot program was written (RobotExport `strict: false` writes them \
         anyway and lists the failures):{}",
        pieces_failing(failures),
        failure_lines(failures)
    )]
    ChecksFailed { failures: Vec<CheckFailure> },
}

/// Failures listed per piece in an error message.
const FAILURES_IN_MESSAGE: usize = 5;

/// A failed preflight as one line of the pieces' failed checks: `robot preflight: …`.
fn preflight_problem(p: &Preflight) -> String {
    let first = p.failures.first().map_or(String::new(), |f| format!("; first at {f}"));
    format!(
        "robot preflight: {} checks failed on IK branch {}, in {} runs of consecutive poses{first}",
        p.failure_count, p.branch, p.failure_runs
    )
}

fn preflight_failures(pieces: &[(String, Preflight)], total: usize) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "the robot preflight failed for {} of {total} pieces, so nothing was exported \
         (`strict: false` writes the programs anyway and lists the failures):",
        pieces.len()
    );
    for (name, p) in pieces {
        let _ = write!(
            s,
            "\n  piece {name} (IK branch {}; {} checks failed, in {} runs of consecutive poses):",
            p.branch, p.failure_count, p.failure_runs
        );
        for f in p.failures.iter().take(FAILURES_IN_MESSAGE) {
            let _ = write!(s, "\n    {f}");
        }
        if p.failure_runs > FAILURES_IN_MESSAGE {
            let _ = write!(
                s,
                "\n    … and {} more runs (`manifest.json` of a `strict: false` export lists the first {})",
                p.failure_runs - FAILURES_IN_MESSAGE,
                preflight::LISTED_FAILURES
            );
        }
    }
    s
}

impl ExportError {
    pub(crate) fn invalid(parameter: &'static str, expected: impl Into<String>, found: impl std::fmt::Debug) -> Self {
        ExportError::InvalidParameter { parameter, expected: expected.into(), found: format!("{found:?}") }
    }
}

fn pieces_failing(failures: &[CheckFailure]) -> usize {
    let mut names: Vec<&str> = failures.iter().map(|f| f.piece.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    names.len()
}

fn failure_lines(failures: &[CheckFailure]) -> String {
    failures.iter().map(|f| format!("\n  {}: {}", f.piece, f.problem)).collect()
}

/// A piece's name in file names and programs: its side and patch, `U00`, `V12`.
pub fn piece_name(piece: &Piece) -> String {
    piece.name()
}

/// Every file of the export (module docs), in a fixed order: per piece (in `pieces` order)
/// script parts, print points, OBJ, GLB; then the assembly files and `manifest.json`; and every
/// piece's preflight. A failed preflight is an error unless [`ExportOptions::strict`] is off.
pub fn export(pieces: &FabricatedPieces, opts: &ExportOptions) -> Result<Export, ExportError> {
    export_with(pieces, opts, |file| file)
}

/// [`export()`], each file handed to `keep` as soon as it is made (on the thread that made it)
/// and kept as `keep` returns it: a caller that stores files compressed never holds the whole
/// export uncompressed.
pub fn export_with<F: Send>(
    pieces: &FabricatedPieces,
    opts: &ExportOptions,
    keep: impl Fn(ExportFile) -> F + Sync,
) -> Result<Export<F>, ExportError> {
    use rayon::prelude::*;
    opts.validate()?;
    let names: Vec<String> = pieces.pieces.iter().map(piece_name).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(ExportError::DuplicateName { name: n.clone() });
        }
    }
    for (p, name) in pieces.pieces.iter().zip(&names) {
        if p.points().next().is_none() {
            return Err(ExportError::EmptyPiece { piece: name.clone() });
        }
    }
    let mut failures = named_failures(pieces);
    if opts.strict && !failures.is_empty() {
        return Err(ExportError::ChecksFailed { failures });
    }
    let tool = pieces.params.support.map(|s| s.tool).unwrap_or_default();
    type PieceExport<F> = (Vec<F>, Vec<PathBuf>, manifest::PieceEntry, Preflight, motion::MotionCheck);
    let per_piece: Vec<Result<PieceExport<F>, ExportError>> = pieces
        .pieces
        .par_iter()
        .zip(names.par_iter())
        .map(|(piece, name)| {
            let dir = PathBuf::from(name);
            let mut files = Vec::new();
            let mut paths = Vec::new();
            let mut add = |path: PathBuf, bytes: Vec<u8>| {
                paths.push(path.clone());
                files.push(keep(ExportFile { path, bytes }));
            };
            let Programmed { piece, mut robot, motion, plate_turn_deg } = programmed(piece, name, &opts.robot, &tool)?;
            let piece = piece.as_ref();
            if opts.wants(Format::UrScript) {
                for part in &mut robot.parts {
                    add(dir.join(&part.file_name), std::mem::take(&mut part.text).into_bytes());
                }
            }
            if opts.wants(Format::PrintPoints) {
                add(opts.layout.printpoints_path(name), printpoints::printpoints_json(piece, name, &robot));
            }
            if opts.wants(Format::Obj) {
                add(dir.join(format!("{name}.obj")), obj::piece_obj(piece, name));
            }
            if opts.wants(Format::Gltf) {
                add(dir.join(format!("{name}.glb")), glb::piece_glb(piece, name));
            }
            let entry = manifest::piece_entry(piece, name, &robot, &paths, &motion, plate_turn_deg);
            Ok((files, paths, entry, robot.preflight, motion))
        })
        .collect();
    let mut files = Vec::new();
    let mut paths: Vec<PathBuf> = Vec::new();
    let mut entries = Vec::new();
    let mut preflight = Vec::new();
    let mut motion_failures = Vec::new();
    for (r, name) in per_piece.into_iter().zip(&names) {
        let (f, piece_paths, e, p, m) = r?;
        files.extend(f);
        paths.extend(piece_paths);
        entries.push(e);
        preflight.push((name.clone(), p));
        motion_failures.extend(
            m.problems()
                .into_iter()
                .map(|problem| CheckFailure { piece: name.clone(), problem: format!("motion: {problem}") }),
        );
    }
    if opts.strict && !motion_failures.is_empty() {
        return Err(ExportError::ChecksFailed { failures: motion_failures });
    }
    failures.extend(motion_failures);
    let failed: Vec<(String, Preflight)> = preflight.iter().filter(|(_, p)| !p.passed).cloned().collect();
    if opts.strict && !failed.is_empty() {
        return Err(ExportError::PreflightFailed { pieces: failed, total: names.len() });
    }
    failures.extend(failed.iter().map(|(name, p)| CheckFailure { piece: name.clone(), problem: preflight_problem(p) }));
    let mut add = |path: &str, bytes: Vec<u8>| {
        paths.push(PathBuf::from(path));
        files.push(keep(ExportFile { path: path.into(), bytes }));
    };
    if opts.wants(Format::Assembly) {
        let order = assembly_order(pieces);
        add("assembly.json", assembly::assembly_json(pieces, &order, &names));
        add("assembly.md", assembly::assembly_markdown(pieces, &order, &names));
    }
    if opts.wants(Format::Gltf) {
        add("assembly.glb", glb::assembly_glb(pieces, &names));
    }
    let manifest = manifest::manifest_json(pieces, opts, &entries, &paths, &failures);
    files.push(keep(ExportFile { path: "manifest.json".into(), bytes: manifest }));
    Ok(Export { files, preflight, check_failures: failures })
}

/// A piece as its program prints it, and the program.
struct Programmed<'a> {
    /// The piece with the points the motion rules add and its slowed moves (borrowed when
    /// neither changed anything).
    piece: std::borrow::Cow<'a, Piece>,
    robot: urscript::RobotProgram,
    /// Its motion check, with what the planning added, how the tool leans and what was slowed.
    motion: motion::MotionCheck,
    /// How far it was turned on the plate from where Orient placed it (degrees about the
    /// plate's normal; [`RobotOptions::turn_on_plate`]).
    plate_turn_deg: f64,
}

/// The program of a piece: the points the motion rules need added (split fast turns, lifted
/// travels: [`motion::plan_moves`]), the tool's axis leaned where its body would touch the print
/// ([`clearance::Leaning`], with `tool`; again where the program's own poses still touch), the
/// program made and its poses checked ([`motion::check_poses`]), moves that turn the tool too fast
/// slowed down ([`motion::slow_down`]) and, if any was, the program made again from the slowed
/// piece with the spin already chosen (speeds change nothing of the poses), and its turns
/// checked ([`motion::check_turns`]). Where its preflight fails, the same on the piece turned on
/// the plate ([`RobotOptions::turn_on_plate`]).
fn programmed<'a>(
    piece: &'a Piece,
    name: &str,
    opts: &RobotOptions,
    tool: &crate::tool::ToolModel,
) -> Result<Programmed<'a>, ExportError> {
    let placed = programmed_as_placed(piece, name, opts, tool)?;
    if placed.robot.preflight.passed || !opts.turn_on_plate {
        return Ok(placed);
    }
    let mut best = placed;
    for turn in urscript::PLATE_TURNS_DEG {
        let mut turned = piece.clone();
        crate::fab::turn_on_plate(&mut turned, turn);
        let tried = programmed_as_placed(&turned, name, opts, tool)?;
        let tried =
            Programmed { piece: std::borrow::Cow::Owned(tried.piece.into_owned()), plate_turn_deg: turn, ..tried };
        let passed = tried.robot.preflight.passed;
        if passed || tried.robot.preflight.failure_count < best.robot.preflight.failure_count {
            best = tried;
        }
        if passed {
            break;
        }
    }
    Ok(best)
}

/// [`programmed`] on the plate where the piece is.
fn programmed_as_placed<'a>(
    piece: &'a Piece,
    name: &str,
    opts: &RobotOptions,
    tool: &crate::tool::ToolModel,
) -> Result<Programmed<'a>, ExportError> {
    use std::borrow::Cow;
    let (mut piece, plan) = match motion::plan_moves(piece, &opts.motion) {
        Some((planned, plan)) => (Cow::Owned(planned), plan),
        None => (Cow::Borrowed(piece), motion::MovePlan::default()),
    };
    let mut points: Vec<crate::fab::PrintPoint> = piece.points().copied().collect();
    let printed = clearance::Printed::of(&points);
    let mut leaning = clearance::Leaning::new(&points, &printed, tool, opts.motion.lean());
    let mut axes = leaning.axes();
    let mut robot = urscript::robot_program_along(&piece, name, opts, &axes)?;
    let check_poses = |robot: &urscript::RobotProgram| {
        let lifts = motion::Lifts { part_ends: &robot.part_ends, approach_mm: robot.approach_mm };
        motion::check_poses(&points, &robot.tool_frames, &robot.waypoints, &lifts, &printed, tool, &opts.motion)
    };
    let mut motion = check_poses(&robot);
    // The program's own poses (its waypoints, frames turning with their spin) may still touch
    // between the points the leaning looked at: lean further there and make it again.
    for _ in 0..PROGRAM_LEAN_ROUNDS {
        let mut changed = false;
        for &(i, j, f) in &motion.touching {
            changed |= leaning.lean_between(i, j, f);
        }
        if !changed {
            break;
        }
        axes = leaning.axes();
        robot = urscript::robot_program_along(&piece, name, &RobotOptions { spin: robot.spin, ..opts.clone() }, &axes)?;
        motion = check_poses(&robot);
    }
    motion.lean = leaning.report(&axes);
    drop(leaning);
    let slowed = motion::slow_down(&mut points, &robot.tool_frames, &robot.waypoints, &opts.motion);
    // Slowing down changes speeds, not poses: the pose check stands; the turns are checked at
    // the final speeds.
    motion::check_turns(&mut motion, &points, &robot.tool_frames, &robot.waypoints, &opts.motion);
    if slowed > 0 {
        let mut it = points.into_iter();
        for q in piece.to_mut().paths.iter_mut().flat_map(|path| path.points.iter_mut()) {
            *q = it.next().expect("as many points as the piece has");
        }
        robot = urscript::robot_program_along(&piece, name, &RobotOptions { spin: robot.spin, ..opts.clone() }, &axes)?;
    }
    motion.slowed_moves = slowed;
    motion.planned = plan;
    Ok(Programmed { piece, robot, motion, plate_turn_deg: 0.0 })
}

/// How many times a program is made again with more lean where its poses touch the print.
const PROGRAM_LEAN_ROUNDS: usize = 3;

mod manifest {
    //! `manifest.json`: what the export contains (format `shellflow.export/1`).

    use super::motion::MotionCheck;
    use super::preflight::Preflight;
    use super::urscript::RobotProgram;
    use std::path::PathBuf;

    use super::{CheckFailure, ExportOptions};
    use crate::fab::{FabricatedPieces, Piece};

    #[derive(serde::Serialize)]
    pub struct PieceEntry {
        pub name: String,
        pub side: &'static str,
        pub patch: u32,
        pub files: Vec<String>,
        pub points: usize,
        pub moves: usize,
        pub parts: usize,
        /// Σ length / speed of the print moves (approach and retract not included).
        pub print_time_s: f64,
        pub piece_volume_mm3: f64,
        pub support_volume_mm3: f64,
        /// Support volume over the piece's and the support's volume, percent.
        pub support_share_pct: f64,
        /// The wall beads' layer heights: smallest and largest (mm), and the share of the wall
        /// bead length outside the paths' bounds (percent).
        pub layer_height_mm: [f64; 2],
        pub layer_height_outside_pct: f64,
        pub max_flow_fraction: f64,
        /// The largest distance of a pose or its flange from the robot's base origin, m.
        pub farthest_from_base_m: f64,
        /// The inverse-kinematics checks of the piece's program.
        pub preflight: Preflight,
        /// The tool's motion along it: the plate, turns while extruding.
        pub motion: MotionCheck,
        /// Where its program is split into parts.
        pub splits: Vec<super::urscript::PartSplit>,
        /// The tool's spin about its axis the program uses (`transported` or `heading <deg>`).
        pub spin: String,
        /// How far the piece is turned on the plate about the plate's normal from where Orient
        /// placed it (degrees; nonzero where its preflight failed as placed). The print points,
        /// OBJ, GLB and `print_to_model` are all of the turned piece.
        pub plate_turn_deg: f64,
        /// The rigid motion from the piece's print frame (mm, plate at z = 0: the frame of its
        /// print points and OBJ) back to model coordinates (mm): `p_model = rotation · p +
        /// translation`, rotation as rows. Assembles the model from the exported files.
        pub print_to_model: Motion,
    }

    #[derive(serde::Serialize)]
    pub struct Motion {
        pub rotation: [[f64; 3]; 3],
        pub translation: [f64; 3],
    }

    impl Motion {
        fn of(t: &crate::fab::Transform) -> Motion {
            let r = t.rotation.transpose();
            Motion {
                rotation: [r.x_axis.to_array(), r.y_axis.to_array(), r.z_axis.to_array()],
                translation: t.translation.to_array(),
            }
        }
    }

    pub fn piece_entry(
        piece: &Piece,
        name: &str,
        robot: &RobotProgram,
        files: &[PathBuf],
        motion: &MotionCheck,
        plate_turn_deg: f64,
    ) -> PieceEntry {
        let layers = crate::fab::summary::PieceLayers::of(piece);
        PieceEntry {
            name: name.to_string(),
            side: piece.side.name(),
            patch: piece.patch,
            files: files.iter().map(|path| path.to_string_lossy().replace('\\', "/")).collect(),
            points: piece.points().count(),
            moves: robot.moves,
            parts: robot.parts.len(),
            print_time_s: robot.print_time_s,
            piece_volume_mm3: piece.summary.piece().volume_mm3,
            support_volume_mm3: piece.summary.support().volume_mm3,
            support_share_pct: layers.support_share_pct,
            layer_height_mm: layers.layer_height_mm,
            layer_height_outside_pct: layers.layer_height_outside_pct,
            max_flow_fraction: robot.max_flow_fraction,
            farthest_from_base_m: robot.farthest_m,
            preflight: robot.preflight.clone(),
            motion: motion.clone(),
            splits: robot.splits.clone(),
            spin: robot.spin.describe(),
            plate_turn_deg,
            print_to_model: Motion::of(&piece.transform.inverse()),
        }
    }

    pub fn manifest_json(
        stage: &FabricatedPieces,
        opts: &ExportOptions,
        entries: &[PieceEntry],
        files: &[PathBuf],
        failures: &[CheckFailure],
    ) -> Vec<u8> {
        let doc = serde_json::json!({
            "format": "shellflow.export/1",
            "units": {"urscript": "m, rad, m/s", "printpoints": "mm, mm/s", "obj": "mm", "gltf": "m, Y up"},
            "formats": opts.formats.iter().map(|f| f.name()).collect::<Vec<_>>(),
            "robot": opts.robot,
            "pieces": entries,
            "screws": stage.screws.len(),
            "strict": opts.strict,
            "check_failures": failures,
            "preflight_failed": entries.iter().filter(|e| !e.preflight.passed).map(|e| e.name.as_str()).collect::<Vec<_>>(),
            "files": files.iter().map(|path| path.to_string_lossy().replace('\\', "/")).collect::<Vec<_>>(),
        });
        let mut doc = doc;
        doc["robot"]["tool"] = serde_json::json!(stage.params.support.map(|s| s.tool).unwrap_or_default());
        let mut s = serde_json::to_string_pretty(&doc).expect("a manifest serializes");
        s.push('\n');
        s.into_bytes()
    }
}
