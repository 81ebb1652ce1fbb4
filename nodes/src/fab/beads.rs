//! Bead centre lines near one another: a grid of segments answering "does any come within `r`
//! of this point", for the checks and rules that keep beads apart (the two sides' ribs, the
//! seams between pieces of one side). It knows nothing of pieces or frames.

use glam::DVec3;
use rustc_hash::FxHashMap;

/// Segments in cubic cells; each segment is listed in every cell its box meets.
#[derive(Clone, Debug, Default)]
pub(crate) struct SegmentGrid {
    cell: f64,
    segments: Vec<(DVec3, DVec3)>,
    cells: FxHashMap<[i64; 3], Vec<u32>>,
}

impl SegmentGrid {
    /// An empty grid for queries of radius up to `cell`.
    pub fn new(cell: f64) -> Self {
        SegmentGrid { cell, ..Default::default() }
    }

    fn key(&self, p: DVec3) -> [i64; 3] {
        (p / self.cell).floor().as_i64vec3().to_array()
    }

    pub fn insert(&mut self, a: DVec3, b: DVec3) {
        let k = self.segments.len() as u32;
        self.segments.push((a, b));
        let (lo, hi) = (self.key(a.min(b)), self.key(a.max(b)));
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    self.cells.entry([x, y, z]).or_default().push(k);
                }
            }
        }
    }

    /// Whether a segment comes closer than `r` (at most the cell size) to `p`.
    pub fn near(&self, p: DVec3, r: f64) -> bool {
        let c = self.key(p);
        let r2 = r * r;
        for x in -1..=1 {
            for y in -1..=1 {
                for z in -1..=1 {
                    let Some(list) = self.cells.get(&[c[0] + x, c[1] + y, c[2] + z]) else { continue };
                    if list.iter().any(|&k| {
                        let (a, b) = self.segments[k as usize];
                        distance_squared_to_segment(p, a, b) < r2
                    }) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// The length of the segment `a..b` whose samples (at most `step` apart, each standing for
    /// its share of the length) lie closer than `r` to a segment of the grid.
    pub fn length_near(&self, a: DVec3, b: DVec3, r: f64, step: f64) -> f64 {
        // First coarsely: no sample `coarse` apart within `r + coarse / 2` means no point of
        // the segment within `r` (each point is within `coarse / 2` of a sample).
        let coarse = (self.cell - r).max(step);
        let m = (a.distance(b) / coarse).ceil().max(1.0) as usize;
        if !(0..=m).any(|i| self.near(a.lerp(b, i as f64 / m as f64), r + 0.5 * coarse)) {
            return 0.0;
        }
        let n = (a.distance(b) / step).ceil().max(1.0) as usize;
        let each = a.distance(b) / n as f64;
        (0..n).filter(|&i| self.near(a.lerp(b, (i as f64 + 0.5) / n as f64), r)).count() as f64 * each
    }

    /// Whether any point of the polyline, sampled at most `step` apart (ends included), lies
    /// closer than `r` to a segment of the grid.
    pub fn polyline_near(&self, points: &[DVec3], r: f64, step: f64) -> bool {
        points.windows(2).any(|w| {
            let n = (w[0].distance(w[1]) / step).ceil().max(1.0) as usize;
            (0..=n).any(|i| self.near(w[0].lerp(w[1], i as f64 / n as f64), r))
        })
    }
}

pub(crate) fn distance_squared_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let s = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * s).distance_squared(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_is_near_a_segment_within_the_radius_and_not_beyond() {
        let mut grid = SegmentGrid::new(1.0);
        grid.insert(DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0));
        assert!(grid.near(DVec3::new(5.0, 0.4, 0.0), 0.5));
        assert!(!grid.near(DVec3::new(5.0, 0.6, 0.0), 0.5));
        assert!(!grid.near(DVec3::new(10.6, 0.0, 0.0), 0.5));
        // Half of a parallel segment 0.3 apart runs beside it.
        let beside = grid.length_near(DVec3::new(5.0, 0.3, 0.0), DVec3::new(15.0, 0.3, 0.0), 0.5, 0.1);
        assert!((beside - 5.0).abs() < 0.5, "{beside}");
    }
}
