//! The tool body against the printed material: where it would touch the print, and how the
//! tool leans away from it.
//!
//! **Printed material** is every bead laid before a pose: each extruding move (point `i − 1` to
//! `i`) contributes its centre line (the move's positions lowered by half its layer height along
//! its T) sampled at most [`BEAD_SAMPLE_MM`] apart, each sample owned by point `i`. [`Printed`]
//! keeps them in a dense grid of cubic cells over the piece, with the first owner of each cell,
//! so a query skips cells printed later at once.
//!
//! **Touch.** With the tip at a pose and the body along the unit axis `a` (from the tip away from
//! the layers), a bead touches the tool when it was laid before the point the move ends at, lies
//! more than a layer height (the piece's largest) up the axis from the tip, and is within the
//! tool's radius there ([`ToolModel::radius_at`]) plus its clearance. The nozzle tip lays the
//! layer and rests on the beads under and beside it; everything higher is the body's.
//!
//! **Leaning** ([`Leaning`]). Where the body along T touches the print at a point, the tool
//! leans away from the material: its axis turns from T by β towards the side opposite the
//! touching beads (or up to 90° either side of it), β in steps of [`LEAN_STEP_DEG`] up to
//! [`LeanOptions::max_deg`], the least β that clears the print and keeps the tool above
//! the plate. The lean ramps in and out along the sequence at
//! [`LeanOptions::ramp_deg_per_mm`] (a move along T, as a lifted travel rises and comes
//! down, carries the lean whole), so the orientation changes smoothly; poses between two points
//! that still touch get the lean of a search at the pose itself, for a few rounds. The bead is
//! still laid at the tip: positions, h and flow do not change, only the tool's axis.
//!
//! This module decides nothing about failures: [`super::motion::check_motion`] checks the final
//! program's sampled poses with [`Printed::touch`].

use glam::{DMat3, DQuat, DVec3};

use crate::fab::PrintPoint;
use crate::tool::ToolModel;

/// Greatest distance between the samples of a bead's centre line, mm.
pub const BEAD_SAMPLE_MM: f64 = 1.0;

/// The steps a lean is searched in, degrees.
pub const LEAN_STEP_DEG: f64 = 5.0;

/// The directions tried, degrees from the side opposite the touching beads.
const LEAN_DIRECTIONS_DEG: [f64; 7] = [0.0, 30.0, -30.0, 60.0, -60.0, 90.0, -90.0];

/// Rounds of searching at sampled poses between points that still touch after the ramp.
const LEAN_ROUNDS: usize = 5;

/// The cell edge of the material grid, mm, and the most cells it may have (the edge grows for a
/// very large piece).
const CELL_MM: f64 = 8.0;

/// Least upward component of the tool axis for which a query bounds each horizontal slab of
/// cells by where the axis crosses it (a flatter axis scans the whole box).
const SLAB_AXIS_Z: f64 = 0.2;
const MAX_CELLS: f64 = 8e6;

/// How far the tool may lean and how its moves are looked at (the motion bounds' share of it:
/// `motion::MotionOptions::lean`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeanOptions {
    /// The most the axis leans from T, degrees, and how fast a lean ramps, degrees per mm.
    pub max_deg: f64,
    pub ramp_deg_per_mm: f64,
    /// Greatest distance (mm) and turn (degrees) between the poses looked at along a move.
    pub sample_mm: f64,
    pub sample_deg: f64,
}

/// A bead that touches the tool: the point that laid it and how far up the tool axis it is, mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    pub owner: usize,
    pub up_mm: f64,
}

/// The beads of a piece's sequence, for touch queries (module docs).
#[derive(Clone, Debug, Default)]
pub struct Printed {
    origin: DVec3,
    cell: f64,
    dims: [usize; 3],
    /// `centres[starts[c]..starts[c + 1]]` lie in cell `c`, in print order.
    starts: Vec<u32>,
    centres: Vec<DVec3>,
    owners: Vec<u32>,
    /// The first owner of each cell (`u32::MAX` where empty).
    first_owner: Vec<u32>,
    /// The piece's largest layer height: beads less than this up the tool are the layer the tip
    /// lays.
    layer_mm: f64,
    /// `top_before[i]`: the highest bead centre (z) laid by a point before `i`, so a query skips
    /// the cells above what is printed.
    top_before: Vec<f64>,
}

