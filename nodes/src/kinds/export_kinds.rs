//! `RobotExport`: the end of the pipeline. Its output (type `Export`) is the set of files of the
//! export folder plus the run's `stats.json` row; the engine writes the files into `dir`
//! atomically, skipping those whose content did not change.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use shellflow_engine::{
    Artifact, Data, FnKind, KindSpec, NodeError, ParamSpec, ParamType, Params, PathRole, Registry, RunContext, Value,
};

use super::{get, value};
use crate::export::motion::MotionOptions;
use crate::export::{
    self, Branch, ExportOptions, Format, Layout, PreflightOptions, RobotModel, RobotOptions, ToolAxis, ToolSpin,
};
use crate::fab::FabricatedPieces;
use crate::stats::{self, Stats};

/// The files of an export folder (paths relative to it) and the run's statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExportBundle {
    pub files: Vec<StoredFile>,
    pub stats: Stats,
}

/// One file of an export as the bundle keeps it: compressed (an LZ4 block) as soon as it is
/// made. An export is mostly text (print points, programs) that shrinks several times, and the
/// bundle lives in the memory cache and the disk cache; the engine decompresses each file only
/// to write it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoredFile {
    pub path: PathBuf,
    /// The file's size, bytes.
    pub size: u64,
    #[serde(with = "serde_bytes")]
    lz4: Vec<u8>,
}

/// How many times an LZ4 block can expand, at most (a run of one byte: 255 per match byte).
const LZ4_MOST_EXPANSION: u64 = 256;

impl StoredFile {
    pub fn new(path: PathBuf, bytes: &[u8]) -> StoredFile {
        StoredFile { path, size: bytes.len() as u64, lz4: lz4_flex::block::compress(bytes) }
    }

    /// The file's content.
    pub fn bytes(&self) -> Result<Vec<u8>, NodeError> {
        let broken = |why: String| NodeError::new(format!("the stored `{}` is damaged: {why}", self.path.display()));
        // An LZ4 block expands at most about 255 times: a larger claim is damage, not a size to
        // allocate.
        let most = (self.lz4.len() as u64).saturating_mul(LZ4_MOST_EXPANSION).saturating_add(64);
        let size = usize::try_from(self.size)
            .ok()
            .filter(|_| self.size <= most)
            .ok_or_else(|| broken(format!("it claims {} bytes from {} stored", self.size, self.lz4.len())))?;
        let bytes = lz4_flex::block::decompress(&self.lz4, size).map_err(|e| broken(e.to_string()))?;
        if bytes.len() != size {
            return Err(broken(format!("{} bytes instead of {size}", bytes.len())));
        }
        Ok(bytes)
    }

    /// Its stored (compressed) size, bytes.
    pub fn stored_size(&self) -> usize {
        self.lz4.len()
    }
}

impl Data for ExportBundle {
    const TYPE: &'static str = "Export";
}

fn formats(text: &str) -> Result<Vec<Format>, NodeError> {
    if text.trim() == "all" {
        return Ok(Format::ALL.to_vec());
    }
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|name| {
            Format::from_name(name).ok_or_else(|| {
                let known: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
                NodeError::new(format!(
                    "unknown export format `{name}`; expected `all` or a list of {}",
                    known.join(", ")
                ))
            })
        })
        .collect()
}

fn branch(text: &str) -> Result<Option<Branch>, NodeError> {
    if text.trim() == "auto" {
        return Ok(None);
    }
    Branch::from_name(text).map(Some).ok_or_else(|| {
        let known: Vec<String> = Branch::all().iter().map(Branch::name).collect();
        NodeError::new(format!("unknown IK branch `{text}`; expected `auto` or one of {}", known.join(", ")))
    })
}

fn spin(text: &str) -> Result<ToolSpin, NodeError> {
    match text.trim() {
        "auto" => Ok(ToolSpin::Auto),
        "transported" => Ok(ToolSpin::Transported),
        other => other.parse::<f64>().ok().filter(|d| d.is_finite()).map(ToolSpin::Heading).ok_or_else(|| {
            NodeError::new(format!(
                "unknown tool spin `{other}`; expected `auto`, `transported` or a heading in degrees"
            ))
        }),
    }
}

