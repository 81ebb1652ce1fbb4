//! The size cut for one patch in one round: measure it, decide which kind of cut each principal
//! axis that is too long calls for, place the cuts by the chosen strategy, and apply them.
//!
//! - [`Strategy::Paper`]: an axis matched with the largest-area chain (stacking direction) is
//!   cut by ⌈extent / bound⌉ − 1 stack cuts at equal quad counts along that chain; an axis
//!   matched with the largest-area strip (along the paths) by rung lines at equal quad counts
//!   along that strip (a closed strip gets as many lines as parts). A position whose line is
//!   taken on the other side moves to the nearest free one.
//! - [`Strategy::Greedy`]: the candidate pieces are the strips in stack order (stack cuts) or
//!   the slabs between all free rung lines (across cuts); pieces are grown slab by slab and cut
//!   as late as the piece, measured with its own PCA, still fits (bisection on the piece's end).
//!
//! Either way the caller's loop measures the parts again next round and cuts further where a
//! part still does not fit. This module does not decide about refining (see `run_rounds`).

use super::pca;
use super::work::{CutKind, Measure, View, Work};
use super::{parts_needed, Block, BlockKind, Outcome, Strategy};
use crate::mesh::Family;

/// Whether a measured piece is acceptable for a cut of `kind`: when every axis that was too long
/// in the parent called for this kind, the whole piece must fit; otherwise only its axes of this
/// kind must (the others are another kind's business).
fn acceptable(m: &Measure, bounds: &[f64; 3], kind: CutKind, only_this_kind: bool) -> bool {
    let e = &m.principal.extents;
    if only_this_kind {
        return pca::fits(e, bounds);
    }
    (0..3).all(|k| m.kinds[k] != kind || pca::within(e[k], bounds[k]))
}

