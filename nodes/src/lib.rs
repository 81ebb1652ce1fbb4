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

/// The build of the node kinds: the crate's version and a digest of the sources their results
/// depend on (this crate's, the engine's and the workspace's lock file; see `build.rs`). It is
/// part of every node identity, so a cache shared by programs built from different sources (an
/// older `shellflow`, a Python wheel of another commit) never hands one of them the other's
/// results, while programs built from the same sources share them.
pub const BUILD_ID: &str = concat!("shellflow-nodes ", env!("CARGO_PKG_VERSION"), "+", env!("SHELLFLOW_SOURCE_DIGEST"));

/// Every node kind shellflow ships.
pub fn registry() -> Registry {
    let mut registry = Registry::new();
    registry.set_build_id(BUILD_ID);
    debug::register(&mut registry);
    kinds::register(&mut registry);
    registry
}
