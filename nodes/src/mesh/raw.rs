//! Transforms of a [`RawMesh`] before it is validated: scaling, fitting to a size, and welding
//! duplicate vertices.
//!
//! None of these check the mesh: out-of-range indices and non-finite coordinates are left alone
//! (skipped where they would get in the way) for `SdqMesh::build` to report.

use glam::DVec3;

use super::RawMesh;

/// The default weld tolerance, relative to the bounding-box diagonal.
pub const DEFAULT_WELD: f64 = 1e-7;

/// What [`RawMesh::weld`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Weld {
    /// The absolute tolerance used (0 when welding was disabled or impossible).
    pub tolerance: f64,
    /// How many vertices were merged into an earlier one.
    pub merged: usize,
    /// For every vertex of the input, the vertex it was merged into: the first vertex in file
    /// order within the tolerance (itself when it was not merged).
    pub representative: Vec<u32>,
    /// The first face that lost a corner because two of its vertices were merged:
    /// `(face, a, b)` with `a`, `b` the two merged file vertices.
    pub collapsed: Option<(u32, u32, u32)>,
}

impl RawMesh {
    /// The axis-aligned bounding box of the finite positions, or `None` when there are none.
    pub fn bbox(&self) -> Option<(DVec3, DVec3)> {
        bbox_of(&self.positions)
    }

    /// Multiplies every coordinate by `factor` (for example file units → millimetres).
    pub fn scale(&mut self, factor: f64) {
        for p in &mut self.positions {
            *p *= factor;
        }
    }

    /// Scales about the origin so that the largest bounding-box extent becomes `length`, and
    /// returns the factor applied. Does nothing (and returns 1) when the mesh has no extent.
    pub fn fit_mm(&mut self, length: f64) -> f64 {
        let Some((lo, hi)) = self.bbox() else {
            return 1.0;
        };
        let extent = (hi - lo).max_element();
        if extent.is_nan() || extent <= 0.0 || !length.is_finite() {
            return 1.0;
        }
        let factor = length / extent;
        self.scale(factor);
        factor
    }

    /// Welds vertices closer than `relative` × the bounding-box diagonal: each face index is
    /// replaced by the first vertex (in file order) within that distance, so indices stay file
    /// indices and merged duplicates simply become unused (`SdqMesh::build` drops unused
    /// vertices and records, per kept vertex, its file index). `relative <= 0` disables welding.
    ///
    /// Runs in O(n) expected time with a hash grid. Merging is greedy in file order: a vertex
    /// joins the first earlier *representative* within the tolerance.
    pub fn weld(&mut self, relative: f64) -> Weld {
        let n = self.positions.len();
        let identity = || (0..n as u32).collect::<Vec<u32>>();
        let none = |rep| Weld { tolerance: 0.0, merged: 0, representative: rep, collapsed: None };
        if relative.is_nan() || relative <= 0.0 || n == 0 || n > u32::MAX as usize {
            return none(identity());
        }
        let Some((lo, hi)) = self.bbox() else {
            return none(identity());
        };
        let tol = relative * (hi - lo).length();
        if tol.is_nan() || tol <= 0.0 || !tol.is_finite() {
            return none(identity());
        }
        let (representative, merged) = weld_positions(&self.positions, tol, lo, hi);
        if merged == 0 {
            return Weld { tolerance: tol, merged, representative, collapsed: None };
        }
        let mut collapsed = None;
        for (fi, face) in self.faces.iter_mut().enumerate() {
            let unchanged = face.iter().all(|&i| representative.get(i as usize).is_none_or(|&r| r == i));
            if unchanged {
                continue;
            }
            let before = face.clone();
            for i in face.iter_mut() {
                if let Some(&r) = representative.get(*i as usize) {
                    *i = r;
                }
            }
            if collapsed.is_none() {
                if let Some((a, b)) = first_repeat(face, &before) {
                    collapsed = Some((fi as u32, a, b));
                }
            }
        }
        Weld { tolerance: tol, merged, representative, collapsed }
    }
}

/// Two original corners of a face that now share a vertex but did not before.
fn first_repeat(after: &[u32], before: &[u32]) -> Option<(u32, u32)> {
    for i in 0..after.len() {
        for j in i + 1..after.len() {
            if after[i] == after[j] && before[i] != before[j] {
                return Some((before[i].min(before[j]), before[i].max(before[j])));
            }
        }
    }
    None
}

pub(crate) fn bbox_of(positions: &[DVec3]) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut any = false;
    for p in positions {
        if p.is_finite() {
            lo = lo.min(*p);
            hi = hi.max(*p);
            any = true;
        }
    }
    any.then_some((lo, hi))
}

/// Cells are at least this many tolerances wide, so most points need to look only at their
/// own cell.
const CELL_IN_TOLERANCES: f64 = 32.0;
/// Bits per axis of a cell coordinate (three of them are packed into one sort key).
const CELL_BITS: u32 = 21;

