//! Running graph files the way shellflow's programs do, for the command line (`src/main.rs`)
//! and the Python package (`python/`) alike, so both behave the same and share one cache:
//!
//! - [`cache`]: the engine over the cache folder beside the graph (`.shellflow-cache/`), with
//!   the bounds and what opening the folder has to say;
//! - [`rows`]: which nodes a run summarizes, and their Table 1 rows;
//! - [`compare`]: variants of graphs (a grid of `--set` values, branches) run on one engine;
//! - [`overrides`]: parameter values given as data, written as the RON text `--set` takes;
//! - [`plain`]: a node's output as plain data (arrays, numbers, text, lists and maps) for
//!   programs that are not Rust.
//!
//! It prints nothing and parses no command line; the programs do that.

pub mod cache;
pub mod compare;
pub mod overrides;
pub mod plain;
pub mod rows;

pub use cache::{open_engine, CacheNote, CacheSettings};
pub use compare::{compare, variant_grid, CompareError, Variant};
pub use overrides::SetValue;
pub use plain::{Plain, PlainError};
pub use rows::{final_nodes, model_name, stats_rows, stats_rows_from_report};
