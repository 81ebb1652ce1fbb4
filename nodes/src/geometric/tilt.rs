//! The tilt cut for one patch in one round, and the orientation the cut leaves each patch with.
//!
//! A piece is printed with its axis up; every print direction T of its walls then tilts from the
//! vertical by its angle to the axis. The axis that makes the largest tilt smallest is the
//! centre of the smallest spherical cap around all of the piece's T ([`crate::cap`]), and the
//! cap's radius is that tilt. Here T is measured on the walls the paths will lie on: for a
//! patch of side U, every rung (V-coloured edge) of its faces, oriented from the strip before
//! towards the strip after (the stacking direction), with its two ends moved by `±o` along the
//! offset directions ([`crate::mesh::normals`]); the cap holding both ends' directions holds every
//! wall in between (a cap smaller than a hemisphere is convex on the sphere), so the bound holds
//! whichever side `Offset` puts a wall on, for any wall offset up to `o`. The cone covers T along
//! the paths (the rungs of one strip) and across the strips (the rungs of every strip).
//!
//! **Cuts.** A patch whose cap is wider than the bound is cut:
//!
//! - when one of its strips alone does not fit, across that strip: along its rungs in order, the
//!   longest prefix that fits is cut off at the rung line through its last rung (or an earlier
//!   one when that line is taken by the other side or leaves an infeasible part); a closed strip
//!   is first opened at its first free line;
//! - otherwise between strips: one sweep along the stack cuts just before the strip that would
//!   make the run's cap too wide (at the last free boundary before it), which leaves the fewest
//!   pieces a stack can be cut into under this bound.
//!
//! Both kinds follow the other cuts' rules: never an edge cut on the other side, every part a
//! simple stack. A single face whose own rungs do not fit, or a run whose every boundary is
//! taken by the other side, is blocked; refining the mesh gives finer faces and new lines, so
//! the stage refines (or fails naming the patch, its tilt and the bound, see
//! [`super::GeometricError::TiltBlocked`]). This module does not orient pieces: `Orient` turns
//! each piece by the axis recorded here ([`patch_orientation`]).

use glam::DVec3;

use super::work::{half_edges_of, Chain, View, Work};
use super::{Block, BlockKind, Outcome};
use crate::cap::{smallest_cap, Cap, OrientRule, ANGLE_EPS_DEG};
use crate::mesh::Family;

/// The rung directions of one strip of a view: per face in strip order, its two rungs, each at
/// both wall offsets, oriented towards the side of the strip whose neighbour comes next in the
/// view's stack (see [`strip_directions`]).
type FaceDirections = Vec<[DVec3; 4]>;

/// Per strip of `view` (its index in `view.strips`), the directions of its faces' rungs on the
/// walls at `±offset` (module docs). Side "A" of a strip's face is the side edge after its
/// leaving rung half-edge (consistent along the strip); which of A and B faces the next strip
/// of the stack is decided by a vote of the faces that touch a neighbouring strip (a strip
/// touching none, the only strip of its patch, takes B).
fn strip_directions(w: &Work, side: Family, view: &View, offset: f64) -> Vec<FaceDirections> {
    let mesh = &*w.mesh;
    let pos = |v: u32, o: f64| w.normals.offset_position(mesh, v, o);
    strip_orientations(w, side, view)
        .into_iter()
        .map(|(leaving, sign)| {
            leaving
                .iter()
                .map(|&r| {
                    let e = mesh.opposite(r);
                    let (r0, r1) = (mesh.origin(r), mesh.target(r));
                    let (e0, e1) = (mesh.target(e), mesh.origin(e));
                    let d = |a: u32, b: u32, o: f64| (pos(b, o) - pos(a, o)) * sign;
                    [d(r0, r1, -offset), d(r0, r1, offset), d(e0, e1, -offset), d(e0, e1, offset)]
                })
                .collect()
        })
        .collect()
}

/// Per strip of `view`, its faces' leaving rung half-edges and the sign that orients them
/// towards the next strip of the view's stack (+1: along the half-edge; module docs of
/// [`strip_directions`]).
fn strip_orientations(w: &Work, side: Family, view: &View) -> Vec<(Vec<u32>, f64)> {
    let mesh = &*w.mesh;
    let rung_family = side.other();
    let neighbour_pos = |h: u32| -> Option<u32> {
        let t = mesh.twin(h)?;
        if w.cut[side.index()][mesh.edge(h) as usize] {
            return None;
        }
        let g = mesh.face(t);
        let local = view.faces.binary_search(&g).ok()?;
        Some(view.stack_pos[view.strip_of[local] as usize])
    };
    view.strips
        .iter()
        .enumerate()
        .map(|(s, chain)| {
            let leaving = leaving_half_edges(w, chain, rung_family);
            let here = view.stack_pos[s];
            let mut vote = 0i64;
            for &r in &leaving {
                for (side_he, a_side) in [(mesh.next(r), true), (mesh.prev(r), false)] {
                    let Some(p) = neighbour_pos(side_he) else { continue };
                    let towards_next = if p == here.wrapping_add(1) {
                        1
                    } else if here > 0 && p == here - 1 {
                        -1
                    } else {
                        0
                    };
                    vote += if a_side { towards_next } else { -towards_next };
                }
            }
            (leaving, if vote > 0 { 1.0 } else { -1.0 })
        })
        .collect()
}