/// Pieces `0..n` in a row with boundaries `0..n−1` (boundary `j` between pieces `j` and
/// `j + 1`): from the first piece on, each run of pieces is extended as far as `ok` holds
/// (bisection; `ok` is taken as monotone) and cut at the last free boundary inside that reach;
/// when there is none, at the first free boundary after it (the run then does not fit and the
/// next round says so). Returns the boundaries cut.
pub(crate) fn greedy_1d(
    n: usize,
    free: impl Fn(usize) -> bool,
    mut ok: impl FnMut(usize, usize) -> bool,
) -> Vec<usize> {
    let mut cuts = Vec::new();
    let mut a = 0;
    while a < n && !ok(a, n - 1) {
        let best = if ok(a, a) {
            let (mut lo, mut hi) = (a, n - 1);
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if ok(a, mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            Some(lo)
        } else {
            None
        };
        let j = best.and_then(|b| (a..=b).rev().find(|&j| free(j))).or_else(|| (a..n - 1).find(|&j| free(j)));
        match j {
            Some(j) => {
                cuts.push(j);
                a = j + 1;
            }
            None => break,
        }
    }
    cuts
}

/// The boundary index nearest to `target` that is free and not in `used`.
pub(crate) fn nearest_free(target: usize, blocked: &[bool], used: &[usize]) -> Option<usize> {
    let n = blocked.len();
    let ok = |j: usize| !blocked[j] && !used.contains(&j);
    (0..n).find_map(|d| {
        let up = target + d;
        if up < n && ok(up) {
            return Some(up);
        }
        (d <= target && ok(target - d)).then(|| target - d)
    })
}

/// Stack boundaries at `parts − 1` equal quad counts along `chain` (a transversal chain of the
/// view), each moved to the nearest free boundary.
pub(crate) fn equidistant_boundaries(view: &View, chain: usize, cuts: usize) -> Vec<usize> {
    let nb = view.boundaries.len();
    if nb == 0 || cuts == 0 {
        return Vec::new();
    }
    let ch = &view.chains[chain];
    let l = ch.faces.len();
    let parts = cuts + 1;
    let mut out: Vec<usize> = Vec::new();
    for j in 1..parts {
        let target = if l >= 2 {
            let p = ((j * l) as f64 / parts as f64).round().clamp(1.0, (l - 1) as f64) as usize;
            let pos = |f: u32| view.stack_pos[view.strip_of[view.local(f)] as usize] as usize;
            pos(ch.faces[p - 1]).min(pos(ch.faces[p]))
        } else {
            // a one-face chain crosses no boundary: spread over the stack instead
            (((j * (nb + 1)) as f64 / parts as f64).round() as usize).clamp(1, nb) - 1
        };
        if let Some(b) = nearest_free(target, &view.blocked, &out) {
            out.push(b);
        }
    }
    out.sort_unstable();
    out
}

/// Per target position, rung lines of strip `s` of the view in order of distance from the
/// equal-quad-count position, free on the other side (at most `max_candidates` per target; the
/// first of each distinct from the other targets' first).
fn equidistant_lines(
    w: &Work,
    side: Family,
    view: &View,
    s: usize,
    parts: usize,
    max_candidates: usize,
) -> Vec<Vec<Vec<u32>>> {
    let strip = &view.strips[s];
    let (l, ne) = (strip.faces.len(), strip.edges.len());
    if ne == 0 {
        return Vec::new();
    }
    let targets: Vec<usize> = if strip.closed {
        let parts = parts.max(2);
        (0..parts).map(|j| (((j * l) as f64 / parts as f64).round() as usize + l - 1) % l).collect()
    } else {
        (1..parts).map(|j| ((j * l) as f64 / parts as f64).round().clamp(1.0, (l - 1) as f64) as usize - 1).collect()
    };
    let mut firsts: Vec<usize> = Vec::new();
    let mut out = Vec::new();
    for t in targets {
        let mut cands = Vec::new();
        for d in 0..ne {
            let mut idx = Vec::with_capacity(2);
            if strip.closed {
                idx.push((t + d) % ne);
                if d > 0 {
                    idx.push((t + ne - d % ne) % ne);
                }
            } else {
                if t + d < ne {
                    idx.push(t + d);
                }
                if d > 0 && d <= t {
                    idx.push(t - d);
                }
            }
            for i in idx {
                if cands.is_empty() && firsts.contains(&i) {
                    continue;
                }
                let line = w.rung_line(side, strip.edges[i]);
                if !line.blocked {
                    if cands.is_empty() {
                        firsts.push(i);
                    }
                    cands.push(line.edges);
                }
            }
            if cands.len() >= max_candidates {
                break;
            }
        }
        if !cands.is_empty() {
            out.push(cands);
        }
    }
    out
}

/// The greedy across cuts of a patch: slabs between every free rung line of strip `s`, grown
/// and cut as late as they fit. `None` when the lines do not cut the patch into a row (or ring)
/// of slabs along the strip, so the caller falls back to equidistant lines.
fn greedy_lines(
    w: &mut Work,
    side: Family,
    view: &View,
    s: usize,
    bounds: &[f64; 3],
    only: bool,
) -> Option<Vec<Vec<u32>>> {
    let strip = &view.strips[s];
    let (l, ne) = (strip.faces.len(), strip.edges.len());
    if ne == 0 {
        return Some(Vec::new());
    }
    let mut lines: Vec<(usize, Vec<u32>)> = (0..ne)
        .filter_map(|i| {
            let line = w.rung_line(side, strip.edges[i]);
            (!line.blocked).then_some((i, line.edges))
        })
        .collect();
    let mut slab_of = vec![0u32; view.faces.len()];
    let mut slabs: Vec<Vec<u32>>;
    let mut rounds = 0;
    loop {
        rounds += 1;
        w.clear_blocked_edges();
        for (_, edges) in &lines {
            for &e in edges {
                w.block_edge(e);
            }
        }
        slabs = w.components(side, &view.faces);
        w.clear_blocked_edges();
        for (k, comp) in slabs.iter().enumerate() {
            for &f in comp {
                slab_of[view.local(f)] = k as u32;
            }
        }
        let slab = |f: u32| slab_of[view.local(f)];
        let before = lines.len();
        lines.retain(|(i, _)| slab(strip.faces[*i]) != slab(strip.faces[(*i + 1) % l]));
        if lines.len() == before {
            break;
        }
        if rounds >= 8 || lines.is_empty() {
            return None;
        }
    }
    let slab = |f: u32| slab_of[view.local(f)] as usize;
    if lines.is_empty() {
        return None;
    }
    // The slabs in order along the strip, and the line after each.
    let (seq, bounds_lines, start): (Vec<usize>, Vec<usize>, Option<usize>) = if strip.closed {
        if lines.len() < 2 {
            return None;
        }
        let seq = lines.iter().map(|(i, _)| slab(strip.faces[(*i + 1) % l])).collect();
        let after = (1..lines.len()).collect();
        (seq, after, Some(0))
    } else {
        let mut seq = vec![slab(strip.faces[0])];
        seq.extend(lines.iter().map(|(i, _)| slab(strip.faces[*i + 1])));
        (seq, (0..lines.len()).collect(), None)
    };
    let mut sorted = seq.clone();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted.len() != seq.len() || seq.len() != slabs.len() {
        return None;
    }
    let k = seq.len();
    let mut ok = |a: usize, b: usize| -> bool {
        let faces: Vec<u32> = seq[a..=b].iter().flat_map(|&x| slabs[x].iter().copied()).collect();
        let m = w.measure(side, &faces);
        acceptable(&m, bounds, CutKind::Across, only)
    };
    let cuts = greedy_1d(k, |_| true, &mut ok);
    let mut out: Vec<Vec<u32>> = start.map(|i| lines[i].1.clone()).into_iter().collect();
    out.extend(cuts.into_iter().map(|j| lines[bounds_lines[j]].1.clone()));
    Some(out)
}

/// One round of the size cut on one patch.
pub(crate) fn size_patch(w: &mut Work, side: Family, faces: &[u32], bounds: &[f64; 3], strategy: Strategy) -> Outcome {
    let view = w.view(side, faces);
    let m = w.measure_view(side, &view);
    let ext = m.principal.extents;
    let violated: Vec<usize> = (0..3).filter(|&k| !pca::within(ext[k], bounds[k])).collect();
    let Some(&first) = violated.first() else { return Outcome::Fits };
    let block = |why: String| {
        Outcome::Blocked(Block {
            side,
            first_face: faces[0],
            faces: faces.len(),
            what: BlockKind::Size { axis: first, extent_mm: ext[first], bound_mm: bounds[first] },
            why,
            refine_helps: true,
        })
    };
    if view.stack.is_none() {
        let mut b = block("its strips do not stack in a simple path".into());
        if let Outcome::Blocked(x) = &mut b {
            x.refine_helps = false;
        }
        return b;
    }
    let need = |kind: CutKind| {
        violated.iter().filter(|&&k| m.kinds[k] == kind).map(|&k| parts_needed(ext[k], bounds[k])).max()
    };
    let only = |kind: CutKind| violated.iter().all(|&k| m.kinds[k] == kind);
    let (s_f, s_g) = w.largest(&view);

    // Per cut: candidate lines, best first.
    let mut plan: Vec<Vec<Vec<u32>>> = Vec::new();
    if let Some(parts) = need(CutKind::Stack) {
        let cuts = match strategy {
            Strategy::Paper => equidistant_boundaries(&view, s_g, parts - 1),
            Strategy::Greedy => {
                let order = view.stack.clone().expect("checked above");
                let only_stack = only(CutKind::Stack);
                let mut ok = |a: usize, b: usize| -> bool {
                    let faces: Vec<u32> =
                        order[a..=b].iter().flat_map(|&s| view.strips[s as usize].faces.iter().copied()).collect();
                    let m = w.measure(side, &faces);
                    acceptable(&m, bounds, CutKind::Stack, only_stack)
                };
                greedy_1d(order.len(), |j| !view.blocked[j], &mut ok)
            }
        };
        plan.extend(cuts.into_iter().map(|b| vec![view.boundaries[b].clone()]));
    }
    if let Some(parts) = need(CutKind::Across) {
        let greedy = match strategy {
            Strategy::Paper => None,
            Strategy::Greedy => greedy_lines(w, side, &view, s_f, bounds, only(CutKind::Across)),
        };
        match greedy {
            Some(lines) => plan.extend(lines.into_iter().map(|l| vec![l])),
            None => plan.extend(equidistant_lines(w, side, &view, s_f, parts, 8)),
        }
    }
    if plan.is_empty() {
        let why = match m.kinds[first] {
            CutKind::Stack if view.strips.len() == 1 => {
                "it is a single strip: one quad is wider than the box".to_string()
            }
            CutKind::Stack => {
                format!("every boundary between its {} strips is cut on the other side", view.strips.len())
            }
            CutKind::Across if view.strips[s_f].edges.is_empty() => {
                "its strips are one quad long: one quad is longer than the box".to_string()
            }
            CutKind::Across => "every rung line across its strips is cut on the other side".to_string(),
        };
        return block(why);
    }
    let firsts: Vec<Vec<u32>> = plan.iter().map(|c| c[0].clone()).collect();
    if w.try_cut(side, faces, &firsts) {
        return Outcome::Cut;
    }
    // One cut at a time, each trying its candidates in order.
    let mut any = false;
    for cands in &plan {
        for line in cands {
            if w.try_cut(side, faces, std::slice::from_ref(line)) {
                any = true;
                break;
            }
        }
    }
    if any {
        Outcome::Cut
    } else {
        block("no cut line keeps its parts simple stacks".into())
    }
}