impl Printed {
    /// The beads of `points` (a piece's sequence in print order).
    pub fn of(points: &[PrintPoint]) -> Printed {
        let mut samples: Vec<(DVec3, u32)> = Vec::new();
        let mut layer_mm = 0.0f64;
        for (i, pair) in points.windows(2).enumerate() {
            let p = &pair[1];
            if !p.segment.extrudes() {
                continue;
            }
            layer_mm = layer_mm.max(p.h);
            let down = p.t * (0.5 * p.h);
            let (a, b) = (pair[0].position - down, p.position - down);
            let n = ((b - a).length() / BEAD_SAMPLE_MM).ceil().max(1.0) as usize;
            samples.extend((0..=n).map(|k| (a.lerp(b, k as f64 / n as f64), (i + 1) as u32)));
        }
        if samples.is_empty() {
            return Printed { layer_mm, ..Default::default() };
        }
        let (lo, hi) =
            samples.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &(q, _)| (lo.min(q), hi.max(q)));
        let extent = hi - lo;
        let mut cell = CELL_MM;
        while ((extent / cell).floor() + 1.0).element_product() > MAX_CELLS {
            cell *= 2.0;
        }
        let dims = ((extent / cell).floor() + 1.0).as_uvec3().to_array().map(|d| d as usize);
        let mut grid = Printed {
            origin: lo,
            cell,
            dims,
            starts: vec![0; dims[0] * dims[1] * dims[2] + 1],
            centres: Vec::with_capacity(samples.len()),
            owners: Vec::with_capacity(samples.len()),
            first_owner: vec![u32::MAX; dims[0] * dims[1] * dims[2]],
            layer_mm,
            top_before: Vec::new(),
        };
        let mut top_before = vec![f64::NEG_INFINITY; points.len() + 1];
        for &(q, owner) in &samples {
            let o = owner as usize + 1;
            top_before[o] = top_before[o].max(q.z);
        }
        for i in 1..top_before.len() {
            top_before[i] = top_before[i].max(top_before[i - 1]);
        }
        grid.top_before = top_before;
        let cells: Vec<usize> = samples.iter().map(|&(q, _)| grid.cell_of(q)).collect();
        for &c in &cells {
            grid.starts[c + 1] += 1;
        }
        for c in 1..grid.starts.len() {
            grid.starts[c] += grid.starts[c - 1];
        }
        let mut next: Vec<u32> = grid.starts[..grid.starts.len() - 1].to_vec();
        grid.centres.resize(samples.len(), DVec3::ZERO);
        grid.owners.resize(samples.len(), 0);
        for (&(q, owner), &c) in samples.iter().zip(&cells) {
            let k = next[c] as usize;
            next[c] += 1;
            grid.centres[k] = q;
            grid.owners[k] = owner;
            grid.first_owner[c] = grid.first_owner[c].min(owner);
        }
        grid
    }

    fn cell_of(&self, q: DVec3) -> usize {
        let i = ((q - self.origin) / self.cell).floor();
        let clamp = |v: f64, d: usize| (v.max(0.0) as usize).min(d - 1);
        let [dx, dy, dz] = self.dims;
        (clamp(i.z, dz) * dy + clamp(i.y, dy)) * dx + clamp(i.x, dx)
    }

    /// Calls `f(centre, owner, up)` for every bead laid before point `before` inside the tool
    /// (module docs) with its tip at `tip` and its body along the unit `axis`, until `f` says stop.
    fn visit(
        &self,
        tool: &ToolModel,
        tip: DVec3,
        axis: DVec3,
        before: usize,
        mut f: impl FnMut(DVec3, u32, f64) -> bool,
    ) {
        if self.centres.is_empty() {
            return;
        }
        let top = self.top_before[before.min(self.top_before.len() - 1)];
        let before = before.min(u32::MAX as usize) as u32;
        let tan = tool.nozzle_half_angle_deg.to_radians().tan();
        let radius_at = |s: f64| -> f64 {
            if s < 0.0 || s > tool.tcp_mm {
                0.0
            } else if s < tool.nozzle_length_mm {
                tool.tip_radius_mm + s * tan
            } else {
                tool.body_radius_mm
            }
        };
        // The widest the tool gets: the body, or the cone's top if that is wider.
        let reach = tool.body_radius_mm.max(tool.tip_radius_mm + tool.nozzle_length_mm * tan) + tool.clearance_mm;
        let (a, b) = (tip + axis * self.layer_mm, tip + axis * tool.tcp_mm);
        // The cylinder's box: along each axis the ends' range grown by R·√(1 − a_k²); no higher
        // than the highest bead laid before.
        let grow = (DVec3::ONE - axis * axis).max(DVec3::ZERO).powf(0.5) * reach;
        let lo = ((a.min(b) - grow - self.origin) / self.cell).floor();
        let mut hi = ((a.max(b) + grow - self.origin) / self.cell).floor();
        hi.z = hi.z.min(((top - self.origin.z) / self.cell).floor());
        let [dx, dy, dz] = self.dims;
        let range = |l: f64, h: f64, d: usize| -> Option<(usize, usize)> {
            if h < 0.0 || l > (d - 1) as f64 || l > h {
                None
            } else {
                Some((l.max(0.0) as usize, (h as usize).min(d - 1)))
            }
        };
        let (Some((x0, x1)), Some((y0, y1)), Some((z0, z1))) =
            (range(lo.x, hi.x, dx), range(lo.y, hi.y, dy), range(lo.z, hi.z, dz))
        else {
            return;
        };
        let half_diagonal = 0.5 * self.cell * 3f64.sqrt();
        for iz in z0..=z1 {
            // Where the tool meets this slab of cells: the axis between the heights that bring
            // its body into the slab (when the axis rises enough to tell), grown by the radius.
            let (mut sx0, mut sx1, mut sy0, mut sy1) = (x0, x1, y0, y1);
            if axis.z > SLAB_AXIS_Z {
                let zl = self.origin.z + iz as f64 * self.cell - tip.z;
                let s0 = ((zl - grow.z) / axis.z).max(self.layer_mm);
                let s1 = ((zl + self.cell + grow.z) / axis.z).min(tool.tcp_mm);
                if s0 > s1 {
                    continue;
                }
                let (p0, p1) = (tip + axis * s0, tip + axis * s1);
                let l = ((p0.min(p1) - grow - self.origin) / self.cell).floor();
                let h = ((p0.max(p1) + grow - self.origin) / self.cell).floor();
                let (Some(rx), Some(ry)) = (range(l.x, h.x, dx), range(l.y, h.y, dy)) else { continue };
                (sx0, sx1, sy0, sy1) = (rx.0.max(x0), rx.1.min(x1), ry.0.max(y0), ry.1.min(y1));
            }
            for iy in sy0..=sy1 {
                for ix in sx0..=sx1 {
                    let c = (iz * dy + iy) * dx + ix;
                    if self.first_owner[c] >= before {
                        continue;
                    }
                    let centre = self.origin + (DVec3::new(ix as f64, iy as f64, iz as f64) + 0.5) * self.cell;
                    let d = centre - tip;
                    let s = d.dot(axis);
                    if s + half_diagonal <= self.layer_mm || s - half_diagonal > tool.tcp_mm {
                        continue;
                    }
                    let widest = radius_at((s + half_diagonal).min(tool.tcp_mm)).max(radius_at(s.max(0.0)));
                    let clear = widest + tool.clearance_mm + half_diagonal;
                    if (d - axis * s).length_squared() >= clear * clear {
                        continue;
                    }
                    for k in self.starts[c] as usize..self.starts[c + 1] as usize {
                        let owner = self.owners[k];
                        if owner >= before {
                            // In print order within the cell: the rest came later.
                            break;
                        }
                        let d = self.centres[k] - tip;
                        let up = d.dot(axis);
                        if up <= self.layer_mm || up > tool.tcp_mm {
                            continue;
                        }
                        let r = radius_at(up) + tool.clearance_mm;
                        if (d - axis * up).length_squared() < r * r && !f(self.centres[k], owner, up) {
                            return;
                        }
                    }
                }
            }
        }
    }

    /// The first bead found touching the tool at this pose (module docs), if any.
    pub fn touch(&self, tool: &ToolModel, tip: DVec3, axis: DVec3, before: usize) -> Option<Touch> {
        let mut hit = None;
        self.visit(tool, tip, axis, before, |_, owner, up| {
            hit = Some(Touch { owner: owner as usize, up_mm: up });
            false
        });
        hit
    }

    /// The sum of the offsets, ⟂ the axis, from the axis to every touching bead (pointing at the
    /// material), and how many touch.
    fn touching(&self, tool: &ToolModel, tip: DVec3, axis: DVec3, before: usize) -> (DVec3, usize) {
        let mut sum = DVec3::ZERO;
        let mut n = 0;
        self.visit(tool, tip, axis, before, |q, _, up| {
            let off = q - tip - axis * up;
            sum += off.normalize_or_zero();
            n += 1;
            true
        });
        (sum, n)
    }
}