/// The vertices of a strip's side that faces away from the next strip (`towards_next`), or
/// towards it: where its rungs start, or end, in the stacking direction.
fn strip_side(w: &Work, leaving: &[u32], sign: f64, towards_next: bool) -> Vec<u32> {
    let mesh = &*w.mesh;
    let start = (sign > 0.0) != towards_next;
    let mut out: Vec<u32> = Vec::with_capacity(leaving.len() + 1);
    for &r in leaving {
        let v = if start { mesh.origin(r) } else { mesh.target(r) };
        out.push(v);
    }
    if let Some(&r) = leaving.last() {
        let e = mesh.opposite(r);
        out.push(if start { mesh.target(e) } else { mesh.origin(e) });
    }
    out
}

/// Per face of a strip chain, the rung half-edge it leaves by (towards the next face; for the
/// last face of an open chain, the one opposite the rung it enters by).
fn leaving_half_edges(w: &Work, chain: &Chain, rung_family: Family) -> Vec<u32> {
    let mesh = &*w.mesh;
    let m = chain.faces.len();
    let mut out = Vec::with_capacity(m);
    for (i, &f) in chain.faces.iter().enumerate() {
        let [h0, h1] = half_edges_of(mesh, f, rung_family);
        let r = match chain.edges.get(i) {
            Some(&e) => {
                if mesh.edge(h0) == e {
                    h0
                } else {
                    h1
                }
            }
            None => match out.last() {
                Some(&prev) => mesh.twin(prev).map(|t| mesh.opposite(t)).unwrap_or(h0),
                None => h0,
            },
        };
        out.push(r);
    }
    out
}

fn cap_of<'a>(dirs: impl IntoIterator<Item = &'a [DVec3; 4]>) -> Cap {
    smallest_cap(dirs.into_iter().flat_map(|d| d.iter().copied())).unwrap_or(Cap { axis: DVec3::Z, radius_deg: 0.0 })
}

fn fits(cap: &Cap, bound_deg: f64) -> bool {
    cap.radius_deg <= bound_deg + ANGLE_EPS_DEG
}

