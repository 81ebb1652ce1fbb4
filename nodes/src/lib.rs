//! shellflow's node kinds and the geometry behind them.
//!
//! The engine (`shellflow-engine`) knows nothing about geometry; this crate supplies everything
//! it runs: SDQ meshes (`mesh`), analytic surfaces (`generate`), and PNG rendering for looking
//! at stage outputs (`render`).

pub mod generate;
pub mod mesh;
pub mod render;