fn run_export(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let pieces = ctx.input::<FabricatedPieces>(0)?;
    let p = &ctx.params;
    let robot = RobotOptions {
        robot: RobotModel::from_name(p.text("robot")).unwrap_or_default(),
        tool_axis: if p.text("tool_axis") == "AlongT" { ToolAxis::AlongT } else { ToolAxis::AgainstT },
        tool_length_mm: p.f64("tool_length_mm"),
        plate_origin_m: p.vec3("plate_origin_m"),
        plate_rotation: p.vec3("plate_rotation"),
        max_moves_per_part: p.i64("max_moves_per_part") as usize,
        preflight: PreflightOptions {
            max_joint_step_deg: p.f64("max_joint_step_deg"),
            min_wrist_deg: p.f64("min_wrist_deg"),
            branch: branch(p.text("branch"))?,
            ..PreflightOptions::default()
        },
        motion: MotionOptions {
            max_turn_deg: p.f64("max_turn_deg"),
            max_turn_rate_deg_s: p.f64("max_turn_rate_deg_s"),
            max_lean_deg: p.f64("max_lean_deg"),
            ..MotionOptions::default()
        },
        spin: spin(p.text("spin"))?,
        turn_on_plate: p.bool("turn_on_plate"),
        ..RobotOptions::default()
    };
    let layout = Layout::from_name(p.text("layout")).unwrap_or_default();
    let opts = ExportOptions { formats: formats(p.text("formats"))?, robot, strict: p.bool("strict"), layout };
    let export = export::export_with(&pieces, &opts, |file| StoredFile::new(file.path, &file.bytes))
        .map_err(|e| NodeError::new(e.to_string()))?;
    let mut stats = stats::stats(&pieces, p.text("model"));
    stats.check_failures = export.check_failures;
    stats.preflight = export.preflight.into_iter().collect();
    let mut files = export.files;
    let stats_json = serde_json::to_vec_pretty(&stats).map_err(|e| NodeError::new(e.to_string()))?;
    files.push(StoredFile::new(PathBuf::from("stats.json"), &stats_json));
    value(ExportBundle { files, stats })
}

fn artifacts<'v>(value: &'v Value, params: &Params) -> Result<Vec<Artifact<'v>>, NodeError> {
    let bundle = get::<ExportBundle>(value)?;
    let dir = PathBuf::from(params.text("dir"));
    Ok(bundle.files.iter().map(|file| Artifact::made(dir.join(&file.path), || file.bytes())).collect())
}

