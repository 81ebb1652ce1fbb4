//! shellflow's node kinds and the geometry behind them.
//!
//! The engine (`shellflow-engine`) knows nothing about geometry; this crate supplies everything
//! it runs: SDQ meshes (`mesh`), analytic surfaces (`generate`), PNG rendering for looking at
//! stage outputs (`render`), and small kinds for exercising the engine (`debug`).
//! [`registry`] lists every kind a graph may use.

pub mod cap;
pub mod debug;
pub mod export;
pub mod fab;
pub mod generate;
pub mod geometric;
pub mod kinds;
pub mod mesh;
pub mod partition;
pub mod render;
pub mod stats;
pub mod tool;
pub mod viewdata;

use shellflow_engine::Registry;

/// Every node kind shellflow ships.
pub fn registry() -> Registry {
    let mut registry = Registry::new();
    debug::register(&mut registry);
    kinds::register(&mut registry);
    registry
}
