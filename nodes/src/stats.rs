//! The run statistics of the paper's Table 1 (`stats.json`, contract `shellflow.stats/1`), and
//! the tables `shellflow run` and `shellflow compare` print.
//!
//! Everything here is read off the last stage's output ([`FabricatedPieces`]): the mesh it was
//! made from, the partition record the cut stages left in its parameters, and the pieces'
//! totals; the export adds each piece's robot preflight ([`Stats::preflight`]). Nothing is
//! recomputed; nothing is written (the export stage and the command line do that).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};
use shellflow_engine::Value;

use crate::export::Preflight;
use crate::fab::checks::{named_failures, CheckFailure};
use crate::fab::summary::{fab_summary, PieceLayers};
use crate::fab::FabricatedPieces;

pub const STATS_FORMAT: &str = "shellflow.stats/1";

/// Pieces per side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PerSide<T> {
    #[serde(rename = "U")]
    pub u: T,
    #[serde(rename = "V")]
    pub v: T,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeometricCuts {
    pub size: u32,
    pub angle: u32,
}

/// One row of Table 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    pub format: String,
    pub model: String,
    /// Bounding box of the input mesh, mm.
    pub dimensions_mm: [f64; 3],
    /// Singular vertices by valence ("2", "6", "8" always present).
    pub singularities: BTreeMap<String, u32>,
    pub geometric_cuts: GeometricCuts,
    /// Cuts made so every piece fits the tilt bound once oriented (not among the paper's
    /// geometric cuts), both sides.
    #[serde(default)]
    pub tilt_cuts: u32,
    pub pieces: PerSide<u32>,
    pub print_time_h: f64,
    pub support_share_pct: f64,
    /// A_max per side after the angle cut (`null` when no angle cut ran).
    pub max_angle_variation_deg: Option<PerSide<f64>>,
    pub largest_piece_extent_mm: f64,
    /// Global refinements the cut stages made to meet a bound.
    pub refinements: u32,
    /// Checks the pieces failed, robot preflights included (empty unless the export was told
    /// `strict: false`).
    #[serde(default)]
    pub check_failures: Vec<CheckFailure>,
    /// Per piece (by name), the robot program's inverse-kinematics preflight, as in
    /// `manifest.json` (empty until the export has run).
    #[serde(default)]
    pub preflight: BTreeMap<String, Preflight>,
    /// Per piece (by name): its wall beads' layer heights and its support share.
    #[serde(default)]
    pub piece_layers: BTreeMap<String, PieceLayers>,
}

/// The statistics of a finished chain.
pub fn stats(pieces: &FabricatedPieces, model: &str) -> Stats {
    let mesh = &pieces.mesh;
    let (lo, hi) = mesh.bbox();
    let mut singularities: BTreeMap<String, u32> = ["2", "6", "8"].iter().map(|k| (k.to_string(), 0)).collect();
    for s in &mesh.singularities {
        *singularities.entry(s.valence.to_string()).or_default() += 1;
    }
    let record = &pieces.params.partition;
    let summary = fab_summary(pieces);
    Stats {
        format: STATS_FORMAT.to_string(),
        model: model.to_string(),
        dimensions_mm: (hi - lo).to_array(),
        singularities,
        geometric_cuts: GeometricCuts { size: record.size_cuts.iter().sum(), angle: record.angle_cuts.iter().sum() },
        tilt_cuts: record.tilt_cuts.iter().sum(),
        pieces: PerSide { u: summary.pieces[0], v: summary.pieces[1] },
        print_time_h: summary.print_time_h,
        support_share_pct: summary.support_share_pct,
        max_angle_variation_deg: record.max_angle_variation_deg.map(|[u, v]| PerSide { u, v }),
        largest_piece_extent_mm: summary.largest_piece_extent_mm,
        refinements: record.refinements,
        check_failures: named_failures(pieces),
        preflight: BTreeMap::new(),
        piece_layers: pieces.pieces.iter().map(|p| (p.name(), PieceLayers::of(p))).collect(),
    }
}