pub fn register(registry: &mut Registry) {
    let robot = RobotOptions::default();
    registry.register(
        FnKind::new(
            KindSpec::new::<ExportBundle>(
                "RobotExport",
                3,
                "Write per piece a UR robot program, compas_slicer print points, OBJ and glTF, an assembly sheet, and stats.json.",
            )
            .input("pieces", "Pieces", "the finished pieces (after Ribs)")
            .param(ParamSpec {
                name: "dir",
                ty: ParamType::Path(PathRole::Write),
                default: shellflow_engine::Default::Value(shellflow_engine::ParamValue::Path("out/export".into())),
                doc: "the export folder (relative to the graph)",
            })
            .param(ParamSpec::text("formats", "all", "`all` or a comma list of urscript, printpoints, obj, gltf, assembly"))
            .param(ParamSpec::choice(
                "layout",
                &["PerPiece", "CompasSlicer"],
                Layout::default().name(),
                "where print points go: `<piece>/<piece>_printpoints.json`, or `<piece>/output/out_printpoints.json` for compas_slicer's Grasshopper loader",
            ))
            .param(ParamSpec::text("model", "model", "the model name in stats.json"))
            .param(ParamSpec::choice("robot", &["UR10", "UR10e"], robot.robot.name(), "the robot model: its kinematics and joint ranges"))
            .param(ParamSpec::bool(
                "strict",
                true,
                "refuse to write anything when a piece fails a check or the robot preflight (false: write everything and list the failures)",
            ))
            .param(ParamSpec::choice("tool_axis", &["AgainstT", "AlongT"], "AgainstT", "tool z axis: −T (default) or +T"))
            .param(ParamSpec::float("tool_length_mm", ParamType::POSITIVE, robot.tool_length_mm, "TCP offset along the tool z axis"))
            .param(ParamSpec::vec3(
                "plate_origin_m",
                robot.plate_origin_m,
                "the build plate's origin in robot base coordinates, m; default overhead: 0.9 m below the base, 0.65 m off its axis",
            ))
            .param(ParamSpec::vec3(
                "plate_rotation",
                robot.plate_rotation,
                "the build plate's rotation in the base frame as a rotation vector, rad; default (π, 0, 0): the base hangs over it",
            ))
            .param(ParamSpec::text(
                "branch",
                "auto",
                "the IK branch kept through each piece, e.g. `shoulder+ elbow- wrist+`; `auto` chooses per piece",
            ))
            .param(ParamSpec::text(
                "spin",
                "auto",
                "the tool's spin about its axis: `transported` (parallel transport), a heading in degrees (x towards it: no winding over closed paths), or `auto`: transported, else the first heading every 45° whose preflight passes",
            ))
            .param(ParamSpec::bool(
                "turn_on_plate",
                robot.turn_on_plate,
                "where a piece's preflight fails as Orient placed it, turn it on the plate by 90°, 270° or 180° about the plate's normal (tilt and tool clearance unchanged) and keep the first turn that passes; the manifest gives each piece's `plate_turn_deg`",
            ))
            .param(ParamSpec::float(
                "max_joint_step_deg",
                ParamType::POSITIVE,
                robot.preflight.max_joint_step_deg,
                "largest joint turn between consecutive poses (larger is a branch flip: the program is refused)",
            ))
            .param(ParamSpec::float(
                "min_wrist_deg",
                ParamType::POSITIVE,
                robot.preflight.min_wrist_deg,
                "least angle of wrist 2 from the wrist singularity",
            ))
            .param(ParamSpec::float(
                "max_turn_deg",
                ParamType::Float { min: 1.0, max: 180.0 },
                robot.motion.max_turn_deg,
                "largest turn of the tool between consecutive extruding poses (larger refuses the piece)",
            ))
            .param(ParamSpec::float(
                "max_turn_rate_deg_s",
                ParamType::POSITIVE,
                robot.motion.max_turn_rate_deg_s,
                "largest turn rate of the tool while extruding, at the print speed (faster refuses the piece)",
            ))
            .param(ParamSpec::float(
                "max_lean_deg",
                ParamType::Float { min: 0.0, max: 80.0 },
                robot.motion.max_lean_deg,
                "most the tool's axis leans from the print direction T to keep its body off the printed material (0: never; a body that still touches refuses the piece)",
            ))
            .param(ParamSpec::int(
                "max_moves_per_part",
                ParamType::Int { min: 10, max: 1_000_000 },
                robot.max_moves_per_part as i64,
                "split a program into parts of at most this many moves",
            ))
            .check("formats names known formats", |p| {
                formats(p.text("formats")).map(drop).map_err(|e| super::refused("formats", e))
            })
            .check("branch names one of the eight IK branches", |p| {
                branch(p.text("branch")).map(drop).map_err(|e| super::refused("branch", e))
            })
            .check("spin is auto, transported or a heading", |p| {
                spin(p.text("spin")).map(drop).map_err(|e| super::refused("spin", e))
            }),
            run_export,
        )
        .with_artifacts(artifacts)
        .with_summary(crate::stats::summary),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stored_file_gives_back_its_bytes_and_keeps_repetitive_text_small() {
        let rows: String =
            (0..2000).map(|i| format!("\"{i}\": {{\"layer_height\": 2.0, \"pt\": [1.5, {i}.25, 3.0]}},\n")).collect();
        for bytes in [rows.as_bytes(), b"".as_slice(), b"v 0 0 0\n".as_slice()] {
            let file = StoredFile::new(PathBuf::from("U00/U00_printpoints.json"), bytes);
            assert_eq!(file.bytes().unwrap(), bytes);
            assert_eq!(file.size, bytes.len() as u64);
        }
        let file = StoredFile::new(PathBuf::from("U00/U00_printpoints.json"), rows.as_bytes());
        assert!(file.stored_size() * 4 < rows.len(), "{} of {} bytes", file.stored_size(), rows.len());
    }

    #[test]
    fn a_damaged_stored_file_is_an_error_naming_it() {
        let mut file = StoredFile::new(PathBuf::from("V02/V02.obj"), b"o wall\nv 0 0 0\nv 1 0 0\n");
        file.size += 7;
        let error = file.bytes().unwrap_err().message;
        assert!(error.contains("V02/V02.obj") && error.contains("damaged"), "{error}");
        let mut file = StoredFile::new(PathBuf::from("V02/V02.obj"), b"o wall\nv 0 0 0\nv 1 0 0\n");
        file.lz4.truncate(3);
        assert!(file.bytes().unwrap_err().message.contains("V02/V02.obj"));
        file.size = u64::MAX;
        assert!(file.bytes().is_err());
    }
}