/// The largest `b ≥ a` such that `ok(a..=b)` holds (given that `ok(a..=a)` does), for a predicate
/// monotone in `b`: galloping, then bisection, so a stack of `n` strips costs O(n log n) cap
/// evaluations' worth of work.
fn longest_run(a: usize, n: usize, mut ok: impl FnMut(usize) -> bool) -> usize {
    let (mut good, mut step) = (a, 1usize);
    let mut bad = n;
    while good + step < n {
        if ok(good + step) {
            good += step;
            step *= 2;
        } else {
            bad = good + step;
            break;
        }
    }
    while bad - good > 1 {
        let mid = good + (bad - good) / 2;
        if ok(mid) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    good
}

/// One round of the tilt cut on one patch (module docs).
pub(crate) fn tilt_patch(w: &mut Work, side: Family, faces: &[u32], bound_deg: f64, offset: f64) -> Outcome {
    let view = w.view(side, faces);
    let dirs = strip_directions(w, side, &view, offset);
    let cap = cap_of(dirs.iter().flatten());
    if fits(&cap, bound_deg) {
        return Outcome::Fits;
    }
    let block = |why: String, refine_helps: bool| {
        Outcome::Blocked(Block {
            side,
            first_face: faces[0],
            faces: faces.len(),
            what: BlockKind::Tilt { tilt_deg: cap.radius_deg, bound_deg },
            why,
            refine_helps,
        })
    };
    let Some(stack) = view.stack.clone() else {
        return block("its strips do not stack in a simple path".into(), false);
    };
    let strip_caps: Vec<Cap> = dirs.iter().map(|d| cap_of(d.iter())).collect();
    let worst = (0..strip_caps.len()).max_by(|&a, &b| strip_caps[a].radius_deg.total_cmp(&strip_caps[b].radius_deg));
    if let Some(s) = worst.filter(|&s| !fits(&strip_caps[s], bound_deg)) {
        return across(w, side, faces, &view, s, &dirs[s], bound_deg, block);
    }
    // Every strip fits alone: cut between strips.
    let n = stack.len();
    let run_fits =
        |a: usize, b: usize| fits(&cap_of(stack[a..=b].iter().flat_map(|&s| dirs[s as usize].iter())), bound_deg);
    let mut cuts: Vec<usize> = Vec::new();
    let mut a = 0;
    while a < n {
        let b = longest_run(a, n, |b| run_fits(a, b));
        if b + 1 >= n {
            break;
        }
        // Cut at the last free boundary in a..=b (boundary i lies between stack[i] and stack[i + 1]).
        match (a..=b).rev().find(|&i| !view.blocked[i]) {
            Some(i) => {
                cuts.push(i);
                a = i + 1;
            }
            None => {
                // No stack cut can separate strips a..=b + 1: cut across the widest of them.
                let widest = (a..=b + 1)
                    .map(|i| stack[i] as usize)
                    .max_by(|&x, &y| strip_caps[x].radius_deg.total_cmp(&strip_caps[y].radius_deg))
                    .expect("a run has strips");
                let why = format!(
                    "every boundary between its strips {a}..={} (in stack order) is cut on the other side, and",
                    b + 1
                );
                return across(w, side, faces, &view, widest, &dirs[widest], bound_deg, |more, helps| {
                    block(format!("{why} {more}"), helps)
                });
            }
        }
    }
    let lines: Vec<Vec<u32>> = cuts.iter().map(|&b| view.boundaries[b].clone()).collect();
    if w.try_cut_all_or_each(side, faces, &lines) {
        Outcome::Cut
    } else {
        block("no cut between its strips keeps its parts simple stacks".into(), true)
    }
}

/// The across cut of strip `s` of the view (module docs).
#[allow(clippy::too_many_arguments)]
fn across(
    w: &mut Work,
    side: Family,
    faces: &[u32],
    view: &View,
    s: usize,
    dirs: &FaceDirections,
    bound_deg: f64,
    block: impl Fn(String, bool) -> Outcome,
) -> Outcome {
    let chain = &view.strips[s];
    let m = chain.faces.len();
    // Candidate rung edges between faces, in the order to try.
    let candidates: Vec<u32> = if chain.closed {
        chain.edges.clone()
    } else {
        let k = longest_run(0, m, |b| fits(&cap_of(dirs[..=b].iter()), bound_deg));
        if k == 0 && !fits(&cap_of(dirs[..1].iter()), bound_deg) {
            let tilt = cap_of(dirs[..1].iter()).radius_deg;
            return block(
                format!(
                    "its face {} alone turns the print direction by a cap of {tilt:.1}° (its two rungs)",
                    chain.faces[0]
                ),
                true,
            );
        }
        // Faces 0..=k fit; the rung after face k is edges[k] (when it exists); earlier ones
        // next. A strip that fits whole (cut across because stack cuts are blocked) is tried
        // at its middle first, then outwards.
        if k + 1 >= m {
            let mid = chain.edges.len() / 2;
            let mut order: Vec<usize> = (0..chain.edges.len()).collect();
            order.sort_by_key(|&i| i.abs_diff(mid));
            order.into_iter().map(|i| chain.edges[i]).collect()
        } else {
            (0..=k.min(chain.edges.len().saturating_sub(1))).rev().map(|i| chain.edges[i]).collect()
        }
    };
    for e in candidates {
        let line = w.rung_line(side, e);
        if line.blocked {
            continue;
        }
        if w.try_cut(side, faces, std::slice::from_ref(&line.edges)) {
            return Outcome::Cut;
        }
    }
    block(
        format!("no free line across its strip with lowest face {} keeps its parts simple stacks", chain.faces[0]),
        true,
    )
}

/// About how many rungs of a patch sample its walls for the tool's reach when choosing its
/// axis (the plate itself is placed later, by `Support`, from every point).
const REACH_SAMPLES: usize = 1000;

/// The orientation a patch is printed with, as the cut records it (see
/// [`crate::cap::print_axis`]): within the tilt bound, the axis that needs the least support
/// under its first strip (`rule`), oriented along its print order (`first` is a face of its
/// first strip), and the largest tilt from that axis. The support is estimated with the default
/// tool and clearances: the graph's own `Support` comes later in the chain (it places the plate
/// with its own).
pub(crate) fn patch_orientation(
    w: &mut Work,
    side: Family,
    faces: &[u32],
    first: u32,
    offset: f64,
    bound_deg: f64,
    rule: OrientRule,
) -> Cap {
    let tool = &crate::tool::ToolModel::default();
    let base_clearance_mm = crate::fab::SupportOptions::default().base_clearance_mm();
    let view = w.view(side, faces);
    let dirs = strip_directions(w, side, &view, offset);
    let orientations = strip_orientations(w, side, &view);
    // Print directions and base in the print order's sense (the view's stack may run the other
    // way round).
    let reversed = match &view.stack {
        Some(stack) => stack.len() > 1 && !view.strips[stack[0] as usize].faces.contains(&first),
        None => false,
    };
    let sign = if reversed { -1.0 } else { 1.0 };
    let all: Vec<DVec3> = dirs.iter().flatten().flat_map(|d| d.iter().map(|&x| x * sign)).collect();
    let cap = smallest_cap(all.iter().copied()).unwrap_or(Cap { axis: DVec3::Z, radius_deg: 0.0 });
    let base: Vec<DVec3> = match &view.stack {
        Some(stack) => {
            let s = if reversed { stack[stack.len() - 1] } else { stack[0] } as usize;
            let (leaving, sgn) = &orientations[s];
            strip_side(w, leaving, *sgn, reversed).iter().map(|&v| w.mesh.positions[v as usize]).collect()
        }
        None => Vec::new(),
    };
    // Samples of the walls for the tool's reach: every face's rung ends with their direction.
    let mesh = &*w.mesh;
    let stride = (view.faces.len() / REACH_SAMPLES).max(1);
    let mut samples: Vec<(DVec3, DVec3)> = orientations
        .iter()
        .flat_map(|(leaving, sgn)| leaving.iter().map(move |&r| (r, *sgn)))
        .step_by(stride)
        .flat_map(|(r, sgn)| {
            let (a, b) = (mesh.positions[mesh.origin(r) as usize], mesh.positions[mesh.target(r) as usize]);
            let t = ((b - a) * sgn * sign).normalize_or_zero();
            [(a, t), (b, t)]
        })
        .collect();
    // Lowest along the cap's axis first: the axes searched are near it, so the samples that set
    // the plate come early and the others are skipped (the order changes no minimum).
    samples.sort_by(|a, b| a.0.dot(cap.axis).total_cmp(&b.0.dot(cap.axis)));
    let estimate = crate::cap::SupportEstimate { base: &base, samples: &samples, tool, base_clearance_mm };
    let axis = crate::cap::print_axis(&all, &cap, bound_deg, rule, &estimate);
    let radius_deg = all.iter().map(|&d| crate::cap::angle_deg(axis, d)).fold(0.0, f64::max);
    Cap { axis, radius_deg }
}

/// Slack on the reachable box before a patch is cut for its oriented extent, mm: the estimate
/// from the mesh's vertices is close to what `Orient` measures on the print points, not equal.
const FIT_SLACK_MM: f64 = 1.0;

/// Whether the patch, printed as [`patch_orientation`] orients it, fits `box_mm` with its
/// support (estimated from its walls' vertices at `±offset`: the extent printed along its axis,
/// the height plus `base_clearance_mm`, the footprint widened by `hatch_width_mm`); if not, the
/// patch is size-cut against the box shrunk by the share it is over (its principal axes then
/// fit a smaller box, so the oriented one does too, or the next round cuts again). A patch no
/// such cut changes is left as it is, for `Orient` to report.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fit_oriented(
    w: &mut Work,
    side: Family,
    faces: &[u32],
    box_mm: [f64; 3],
    bound_deg: f64,
    offset: f64,
    rule: OrientRule,
    strategy: super::Strategy,
) -> Outcome {
    let support = crate::fab::SupportOptions::default();
    let allowance = support.hatch_width_mm.max(support.base_clearance_mm());
    let mut vertices: Vec<u32> = faces.iter().flat_map(|&f| w.mesh.faces[f as usize]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    let wall = |v: u32, d: f64| w.normals.offset_position(&w.mesh, v, d);
    let points: Vec<DVec3> = vertices.iter().flat_map(|&v| [wall(v, offset), wall(v, -offset)]).collect();
    // No orientation makes an extent longer than the points' diameter (at most their box's
    // diagonal): a patch that fits that way needs no orientation.
    let (lo, hi) = points.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let smallest_box = box_mm.iter().copied().fold(f64::INFINITY, f64::min);
    if (hi - lo).length() + allowance <= smallest_box {
        return Outcome::Fits;
    }
    let cap = patch_orientation(w, side, faces, faces[0], offset, bound_deg, rule);
    let e = crate::cap::oriented_extent(&points, cap.axis);
    let need = [e[0] + support.hatch_width_mm, e[1] + support.hatch_width_mm, e[2] + support.base_clearance_mm()];
    let over = (0..3).map(|k| need[k] / box_mm[k]).fold(0.0, f64::max);
    if need.iter().zip(&box_mm).all(|(n, b)| *n <= b + FIT_SLACK_MM) {
        return Outcome::Fits;
    }
    let shrunk = super::pca::sorted_box(box_mm.map(|b| b / over));
    match super::size::size_patch(w, side, faces, &shrunk, strategy) {
        Outcome::Cut => Outcome::Cut,
        Outcome::Fits | Outcome::Blocked(_) => Outcome::Fits,
    }
}
