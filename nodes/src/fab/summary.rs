//! Totals: per piece, the length, volume (Σ h·w·length) and time (Σ length/speed) of its moves
//! by segment type; per run, a table that can be set beside the paper's Table 1.
//!
//! A move's material and time use the values of the point it ends at (see
//! [`PrintPoint`](super::PrintPoint)). This module only adds up; it does not change pieces.

use super::model::{Piece, PieceSummary, SegmentTotals, SegmentType};
use super::PieceStage;
use crate::mesh::Family;

/// The totals of a piece's moves (module docs).
pub fn summarize(piece: &Piece) -> PieceSummary {
    let mut by = vec![SegmentTotals::default(); SegmentType::ALL.len()];
    let mut prev: Option<glam::DVec3> = None;
    let mut points = 0u64;
    for p in piece.points() {
        points += 1;
        if let Some(q) = prev {
            let len = q.distance(p.position);
            let t = &mut by[p.segment.index()];
            t.moves += 1;
            t.length_mm += len;
            if p.segment.extrudes() {
                t.volume_mm3 += p.h * p.w * len;
            }
            if p.speed > 0.0 {
                t.time_s += len / p.speed;
            }
        }
        prev = Some(p.position);
    }
    let wall_paths = piece.paths.iter().filter(|p| p.kind == super::PathKind::Wall).count() as u32;
    PieceSummary { wall_paths, support_paths: piece.paths.len() as u32 - wall_paths, points, by_segment: by }
}

/// One row per piece.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PieceRow {
    pub piece: u32,
    pub side: Family,
    pub patch: u32,
    pub faces: u32,
    pub strips: u32,
    pub wall_paths: u32,
    pub support_paths: u32,
    /// Extruded length, piece and support.
    pub print_length_m: f64,
    pub time_h: f64,
    pub piece_volume_cm3: f64,
    pub support_volume_cm3: f64,
    pub support_share_pct: f64,
    /// Bounding box of everything printed, in the piece's frame.
    pub extent_mm: [f64; 3],
    /// Largest angle of T from +z (after `Orient`).
    pub max_tilt_deg: Option<f64>,
}

/// The run's totals, the columns of the paper's Table 1 that fabrication decides.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FabSummary {
    pub pieces: [u32; 2],
    pub rows: Vec<PieceRow>,
    pub print_time_h: f64,
    pub support_share_pct: f64,
    pub largest_piece_extent_mm: f64,
}

/// The table of a stage's pieces.
pub fn fab_summary(stage: &impl PieceStage) -> FabSummary {
    let mut rows = Vec::new();
    let (mut time, mut vs, mut vt, mut largest) = (0.0, 0.0, 0.0, 0.0f64);
    let mut counts = [0u32; 2];
    for (i, p) in stage.pieces().iter().enumerate() {
        counts[p.side.index()] += 1;
        let s = &p.summary;
        let (lo, hi) = p.points().fold((glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY), |(lo, hi), q| {
            (lo.min(q.position), hi.max(q.position))
        });
        let ext = if lo.is_finite() { (hi - lo).to_array() } else { [0.0; 3] };
        largest = largest.max(ext.iter().cloned().fold(0.0, f64::max));
        time += s.time_h();
        vs += s.support().volume_mm3;
        vt += s.total().volume_mm3;
        rows.push(PieceRow {
            piece: i as u32,
            side: p.side,
            patch: p.patch,
            faces: (p.faces.len() - p.removed_faces.len()) as u32,
            strips: p.strips.len() as u32,
            wall_paths: s.wall_paths,
            support_paths: s.support_paths,
            print_length_m: s.print_length_mm() / 1000.0,
            time_h: s.time_h(),
            piece_volume_cm3: s.piece().volume_mm3 / 1000.0,
            support_volume_cm3: s.support().volume_mm3 / 1000.0,
            support_share_pct: 100.0 * s.support_share(),
            extent_mm: ext,
            max_tilt_deg: p.checks.orient.as_ref().map(|o| o.max_tilt_deg),
        });
    }
    FabSummary {
        pieces: counts,
        rows,
        print_time_h: time,
        support_share_pct: if vt > 0.0 { 100.0 * vs / vt } else { 0.0 },
        largest_piece_extent_mm: largest,
    }
}

impl FabSummary {
    /// A plain-text table, one line per piece and a total line.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "piece side patch  faces strips  paths  support  length_m   time_h  piece_cm3  support_cm3  support%   extent_mm              tilt°"
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{:5} {:>4} {:5} {:6} {:6} {:6} {:8} {:9.1} {:8.2} {:10.1} {:12.1} {:9.1}   {:>6.0}×{:>4.0}×{:>4.0}  {:>9}",
                r.piece,
                r.side.name(),
                r.patch,
                r.faces,
                r.strips,
                r.wall_paths,
                r.support_paths,
                r.print_length_m,
                r.time_h,
                r.piece_volume_cm3,
                r.support_volume_cm3,
                r.support_share_pct,
                r.extent_mm[0],
                r.extent_mm[1],
                r.extent_mm[2],
                r.max_tilt_deg.map(|t| format!("{t:.1}")).unwrap_or_default(),
            );
        }
        let _ = writeln!(
            s,
            "pieces U {} V {}; total print time {:.2} h; support share {:.1} %; largest piece extent {:.0} mm",
            self.pieces[0], self.pieces[1], self.print_time_h, self.support_share_pct, self.largest_piece_extent_mm
        );
        s
    }
}

/// A piece's layer heights (mm: smallest and largest wall bead, the share of wall bead length
/// outside the paths' bounds in percent) and its support share (support volume over the
/// piece's and the support's, percent).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PieceLayers {
    pub layer_height_mm: [f64; 2],
    pub layer_height_outside_pct: f64,
    pub support_share_pct: f64,
}

impl PieceLayers {
    pub fn of(piece: &super::Piece) -> PieceLayers {
        let (v_piece, v_support) = (piece.summary.piece().volume_mm3, piece.summary.support().volume_mm3);
        PieceLayers {
            layer_height_mm: piece.checks.layers.as_ref().map_or([0.0; 2], |l| [l.min_h, l.max_h]),
            layer_height_outside_pct: piece
                .checks
                .layers
                .as_ref()
                .map_or(0.0, |l| 100.0 * l.out_of_bounds_length_share()),
            support_share_pct: if v_piece + v_support > 0.0 { 100.0 * v_support / (v_piece + v_support) } else { 0.0 },
        }
    }
}
