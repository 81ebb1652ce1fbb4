//! shellflow's data-flow engine: typed node graphs from RON files, evaluated incrementally.
//!
//! The engine knows nothing about geometry. It takes node kinds from a [`Registry`] and a graph
//! file, and does the rest:
//!
//! 1. **Load** ([`load`]): parse the RON document ([`graph_file`]) and check every node against
//!    its kind's [`KindSpec`]: kinds, parameters, inputs and their types, cycles. All problems
//!    come back at once as [`Diagnostics`] with file:line:column and the node.
//! 2. **Identify** ([`identity`]): a node's definition identity hashes its kind, version,
//!    parameters, the content of the files it reads and its inputs' identities; its execution
//!    key uses its inputs' output hashes instead, which gives early cut-off.
//! 3. **Run** ([`run`]): nodes whose identity has no cached result run on a pool of worker
//!    threads as soon as their inputs are ready; failures and panics are per-node data.
//! 4. **Cache** ([`cache`]): results in memory and in a bounded, self-verifying folder on disk.
//! 5. **Write** outputs (`save: "path"` and a kind's artifacts) atomically, only when changed.
//! 6. **Watch** ([`watch`]): rerun on every save of the graph or of a file it reads.
//!
//! What it does not do: command-line parsing and printing (the `shellflow` binary), and any
//! node kind (the `shellflow-nodes` crate).

pub mod artifacts;
pub mod atomic;
pub mod cache;
pub mod diagnostic;
pub mod graph;
pub mod graph_file;
pub mod identity;
pub mod kind;
pub mod load;
mod panic_capture;
pub mod registry;
pub mod report;
pub mod run;
pub mod text;
pub mod value;
pub mod watch;
pub mod write_rules;

pub use cache::{Cache, DiskCache};
pub use diagnostic::{Code, Diagnostic, Diagnostics};
pub use graph::{Graph, Node};
pub use kind::{
    Artifact, Content, Default, FnKind, KindSpec, NodeError, NodeKind, ParamCheck, ParamProblem, ParamSpec, ParamType,
    ParamValue, Params, PathRole, PortSpec, RunContext,
};
pub use load::{load_file, load_file_with, load_str, load_str_with, LoadOptions, Override};
pub use registry::Registry;
pub use report::{NodeReport, RunReport, Status};
pub use run::{Engine, RunOptions};
pub use text::{escape_controls, escape_controls_json};
pub use value::{Data, DataType, Hash, Value};
pub use watch::{Watch, WatchEvent, WatchOptions};
