//! Kinds that partition a mesh into patches: `TopologicalCut` (and, on top of it, the size and
//! angle cuts). Every one outputs a [`Partition`] (type `Partition`) that passed the
//! feasibility check; `save` writes the `shellflow.partition/1` JSON contract.

use std::path::Path;
use std::sync::Arc;

use shellflow_engine::{Data, FnKind, KindSpec, NodeError, ParamSpec, ParamType, Registry, RunContext, Value};

use super::{get, value};
use crate::mesh::SdqMesh;
use crate::partition::{self, check_feasibility, Partition, TopoOptions};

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
    let p = partition::topological_cut(&mesh, &opts).map_err(|e| NodeError::new(e.to_string()))?;
    checked(p, d_q)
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
}