/// The statistics of a node output, when it is a finished chain.
pub fn of_value(value: &Value, model: &str) -> Option<Stats> {
    if let Some(bundle) = value.get::<crate::kinds::ExportBundle>() {
        return Some(Stats { model: model.to_string(), ..bundle.stats.clone() });
    }
    value.get::<FabricatedPieces>().map(|p| stats(p, model))
}

/// The summary the `Ribs` and `RobotExport` kinds keep beside their output in the cache (see
/// `NodeKind::summary`): the output's statistics without a model name, so `run` and `compare`
/// print the table of a cached chain without loading the chain.
pub fn summary(value: &Value) -> Option<serde_json::Value> {
    of_value(value, "").and_then(|stats| serde_json::to_value(stats).ok())
}

/// The statistics a [`summary`] holds, for `model`.
pub fn from_summary(summary: &serde_json::Value, model: &str) -> Option<Stats> {
    let stats: Stats = serde_json::from_value(summary.clone()).ok()?;
    Some(Stats { model: model.to_string(), ..stats })
}

/// The columns of the paper's Table 1 as `shellflow` prints them (the first is the variant).
pub const COLUMNS: [&str; 12] = [
    "variant",
    "dimensions (cm)",
    "#sings",
    "#geometric cuts (size+angle)",
    "# pieces U",
    "# pieces V",
    "print time (h)",
    "% support",
    "A_max U/V (°)",
    "largest piece (mm)",
    "refinements",
    "tilt cuts",
];

/// One row of the table: `label`, then `s` formatted as in [`COLUMNS`].
pub fn cells(label: &str, s: &Stats) -> [String; 12] {
    let [x, y, z] = s.dimensions_mm;
    let sings: u32 = s.singularities.values().sum();
    [
        label.to_string(),
        format!("{:.0} x {:.0} x {:.0}", x / 10.0, y / 10.0, z / 10.0),
        sings.to_string(),
        format!(
            "{} ({}+{})",
            s.geometric_cuts.size + s.geometric_cuts.angle,
            s.geometric_cuts.size,
            s.geometric_cuts.angle
        ),
        s.pieces.u.to_string(),
        s.pieces.v.to_string(),
        format!("{:.2}", s.print_time_h),
        format!("{:.0}%", s.support_share_pct),
        s.max_angle_variation_deg.map(|a| format!("{:.0}/{:.0}", a.u, a.v)).unwrap_or_else(|| "-".into()),
        format!("{:.0}", s.largest_piece_extent_mm),
        s.refinements.to_string(),
        s.tilt_cuts.to_string(),
    ]
}

/// A markdown table with a row per (label, stats).
pub fn markdown_table(rows: &[(String, Stats)]) -> String {
    let mut out = format!("| {} |\n|{}\n", COLUMNS.join(" | "), "---|".repeat(COLUMNS.len()));
    for (label, s) in rows {
        let _ = writeln!(out, "| {} |", cells(label, s).join(" | "));
    }
    out
}

/// The failed checks of every row that has any, one line each, or an empty string.
pub fn failures_text(rows: &[(String, Stats)]) -> String {
    let mut out = String::new();
    for (label, s) in rows {
        if s.check_failures.is_empty() {
            continue;
        }
        let _ = writeln!(out, "\n{label}: pieces that fail their checks (exported because of `strict: false`):");
        for f in &s.check_failures {
            let _ = writeln!(out, "  {}: {}", f.piece, f.problem);
        }
    }
    out
}

/// The same as CSV (RFC 4180 quoting where needed).
pub fn csv_table(rows: &[(String, Stats)]) -> String {
    let quote =
        |c: &str| if c.contains([',', '"', '\n']) { format!("\"{}\"", c.replace('"', "\"\"")) } else { c.to_string() };
    let mut out = COLUMNS.iter().map(|c| quote(c)).collect::<Vec<_>>().join(",") + "\n";
    for (label, s) in rows {
        out += &(cells(label, s).iter().map(|c| quote(c)).collect::<Vec<_>>().join(",") + "\n");
    }
    out
}
