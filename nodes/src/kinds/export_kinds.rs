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
    #[serde(with = "file_bytes")]
    pub files: Vec<(PathBuf, Vec<u8>)>,
    pub stats: Stats,
}

/// The files' contents encoded as byte strings (one copy, not one call per byte): the same
/// encoding as a sequence of bytes in the cache's format, made a thousand times faster.
mod file_bytes {
    use std::path::PathBuf;

    use serde::{Deserialize, Deserializer, Serializer};
    use serde_bytes::{ByteBuf, Bytes};

    pub fn serialize<S: Serializer>(files: &[(PathBuf, Vec<u8>)], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(files.iter().map(|(path, bytes)| (path, Bytes::new(bytes))))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(PathBuf, Vec<u8>)>, D::Error> {
        let files = Vec::<(PathBuf, ByteBuf)>::deserialize(d)?;
        Ok(files.into_iter().map(|(path, bytes)| (path, bytes.into_vec())).collect())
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
        ..RobotOptions::default()
    };
    let layout = Layout::from_name(p.text("layout")).unwrap_or_default();
    let opts = ExportOptions { formats: formats(p.text("formats"))?, robot, strict: p.bool("strict"), layout };
    let export = export::export(&pieces, &opts).map_err(|e| NodeError::new(e.to_string()))?;
    let mut stats = stats::stats(&pieces, p.text("model"));
    stats.check_failures = export.check_failures;
    stats.preflight = export.preflight.into_iter().collect();
    let mut files: Vec<(PathBuf, Vec<u8>)> = export.files.into_iter().map(|f| (f.path, f.bytes)).collect();
    let stats_json = serde_json::to_vec_pretty(&stats).map_err(|e| NodeError::new(e.to_string()))?;
    files.push((PathBuf::from("stats.json"), stats_json));
    value(ExportBundle { files, stats })
}

fn artifacts<'v>(value: &'v Value, params: &Params) -> Result<Vec<Artifact<'v>>, NodeError> {
    let bundle = get::<ExportBundle>(value)?;
    let dir = PathBuf::from(params.text("dir"));
    Ok(bundle
        .files
        .iter()
        .map(|(path, bytes)| Artifact { path: dir.join(path), bytes: bytes.as_slice().into() })
        .collect())
}

pub fn register(registry: &mut Registry) {
    let robot = RobotOptions::default();
    registry.register(
        FnKind::new(
            KindSpec::new::<ExportBundle>(
                "RobotExport",
                2,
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
    use shellflow_engine::DataType;

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct AsBytes(#[serde(with = "file_bytes")] Vec<(PathBuf, Vec<u8>)>);
    impl Data for AsBytes {
        const TYPE: &'static str = "AsBytes";
    }
    #[derive(Serialize, Deserialize)]
    struct AsSequence(Vec<(PathBuf, Vec<u8>)>);
    impl Data for AsSequence {
        const TYPE: &'static str = "AsSequence";
    }

    #[test]
    fn files_encode_as_byte_strings_exactly_as_they_did_as_sequences_of_bytes() {
        let files = vec![(PathBuf::from("U00/U00.obj"), b"v 0 0 0\n".to_vec()), (PathBuf::from("e"), Vec::new())];
        let fast = Value::new(AsBytes(files.clone())).unwrap();
        let plain = Value::new(AsSequence(files.clone())).unwrap();
        assert_eq!(fast.encode().unwrap(), plain.encode().unwrap(), "the cache's identities do not change");
        let back = DataType::of::<AsBytes>().decode(&plain.encode().unwrap()).unwrap();
        assert_eq!(back.get::<AsBytes>(), Some(&AsBytes(files)));
    }
}