/// Greedy clustering in file order; returns (representative of each vertex, number merged).
///
/// Points are sorted by cell (a cache-friendly alternative to a hash grid); then, in file
/// order, each point looks for earlier representatives in its own cell and, when it is within
/// the tolerance of a cell face, in the neighbouring cells, and joins the lowest-numbered one
/// within the tolerance.
fn weld_positions(positions: &[DVec3], tol: f64, lo: DVec3, hi: DVec3) -> (Vec<u32>, usize) {
    let n = positions.len();
    let max_cell = (1u64 << CELL_BITS) - 1;
    let extent = (hi - lo).max_element();
    let cell = (tol * CELL_IN_TOLERANCES).max(extent / max_cell as f64 * (1.0 + 1e-9));
    let inv = 1.0 / cell;
    let reach = tol * inv;
    let coord = |p: DVec3| -> (DVec3, [u64; 3]) {
        let s = (p - lo) * inv;
        let c = s.floor().clamp(DVec3::ZERO, DVec3::splat(max_cell as f64));
        (s - c, [c.x as u64, c.y as u64, c.z as u64])
    };
    let key = |c: [u64; 3]| (c[0] << (2 * CELL_BITS)) | (c[1] << CELL_BITS) | c[2];
    let mut order: Vec<(u64, u32)> = positions
        .iter()
        .enumerate()
        .filter(|(_, p)| p.is_finite())
        .map(|(i, p)| (key(coord(*p).1), i as u32))
        .collect();
    order.sort_unstable();
    let mut slot = vec![u32::MAX; n];
    for (k, &(_, i)) in order.iter().enumerate() {
        slot[i as usize] = k as u32;
    }
    let tol2 = tol * tol;
    let mut rep: Vec<u32> = (0..n as u32).collect();
    let mut merged = 0;
    for i in 0..n {
        let k0 = slot[i] as usize;
        if k0 == u32::MAX as usize {
            continue;
        }
        let p = positions[i];
        let mut best = u32::MAX;
        let mut consider = |j: u32, rep: &[u32]| {
            if rep[j as usize] == j && j < best && positions[j as usize].distance_squared(p) <= tol2 {
                best = j;
            }
        };
        // own cell: entries before this one in the same cell have lower indices
        let key0 = order[k0].0;
        let mut k = k0;
        while k > 0 && order[k - 1].0 == key0 {
            k -= 1;
            consider(order[k].1, &rep);
        }
        let (frac, c) = coord(p);
        let axis = |f: f64, c: u64| -> (i64, i64) {
            (if f < reach && c > 0 { -1 } else { 0 }, if f > 1.0 - reach && c < max_cell { 1 } else { 0 })
        };
        let (x0, x1) = axis(frac.x, c[0]);
        let (y0, y1) = axis(frac.y, c[1]);
        let (z0, z1) = axis(frac.z, c[2]);
        for dx in x0..=x1 {
            for dy in y0..=y1 {
                for dz in z0..=z1 {
                    if dx == 0 && dy == 0 && dz == 0 {
                        continue;
                    }
                    let kk = key([(c[0] as i64 + dx) as u64, (c[1] as i64 + dy) as u64, (c[2] as i64 + dz) as u64]);
                    let mut k = order.partition_point(|e| e.0 < kk);
                    while k < order.len() && order[k].0 == kk && (order[k].1 as usize) < i {
                        consider(order[k].1, &rep);
                        k += 1;
                    }
                }
            }
        }
        if best != u32::MAX {
            rep[i] = best;
            merged += 1;
        }
    }
    (rep, merged)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weld_names_merged_vertices_by_their_first_occurrence() {
        let mut m = RawMesh {
            positions: vec![
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(1.0, 0.0, 0.0),
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::new(1.0, 0.0, 1e-12),
                DVec3::new(0.0, 1.0, 0.0),
            ],
            faces: vec![vec![0, 3, 2, 4]],
        };
        let w = m.weld(DEFAULT_WELD);
        assert_eq!(w.merged, 1);
        assert_eq!(w.representative, vec![0, 1, 2, 1, 4]);
        assert_eq!(m.faces[0], vec![0, 1, 2, 4]);
        assert_eq!(w.collapsed, None);
    }

    #[test]
    fn weld_zero_disables_welding() {
        let mut m = RawMesh { positions: vec![DVec3::ZERO, DVec3::ZERO, DVec3::X], faces: vec![vec![0, 1, 2]] };
        let w = m.weld(0.0);
        assert_eq!(w.merged, 0);
        assert_eq!(m.faces[0], vec![0, 1, 2]);
    }

    #[test]
    fn weld_finds_neighbours_across_cell_borders() {
        // points straddling a cell border at many offsets
        let tol_rel = 1e-3;
        let mut positions = vec![DVec3::ZERO, DVec3::splat(1.0)];
        let diag = 3f64.sqrt();
        let tol = tol_rel * diag;
        let mut expected = vec![0, 1];
        for k in 0..200 {
            let x = k as f64 * 0.004_9;
            positions.push(DVec3::new(x, 0.5, 0.5));
            positions.push(DVec3::new(x + 0.9 * tol, 0.5, 0.5));
            let first = positions.len() as u32 - 2;
            expected.push(first);
            expected.push(first);
        }
        let mut m = RawMesh { positions, faces: vec![] };
        let w = m.weld(tol_rel);
        assert_eq!(w.representative, expected);
    }

    #[test]
    fn fit_scales_the_largest_extent() {
        let mut m = RawMesh { positions: vec![DVec3::ZERO, DVec3::new(2.0, 1.0, 0.5)], faces: vec![] };
        let f = m.fit_mm(300.0);
        assert_eq!(f, 150.0);
        assert_eq!(m.positions[1], DVec3::new(300.0, 150.0, 75.0));
    }
}