/// What [`Leaning`] did to a piece.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LeanReport {
    /// Points whose tool axis is not their T, and the largest angle between them (degrees).
    pub leaned_points: usize,
    pub max_lean_deg: f64,
    /// Poses where no lean within the bound cleared the print.
    pub unresolved: usize,
}

/// A lean: angle (degrees) towards a unit direction ⟂ T.
#[derive(Clone, Copy, Debug)]
struct Lean {
    deg: f64,
    toward: DVec3,
}

fn leaned(t: DVec3, lean: Option<Lean>) -> DVec3 {
    match lean {
        Some(l) if l.deg > 0.0 => {
            let (s, c) = l.deg.to_radians().sin_cos();
            (t * c + l.toward * s).normalize()
        }
        _ => t,
    }
}

/// `v` made ⟂ the unit `t` and unit, if it does not vanish.
fn across(v: DVec3, t: DVec3) -> Option<DVec3> {
    (v - t * v.dot(t)).try_normalize()
}

fn plate_clear(tool: &ToolModel, tip: DVec3, axis: DVec3) -> bool {
    tip.z - tool.reach_below_tip(axis) >= 0.0
}

/// The least lean of the tool at `tip` (print direction `t`, beads before `before`) that clears
/// the print and the plate, trying `prefer` first at every angle; `Some` of a zero lean when the
/// tool along T touches nothing, `None` when nothing within the bound clears.
fn search(
    printed: &Printed,
    tool: &ToolModel,
    tip: DVec3,
    t: DVec3,
    before: usize,
    prefer: Option<DVec3>,
    max_deg: f64,
) -> Option<Lean> {
    let (toward_material, n) = printed.touching(tool, tip, t, before);
    if n == 0 {
        return Some(Lean { deg: 0.0, toward: DVec3::ZERO });
    }
    let away = across(-toward_material, t)
        .or_else(|| prefer.and_then(|p| across(p, t)))
        .or_else(|| across(DVec3::Z, t))
        .or_else(|| across(DVec3::X, t))?;
    let mut directions: Vec<DVec3> = prefer.and_then(|p| across(p, t)).into_iter().collect();
    directions.extend(LEAN_DIRECTIONS_DEG.iter().map(|&d| DQuat::from_axis_angle(t, d.to_radians()) * away));
    let steps = (max_deg / LEAN_STEP_DEG).floor() as usize;
    for k in 1..=steps {
        let deg = k as f64 * LEAN_STEP_DEG;
        for &toward in &directions {
            let axis = leaned(t, Some(Lean { deg, toward }));
            if plate_clear(tool, tip, axis) && printed.touch(tool, tip, axis, before).is_none() {
                return Some(Lean { deg, toward });
            }
        }
    }
    None
}

