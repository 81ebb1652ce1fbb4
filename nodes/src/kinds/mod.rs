//! The node kinds users write in graph files, as thin wrappers: each declares its ports and
//! parameters (the user-facing vocabulary of the design brief) and calls into the geometry
//! modules. No geometry is computed here.

mod export_kinds;
mod fab_kinds;
mod mesh_kinds;
mod partition_kinds;

use shellflow_engine::{Data, NodeError, ParamProblem, Registry, Value};

pub use export_kinds::ExportBundle;
pub use mesh_kinds::mesh_to_obj;

/// Registers every geometry kind.
pub fn register(registry: &mut Registry) {
    mesh_kinds::register(registry);
    partition_kinds::register(registry);
    fab_kinds::register(registry);
    export_kinds::register(registry);
}

/// A stage's refusal of `parameter` (as its error names it: `box_mm.x`, `semi_axes[0]` and
/// `robot.tool_length_mm` point at `box_mm`, `semi_axes` and `tool_length_mm`), for a kind's
/// parameter check.
pub(crate) fn refused(parameter: &str, message: impl std::fmt::Display) -> ParamProblem {
    let name = parameter.rsplit_once("robot.").map_or(parameter, |(_, rest)| rest);
    let name = name.split(['.', '[']).next().unwrap_or(name);
    ParamProblem { param: name.to_string(), message: message.to_string() }
}

/// Wraps a node's output, turning an encoding failure into a node error.
pub(crate) fn value<T: Data>(data: T) -> Result<Value, NodeError> {
    Value::new(data).map_err(NodeError::new)
}

/// The value as `T`; a mismatch is a bug in a kind, reported as an error rather than a panic.
pub(crate) fn get<T: Data>(value: &Value) -> Result<&T, NodeError> {
    value.get::<T>().ok_or_else(|| NodeError::new(format!("expected a {}, got a {}", T::TYPE, value.type_name())))
}
