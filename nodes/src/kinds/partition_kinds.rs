//! Kinds that partition a mesh into patches: `TopologicalCut` (and, on top of it, the size and
//! angle cuts). Every one outputs a [`Partition`] (type `Partition`) that passed the
//! feasibility check; `save` writes the `shellflow.partition/1` JSON contract.

use std::path::Path;
use std::sync::Arc;

use shellflow_engine::{Data, FnKind, KindSpec, NodeError, ParamSpec, ParamType, Registry, RunContext, Value};

use super::{get, value};
use crate::geometric::{
    self, AngleOptions, SizeOptions, Strategy, DEFAULT_BOX_MM, DEFAULT_GAMMA_DEG, DEFAULT_MAX_TILT_DEG,
    DEFAULT_WALL_OFFSET_MM,
};
use crate::mesh::SdqMesh;
use crate::partition::{self, check_feasibility, CutRecord, Partition, TopoOptions};

impl Data for Partition {
    const TYPE: &'static str = "Partition";
}

fn save_partition(value: &Value, _path: &Path) -> Result<Vec<u8>, NodeError> {
    let mut bytes = Vec::new();
    partition::write_partition_json(get::<Partition>(value)?, &mut bytes)
        .map_err(|e| NodeError::new(format!("cannot write partition.json: {e}")))?;
    Ok(bytes)
}

/// Fails with the first problem when the partition is not printable.
pub(crate) fn checked(p: Partition, d_q: u32) -> Result<Value, NodeError> {
    let report = check_feasibility(&p, d_q);
    if let Some(problem) = report.first_problem() {
        let more = report.problems.len() + report.more_problems - 1;
        let tail = if more > 0 { format!(" (and {more} more problems)") } else { String::new() };
        return Err(NodeError::new(format!("the partition is not printable: {problem}{tail}")));
    }
    value(p)
}

fn topological_cut(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let mesh: Arc<SdqMesh> = ctx.input::<SdqMesh>(0)?;
    let d_q = ctx.params.i64("d_q") as u32;
    let opts = TopoOptions { d_q, cut_closed_strips: ctx.params.bool("cut_closed_strips") };
    let mut p = partition::topological_cut(&mesh, &opts).map_err(|e| NodeError::new(e.to_string()))?;
    p.record = CutRecord { d_q, ..CutRecord::default() };
    checked(p, d_q)
}

fn strategy(ctx: &RunContext<'_>) -> Strategy {
    match ctx.params.text("strategy") {
        "Greedy" => Strategy::Greedy,
        _ => Strategy::Paper,
    }
}

fn size_cut(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let input = ctx.input::<Partition>(0)?;
    let opts = SizeOptions {
        box_mm: ctx.params.vec3("box_mm"),
        strategy: strategy(ctx),
        refine_when_blocked: ctx.params.bool("refine_when_blocked"),
        ..SizeOptions::default()
    };
    // The library adds this stage to the partition's record (cuts, refinements, d_q, extents).
    let (p, _report) = geometric::size_cut(&input, &opts).map_err(|e| NodeError::new(e.to_string()))?;
    let d_q = p.record.d_q;
    checked(p, d_q)
}

fn angle_cut(ctx: &RunContext<'_>) -> Result<Value, NodeError> {
    let input = ctx.input::<Partition>(0)?;
    let opts = AngleOptions {
        gamma_deg: ctx.params.f64("gamma_deg"),
        strategy: strategy(ctx),
        box_mm: Some(ctx.params.vec3("box_mm")),
        max_tilt_deg: Some(ctx.params.f64("max_tilt_deg")),
        wall_offset_mm: ctx.params.f64("wall_offset_mm"),
        refine_when_blocked: ctx.params.bool("refine_when_blocked"),
        ..AngleOptions::default()
    };
    let (p, _report) = geometric::angle_cut(&input, &opts).map_err(|e| NodeError::new(e.to_string()))?;
    let d_q = p.record.d_q;
    checked(p, d_q)
}

fn strategy_param() -> ParamSpec {
    ParamSpec::choice(
        "strategy",
        &["Paper", "Greedy"],
        "Paper",
        "Paper: the paper's equidistant cuts; Greedy: cuts placed where the pieces stop fitting (fewer pieces)",
    )
}

fn refine_param() -> ParamSpec {
    ParamSpec::bool(
        "refine_when_blocked",
        true,
        "refine the mesh (1→4) when no cut line can meet a bound, instead of failing",
    )
}

pub fn register(registry: &mut Registry) {
    registry.register(
        FnKind::new(
            KindSpec::new::<Partition>(
                "TopologicalCut",
                1,
                "Cut each side along the separatrices (bounded overlap at D2) and add seams until every patch is a simple stack of strips.",
            )
            .input("mesh", "Mesh", "the SDQ mesh")
            .param(ParamSpec::int(
                "d_q",
                ParamType::Int { min: 1, max: 1000 },
                3,
                "edges from a D2 singularity to the transversal cut C_U / C_V that bounds the overlap",
            ))
            .param(ParamSpec::bool(
                "cut_closed_strips",
                false,
                "also open closed strips (rings) with a rung cut instead of printing them as closed paths",
            )),
            topological_cut,
        )
        .with_save(save_partition),
    );
    registry.register(
        FnKind::new(
            KindSpec::new::<Partition>(
                "SizeCut",
                1,
                "Cut patches until each fits the robot's reachable box along its principal axes.",
            )
            .input("partition", "Partition", "the partition to cut further")
            .param(ParamSpec::vec3_in(
                "box_mm",
                ParamType::POSITIVE_VEC3,
                DEFAULT_BOX_MM,
                "the reachable box (compared sorted with the sorted extents)",
            ))
            .param(strategy_param())
            .param(refine_param()),
            size_cut,
        )
        .with_save(save_partition),
    );
    registry.register(
        FnKind::new(
            KindSpec::new::<Partition>(
                "AngleCut",
                1,
                "Cut patches until the print direction turns by at most γ along every transversal strip, and until each can be oriented with every print direction within max_tilt_deg of vertical.",
            )
            .input("partition", "Partition", "the partition to cut further")
            .param(ParamSpec::float(
                "gamma_deg",
                ParamType::Float { min: 1.0, max: 360.0 },
                DEFAULT_GAMMA_DEG,
                "the largest print angle variation γ",
            ))
            .param(ParamSpec::float(
                "max_tilt_deg",
                ParamType::Float { min: 1.0, max: 89.0 },
                DEFAULT_MAX_TILT_DEG,
                "cut until every piece, oriented by its smallest cone of print directions, tilts no print direction more than this from vertical (counted as tilt cuts)",
            ))
            .param(ParamSpec::float(
                "wall_offset_mm",
                ParamType::NON_NEGATIVE,
                DEFAULT_WALL_OFFSET_MM,
                "the tilt is measured on walls this far from the surface on both sides (Offset's t/2 − n/2 or more)",
            ))
            .param(ParamSpec::vec3_in(
                "box_mm",
                ParamType::POSITIVE_VEC3,
                DEFAULT_BOX_MM,
                "pieces the angle cuts leave larger than this are size-cut again",
            ))
            .param(strategy_param())
            .param(refine_param()),
            angle_cut,
        )
        .with_save(save_partition),
    );
}