/// How the tool leans along a piece's sequence (module docs): the leans required at points, from
/// which [`Leaning::axes`] ramps the tool's axis at every point.
pub struct Leaning<'a> {
    points: &'a [PrintPoint],
    printed: &'a Printed,
    tool: &'a ToolModel,
    opts: LeanOptions,
    t: Vec<DVec3>,
    required: Vec<Option<Lean>>,
    unresolved: Vec<bool>,
}

impl<'a> Leaning<'a> {
    /// The leans of `points` (a piece's sequence in print order, T the print direction): searched
    /// at every point, then at poses sampled between points (axes interpolated along the great
    /// circle) for a few rounds.
    pub fn new(points: &'a [PrintPoint], printed: &'a Printed, tool: &'a ToolModel, opts: LeanOptions) -> Self {
        let n = points.len();
        let mut leaning = Leaning {
            points,
            printed,
            tool,
            opts,
            t: points.iter().map(|p| p.t.normalize()).collect(),
            required: vec![None; n],
            unresolved: vec![false; n],
        };
        let mut prefer: Option<DVec3> = None;
        for (i, p) in points.iter().enumerate() {
            match search(printed, tool, p.position, leaning.t[i], i, prefer, opts.max_deg) {
                Some(l) if l.deg > 0.0 => {
                    prefer = Some(l.toward);
                    leaning.required[i] = Some(l);
                }
                Some(_) => {}
                None => leaning.unresolved[i] = true,
            }
        }
        for _ in 0..LEAN_ROUNDS {
            let axes = leaning.axes();
            let mut changed = false;
            for i in 1..n {
                let (a, b) = (&points[i - 1], &points[i]);
                let turn = axes[i - 1].angle_between(axes[i]).to_degrees();
                let steps =
                    crate::tool::samples_along(a.position.distance(b.position), turn, opts.sample_mm, opts.sample_deg);
                let rot = DQuat::from_rotation_arc(axes[i - 1], axes[i]);
                for s in 1..=steps {
                    let f = s as f64 / steps as f64;
                    let tip = a.position.lerp(b.position, f);
                    let axis = DQuat::IDENTITY.slerp(rot, f) * axes[i - 1];
                    if printed.touch(tool, tip, axis, i).is_some() {
                        changed |= leaning.lean_between(i - 1, i, f);
                        break;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        leaning
    }

    /// The tool's body axis at every point: T, or T leaned by the largest lean carried to it,
    /// less where that would bring the tool below the plate (T itself clears it: `Support`
    /// placed the plate so).
    pub fn axes(&self) -> Vec<DVec3> {
        let mut axes = ramp(self.points, &self.t, &self.required, self.opts.ramp_deg_per_mm);
        for ((axis, t), p) in axes.iter_mut().zip(&self.t).zip(self.points) {
            let full = *axis;
            let mut f = 1.0;
            while f > 0.0 && !plate_clear(self.tool, p.position, *axis) {
                f -= 0.25;
                *axis = t.slerp(full, f);
            }
        }
        axes
    }

    /// Leans further at points `i` and `j` (the ends of a move, `j` the later) where the pose a
    /// fraction `f` of the way touches the print: the lean a search finds at that pose, one step
    /// more. Returns whether anything changed (false also when no lean within the bound clears).
    pub fn lean_between(&mut self, i: usize, j: usize, f: f64) -> bool {
        let (a, b) = (&self.points[i], &self.points[j]);
        let tip = a.position.lerp(b.position, f);
        let t = DQuat::IDENTITY.slerp(DQuat::from_rotation_arc(self.t[i], self.t[j]), f) * self.t[i];
        let prefer = self.required[j].or(self.required[i]).map(|l| l.toward);
        let Some(l) = search(self.printed, self.tool, tip, t, i + 1, prefer, self.opts.max_deg) else {
            self.unresolved[j] = true;
            return false;
        };
        let mut changed = false;
        let more = (l.deg + LEAN_STEP_DEG).min(self.opts.max_deg);
        for k in [i, j] {
            if self.required[k].is_none_or(|r| r.deg < more) {
                let toward = across(l.toward, self.t[k]).unwrap_or(l.toward);
                self.required[k] = Some(Lean { deg: more, toward });
                changed = true;
            }
        }
        changed
    }

    /// What the leaning did, with the axes it gave.
    pub fn report(&self, axes: &[DVec3]) -> LeanReport {
        let mut report =
            LeanReport { unresolved: self.unresolved.iter().filter(|&&u| u).count(), ..Default::default() };
        for (a, t) in axes.iter().zip(&self.t) {
            let deg = a.angle_between(*t).to_degrees();
            if deg > 1e-6 {
                report.leaned_points += 1;
                report.max_lean_deg = report.max_lean_deg.max(deg);
            }
        }
        report
    }
}

/// The leans carried along the sequence from every required one, decreasing by `per_mm` per mm
/// of motion (none along T); at each point the largest wins.
fn ramp(points: &[PrintPoint], t: &[DVec3], required: &[Option<Lean>], per_mm: f64) -> Vec<DVec3> {
    let n = points.len();
    let distance = |i: usize, j: usize| -> f64 {
        let d = points[j].position - points[i].position;
        let along = d.dot(t[i]).abs().max(d.dot(t[j]).abs());
        if along >= 0.995 * d.length() {
            0.0
        } else {
            d.length()
        }
    };
    let carry = |from: Option<Lean>, to: usize, mm: f64| -> Option<Lean> {
        let l = from?;
        let deg = l.deg - per_mm * mm;
        (deg > 0.0).then_some(())?;
        Some(Lean { deg, toward: across(l.toward, t[to])? })
    };
    let larger = |a: Option<Lean>, b: Option<Lean>| match (a, b) {
        (Some(x), Some(y)) => Some(if y.deg > x.deg { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    };
    let mut forward: Vec<Option<Lean>> = vec![None; n];
    for i in 0..n {
        let carried = if i > 0 { carry(forward[i - 1], i, distance(i - 1, i)) } else { None };
        forward[i] = larger(carried, required[i]);
    }
    let mut backward: Vec<Option<Lean>> = vec![None; n];
    for i in (0..n).rev() {
        let carried = if i + 1 < n { carry(backward[i + 1], i, distance(i, i + 1)) } else { None };
        backward[i] = larger(carried, required[i]);
    }
    (0..n).map(|i| leaned(t[i], larger(forward[i], backward[i]))).collect()
}

/// The tool's body axis of a frame (its z axis points from the flange to the tip).
pub fn body_axis(frame: &DMat3) -> DVec3 {
    -frame.z_axis.normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fab::SegmentType;

    fn point(x: f64, y: f64, z: f64, t: DVec3) -> PrintPoint {
        PrintPoint {
            position: DVec3::new(x, y, z),
            t,
            normal: DVec3::X,
            h: 2.0,
            w: 2.5,
            speed: 15.0,
            flow: 75.0,
            segment: SegmentType::Wall,
            rung: None,
        }
    }

    #[test]
    fn a_bead_beside_the_tip_on_its_layer_does_not_touch_and_one_high_up_beside_the_body_does() {
        let tool = ToolModel::default();
        // A bead along y at z = 1 (its centre: 2 mm layer, laid at z = 2), then the tip at z = 2.
        let pts: Vec<PrintPoint> = (0..20).map(|k| point(0.0, k as f64, 2.0, DVec3::Z)).collect();
        let printed = Printed::of(&pts);
        assert_eq!(printed.touch(&tool, DVec3::new(3.0, 0.0, 2.0), DVec3::Z, pts.len()), None);
        // The same bead 30 mm above the tip and 30 mm aside is inside the 40 mm body.
        let touch = printed.touch(&tool, DVec3::new(30.0, 5.0, -29.0), DVec3::Z, pts.len()).expect("inside the body");
        assert!((touch.up_mm - 30.0).abs() < 1e-9);
        // Not if it was laid after the pose's point.
        assert_eq!(printed.touch(&tool, DVec3::new(30.0, 5.0, -29.0), DVec3::Z, 1), None);
    }

    #[test]
    fn a_tool_leans_away_from_a_wall_of_the_print_that_its_body_would_touch_and_ramps_back() {
        // A tall wall at x = 0 (printed first), then a path at x = 38, 30 mm lower, whose T is
        // vertical: the body (radius 40) would rest on the wall's top. Leaning away (towards +x)
        // clears it; the lean ramps over the path's ends.
        let mut pts: Vec<PrintPoint> = Vec::new();
        for layer in 1..=20 {
            for k in 0..=40 {
                pts.push(point(0.0, k as f64 * 2.0, 2.0 * layer as f64, DVec3::Z));
            }
        }
        let first_low = pts.len();
        for k in 0..=40 {
            pts.push(point(38.0, k as f64 * 2.0, 10.0, DVec3::Z));
        }
        let tool = ToolModel::default();
        let printed = Printed::of(&pts);
        assert!(printed.touch(&tool, pts[first_low + 20].position, DVec3::Z, first_low + 20).is_some());
        let opts = LeanOptions { max_deg: 45.0, ramp_deg_per_mm: 2.0, sample_mm: 5.0, sample_deg: 5.0 };
        let leaning = Leaning::new(&pts, &printed, &tool, opts);
        let axes = leaning.axes();
        let report = leaning.report(&axes);
        assert_eq!(report.unresolved, 0);
        assert!(report.max_lean_deg > 0.0 && report.max_lean_deg <= opts.max_deg + 1e-9, "{report:?}");
        for (i, a) in axes.iter().enumerate().skip(first_low) {
            assert!(printed.touch(&tool, pts[i].position, *a, i).is_none(), "point {i} still touches");
            assert!(a.x >= -1e-12, "leans away from the wall, not towards it: {a}");
        }
        for w in axes.windows(2).skip(first_low) {
            assert!(w[0].angle_between(w[1]).to_degrees() <= opts.ramp_deg_per_mm * 2.0 + LEAN_STEP_DEG);
        }
        // The lean ramps in over the end of the wall's last layer (the sequence leads from there
        // to the low path); the layers before it keep T.
        assert!(axes[..first_low - 41].iter().all(|a| *a == DVec3::Z), "the wall's own poses need no lean");
    }
}
