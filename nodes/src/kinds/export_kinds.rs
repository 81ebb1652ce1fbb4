//! `RobotExport`: the end of the pipeline. Its output (type `Export`) is the set of files of the
//! export folder plus the run's `stats.json` row; the engine writes the files into `dir`
//! atomically, skipping those whose content did not change.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use shellflow_engine::{
    Artifact, Data, FnKind, KindSpec, NodeError, ParamSpec, ParamType, Params, PathRole, Registry, RunContext, Value,
};

use super::{get, value};
use crate::export::{self, ExportOptions, Format, RobotOptions, ToolAxis};
use crate::fab::FabricatedPieces;
use crate::stats::{self, Stats};

/// The files of an export folder (paths relative to it) and the run's statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExportBundle {
    pub files: Vec<(PathBuf, Vec<u8>)>,
    pub stats: Stats,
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

fn run_export(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let pieces = ctx.input::<FabricatedPieces>(0)?;
    let robot = RobotOptions {
        tool_axis: if ctx.params.text("tool_axis") == "AlongT" { ToolAxis::AlongT } else { ToolAxis::AgainstT },
        tool_length_mm: ctx.params.f64("tool_length_mm"),
        plate_origin_m: ctx.params.vec3("plate_origin_m"),
        max_moves_per_part: ctx.params.i64("max_moves_per_part") as usize,
        ..RobotOptions::default()
    };
    let opts =
        ExportOptions { formats: formats(ctx.params.text("formats"))?, robot, strict: ctx.params.bool("strict") };
    let files = export::export(&pieces, &opts).map_err(|e| NodeError::new(e.to_string()))?;
    let stats = stats::stats(&pieces, ctx.params.text("model"));
    let mut files: Vec<(PathBuf, Vec<u8>)> = files.into_iter().map(|f| (f.path, f.bytes)).collect();
    let stats_json = serde_json::to_vec_pretty(&stats).map_err(|e| NodeError::new(e.to_string()))?;
    files.push((PathBuf::from("stats.json"), stats_json));
    value(ExportBundle { files, stats })
}

fn artifacts(value: &Value, params: &Params) -> Result<Vec<Artifact>, NodeError> {
    let bundle = get::<ExportBundle>(value)?;
    let dir = PathBuf::from(params.text("dir"));
    Ok(bundle.files.iter().map(|(path, bytes)| Artifact { path: dir.join(path), bytes: bytes.clone() }).collect())
}

pub fn register(registry: &mut Registry) {
    let robot = RobotOptions::default();
    registry.register(
        FnKind::new(
            KindSpec::new::<ExportBundle>(
                "RobotExport",
                1,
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
            .param(ParamSpec::text("model", "model", "the model name in stats.json"))
            .param(ParamSpec::bool(
                "strict",
                true,
                "refuse to write anything when a piece fails a check (false: write everything and list the failures)",
            ))
            .param(ParamSpec::choice("tool_axis", &["AgainstT", "AlongT"], "AgainstT", "tool z axis: −T (default) or +T"))
            .param(ParamSpec::float("tool_length_mm", ParamType::POSITIVE, robot.tool_length_mm, "TCP offset along the tool z axis"))
            .param(ParamSpec::vec3("plate_origin_m", robot.plate_origin_m, "the build plate's origin in robot base coordinates, m"))
            .param(ParamSpec::int(
                "max_moves_per_part",
                ParamType::Int { min: 10, max: 1_000_000 },
                robot.max_moves_per_part as i64,
                "split a program into parts of at most this many moves",
            ))
            .check("formats names known formats", |p| {
                formats(p.text("formats")).map(drop).map_err(|e| super::refused("formats", e))
            }),
            run_export,
        )
        .with_artifacts(artifacts),
    );
}
