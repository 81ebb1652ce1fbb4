//! The node kinds users write in graph files, as thin wrappers: each declares its ports and
//! parameters (the user-facing vocabulary of the design brief) and calls into the geometry
//! modules. No geometry is computed here.

mod export_kinds;
mod fab_kinds;
mod mesh_kinds;
mod partition_kinds;

use shellflow_engine::{Data, NodeError, Registry, Value};

pub use export_kinds::ExportBundle;
pub use mesh_kinds::mesh_to_obj;

/// Registers every geometry kind.
pub fn register(registry: &mut Registry) {
    mesh_kinds::register(registry);
    partition_kinds::register(registry);
    fab_kinds::register(registry);
    export_kinds::register(registry);
}

/// Wraps a node's output, turning an encoding failure into a node error.
pub(crate) fn value<T: Data>(data: T) -> Result<Value, NodeError> {
    Value::new(data).map_err(NodeError::new)
}

/// The value as `T`; a mismatch is a bug in a kind, reported as an error rather than a panic.
pub(crate) fn get<T: Data>(value: &Value) -> Result<&T, NodeError> {
    value.get::<T>().ok_or_else(|| NodeError::new(format!("expected a {}, got a {}", T::TYPE, value.type_name())))
}
