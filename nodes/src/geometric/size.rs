//! The size cut for one patch in one round: measure it, decide which kind of cut each principal
//! axis that is too long calls for, place the cuts by the chosen strategy, and apply them.
//!
//! - [`Strategy::Paper`]: an axis matched with the largest-area chain (stacking direction) is
//!   cut by ⌈extent / bound⌉ − 1 stack cuts at equal quad counts along that chain; an axis
//!   matched with the largest-area strip (along the paths) by rung lines at equal quad counts
//!   along that strip (a closed strip gets as many lines as parts). A position whose line is
//!   taken on the other side moves to the nearest free one. Both kinds are cut in the same
//!   round when both are needed.
//! - [`Strategy::Greedy`]: chooses the cuts by what the pieces will measure. Candidates are
//!   grids of p parts along the paths × q parts across them, from the ⌈extent / bound⌉ counts
//!   up, with cuts at equal *measured* lengths along the largest strip and chain (moved to the
//!   nearest free line), up to the counts the strip's and chain's lengths call for (a curved
//!   strip needs more parts than its chord says); and, for each kind of cut needed, the sweep
//!   that grows each piece strip by strip (or slab by slab between rung lines) as far as its
//!   own PCA extents of that kind allow; and the paper's plan. Every candidate is applied tentatively and each resulting piece measured with its
//!   own PCA; the candidate whose parts should end in the fewest pieces wins (a part that fits
//!   counts 1; one that does not, between Π ⌈extent / bound⌉ over its axes and what the lengths
//!   of its largest strip and chain call for), then the fewest parts, then the smallest worst
//!   extent / bound ratio (the search stops when no remaining grid can do better, or after
//!   [`MAX_CANDIDATES`]).
//!
//! A stack that mixes closed strips (rings) and open strips cannot be cut across by one rung
//! line (the line only opens the rings, and the patch stays one piece with a branching stack);
//! when such a patch needs an across cut, it is first cut between strips where closed strips
//! give way to open ones (nearest the middle), and each part is cut across in a later round.
//!
//! Either way the caller's loop measures the parts again next round and cuts further where a
//! part still does not fit. This module does not decide about refining (see `run_rounds`).

use super::pca;
use super::work::{Chain, CutKind, Measure, View, Work};
use super::{parts_needed, Block, BlockKind, Outcome, Strategy};
use crate::mesh::Family;

/// Whether a measured piece is acceptable in a one-kind sweep: its principal axes matched with
/// this kind fit (an axis matched with the other kind is that kind's business, next round).
fn acceptable(m: &Measure, bounds: &[f64; 3], kind: CutKind) -> bool {
    let e = &m.principal.extents;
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

/// The stack boundary a transversal chain crosses at its edge `k` (between its faces `k` and
/// `k + 1`).
fn chain_edge_boundary(view: &View, ch: &Chain, k: usize) -> usize {
    let pos = |f: u32| view.stack_pos[view.strip_of[view.local(f)] as usize] as usize;
    let n = ch.faces.len();
    pos(ch.faces[k]).min(pos(ch.faces[(k + 1) % n]))
}

/// Target edge indices of a chain for `parts` equal parts: by quad count (`measured` false) or
/// by length along the chain's centroid polyline (`measured` true). An open chain of n faces
/// has edges `0..n−1` and gets `parts − 1` targets; a closed one has n edges and gets `parts`
/// (at least 2) targets, the first at edge 0.
fn targets(w: &Work, ch: &Chain, parts: usize, measured: bool) -> Vec<usize> {
    let n = ch.faces.len();
    let ne = ch.edges.len();
    if ne == 0 {
        return Vec::new();
    }
    // Position of each edge along the chain (quads, or mm) and the chain's length.
    let (pos, total): (Vec<f64>, f64) = if measured {
        let c: Vec<_> = ch.faces.iter().map(|&f| w.mesh.face_centroid(f)).collect();
        let mut cum = vec![0.0; n];
        for i in 1..n {
            cum[i] = cum[i - 1] + (c[i] - c[i - 1]).length();
        }
        let closing = if ch.closed { (c[0] - c[n - 1]).length() } else { 0.0 };
        let pos =
            (0..ne).map(|k| if k + 1 < n { 0.5 * (cum[k] + cum[k + 1]) } else { cum[n - 1] + 0.5 * closing }).collect();
        (pos, cum[n - 1] + closing)
    } else {
        ((0..ne).map(|k| k as f64 + 0.5).collect(), if ch.closed { n as f64 } else { (n - 1) as f64 + 1.0 })
    };
    let nearest = |t: f64| (0..ne).min_by(|&a, &b| (pos[a] - t).abs().total_cmp(&(pos[b] - t).abs())).unwrap_or(0);
    if ch.closed {
        let parts = parts.max(2);
        (0..parts).map(|j| nearest(pos[0] + total * j as f64 / parts as f64)).collect()
    } else {
        (1..parts).map(|j| nearest(total * j as f64 / parts as f64)).collect()
    }
}

/// Stack boundaries at the target edges of chain `chain`, each moved to the nearest free
/// boundary not already taken.
fn boundaries_at(view: &View, chain: usize, targets: &[usize]) -> Vec<usize> {
    let nb = view.boundaries.len();
    let ch = &view.chains[chain];
    let mut out: Vec<usize> = Vec::new();
    if nb == 0 {
        return out;
    }
    for (j, &k) in targets.iter().enumerate() {
        let target = if ch.faces.len() >= 2 {
            chain_edge_boundary(view, ch, k)
        } else {
            // a one-face chain crosses no boundary: spread over the stack instead
            ((j + 1) * (nb + 1) / (targets.len() + 1)).clamp(1, nb) - 1
        };
        if let Some(b) = nearest_free(target, &view.blocked, &out) {
            out.push(b);
        }
    }
    out.sort_unstable();
    out
}

/// Stack boundaries for `cuts` cuts at equal quad counts along `chain` (a transversal chain of
/// the view), each moved to the nearest free boundary.
pub(crate) fn equidistant_boundaries(w: &Work, view: &View, chain: usize, cuts: usize) -> Vec<usize> {
    if cuts == 0 {
        return Vec::new();
    }
    let ch = &view.chains[chain];
    let t = if ch.faces.len() >= 2 { targets(w, &as_open(ch), cuts + 1, false) } else { vec![0; cuts] };
    boundaries_at(view, chain, &t)
}

/// A chain counted as open: a closed chain's closing edge dropped (the stack of a feasible
/// patch never closes, so its chains' positions are counted from one end).
fn as_open(ch: &Chain) -> Chain {
    let mut edges = ch.edges.clone();
    edges.truncate(ch.faces.len().saturating_sub(1));
    Chain { faces: ch.faces.clone(), edges, closed: false }
}

/// Per target edge of strip `s`, its rung lines in order of distance from the target, free on
/// the other side (at most `max_candidates` per target; the first of each distinct from the
/// other targets' first). Lines along a crease of the other side ([`Work::reserve_crease_deg`])
/// come after all others.
fn lines_at(
    w: &Work,
    side: Family,
    view: &View,
    s: usize,
    targets: &[usize],
    max_candidates: usize,
) -> Vec<Vec<Vec<u32>>> {
    let strip = &view.strips[s];
    let ne = strip.edges.len();
    let mut firsts: Vec<usize> = Vec::new();
    let mut out = Vec::new();
    for &t in targets {
        let mut cands: Vec<(usize, Vec<u32>)> = Vec::new();
        let mut creases: Vec<(usize, Vec<u32>)> = Vec::new();
        for d in 0..ne {
            let mut idx = Vec::with_capacity(2);
            if strip.closed {
                idx.push((t + d) % ne);
                if d > 0 && 2 * d != ne {
                    idx.push((t + ne - d) % ne);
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
                let line = w.rung_line(side, strip.edges[i]);
                if line.blocked {
                    continue;
                }
                if line.crease_deg > w.reserve_crease_deg {
                    creases.push((i, line.edges));
                } else {
                    cands.push((i, line.edges));
                }
            }
            if cands.iter().filter(|(i, _)| !firsts.contains(i)).count() >= max_candidates {
                break;
            }
        }
        cands.extend(creases);
        // The first candidate should not repeat another target's first: move the nearest one
        // that does not to the front.
        if let Some(k) = cands.iter().position(|(i, _)| !firsts.contains(i)) {
            cands[..=k].rotate_right(1);
        }
        if let Some((i, _)) = cands.first() {
            firsts.push(*i);
        }
        cands.truncate(max_candidates.max(1));
        if !cands.is_empty() {
            out.push(cands.into_iter().map(|(_, l)| l).collect());
        }
    }
    out
}

/// The greedy across cuts of a patch: slabs between every free rung line of strip `s`, grown
/// and cut as late as they fit. `None` when the lines do not cut the patch into a row (or ring)
/// of slabs along the strip, so the caller falls back to equidistant lines.
fn greedy_lines(w: &mut Work, side: Family, view: &View, s: usize, bounds: &[f64; 3]) -> Option<Vec<Vec<u32>>> {
    let strip = &view.strips[s];
    let (l, ne) = (strip.faces.len(), strip.edges.len());
    if ne == 0 {
        return Some(Vec::new());
    }
    let all: Vec<(usize, super::work::Line)> =
        (0..ne).map(|i| (i, w.rung_line(side, strip.edges[i]))).filter(|(_, l)| !l.blocked).collect();
    // Lines along the other side's creases only when there is nothing else.
    let plain = all.iter().any(|(_, l)| l.crease_deg <= w.reserve_crease_deg);
    let mut lines: Vec<(usize, Vec<u32>)> = all
        .into_iter()
        .filter(|(_, l)| !plain || l.crease_deg <= w.reserve_crease_deg)
        .map(|(i, l)| (i, l.edges))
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
        acceptable(&m, bounds, CutKind::Across)
    };
    let cuts = greedy_1d(k, |_| true, &mut ok);
    let mut out: Vec<Vec<u32>> = start.map(|i| lines[i].1.clone()).into_iter().collect();
    out.extend(cuts.into_iter().map(|j| lines[bounds_lines[j]].1.clone()));
    Some(out)
}

/// At most this many candidate cut sets are measured per patch and round.
const MAX_CANDIDATES: usize = 24;

/// How a tentative set of cut lines would leave the patch: `None` when some part would not be
/// a simple stack; else (the pieces it should end in: Σ over its parts of Π over axes of
/// ⌈extent / bound⌉, its parts, the worst extent / bound ratio).
fn evaluate(
    w: &mut Work,
    side: Family,
    faces: &[u32],
    lines: &[Vec<u32>],
    bounds: &[f64; 3],
) -> Option<(usize, usize, f64)> {
    let s = side.index();
    let mut fresh: Vec<u32> = lines.iter().flatten().copied().filter(|&e| !w.cut[s][e as usize]).collect();
    fresh.sort_unstable();
    fresh.dedup();
    if fresh.is_empty() || fresh.iter().any(|&e| w.cut[1 - s][e as usize]) {
        return None;
    }
    w.apply(side, &fresh);
    w.clear_blocked_edges();
    let parts = w.components(side, faces);
    let mut result = Some((0usize, parts.len(), 0.0f64));
    for part in &parts {
        let view = w.view(side, part);
        if view.stack.is_none() {
            result = None;
            break;
        }
        let m = w.measure_view(side, &view);
        let e = m.principal.extents;
        let r = result.as_mut().expect("still some");
        r.0 += if pca::fits(&e, bounds) {
            1
        } else {
            // PCA extents underestimate what a curved part needs (an arc's chord is shorter
            // than the arc); its largest strip's and chain's lengths overestimate it.
            let (sf, sg) = w.largest(&view);
            let by_pca: usize = (0..3).map(|k| parts_needed(e[k], bounds[k])).product();
            let by_arcs = parts_needed(w.length(&view.strips[sf], side.other()), bounds[0])
                * parts_needed(w.length(&view.chains[sg], side), bounds[0]);
            by_pca.max((by_pca + by_arcs).div_ceil(2))
        };
        r.2 = (0..3).map(|k| e[k] / bounds[k]).fold(r.2, f64::max);
    }
    w.revert(side, &fresh);
    result
}

/// A candidate's score (see [`evaluate`]) and its lines.
type Scored = ((usize, usize, f64), Vec<Vec<u32>>);

/// The greedy plan (see the module docs): the lines of the best candidate.
#[allow(clippy::too_many_arguments)]
fn greedy_plan(
    w: &mut Work,
    side: Family,
    faces: &[u32],
    view: &View,
    (s_f, s_g): (usize, usize),
    (p0, q0): (usize, usize),
    bounds: &[f64; 3],
) -> Vec<Vec<u32>> {
    let mut candidates: Vec<Vec<Vec<u32>>> = Vec::new();
    // The one-kind sweeps: each piece grown as far as its axes of that kind fit.
    if q0 > 1 {
        let order = view.stack.clone().expect("a simple stack");
        let mut ok = |a: usize, b: usize| -> bool {
            let fs: Vec<u32> =
                order[a..=b].iter().flat_map(|&s| view.strips[s as usize].faces.iter().copied()).collect();
            let m = w.measure(side, &fs);
            acceptable(&m, bounds, CutKind::Stack)
        };
        let cuts = greedy_1d(order.len(), |j| !view.blocked[j], &mut ok);
        candidates.push(cuts.into_iter().map(|b| view.boundaries[b].clone()).collect());
    }
    if p0 > 1 {
        if let Some(lines) = greedy_lines(w, side, view, s_f, bounds) {
            candidates.push(lines);
        }
    }
    // Grids by measured length, in order of their number of parts, from the counts the PCA
    // extents call for up to those the strip's and chain's lengths call for.
    let p1 = parts_needed(w.length(&view.strips[s_f], side.other()), bounds[0]).clamp(p0 + 2, p0 + 12);
    let q1 = parts_needed(w.length(&view.chains[s_g], side), bounds[0]).clamp(q0 + 2, q0 + 12);
    let mut grids: Vec<(usize, usize)> = Vec::new();
    let ps: Vec<usize> = if p0 > 1 { (p0..=p1).collect() } else { vec![1, 2] };
    let qs: Vec<usize> = if q0 > 1 { (q0..=q1).collect() } else { vec![1, 2] };
    for &p in &ps {
        for &q in &qs {
            if p * q > 1 {
                grids.push((p, q));
            }
        }
    }
    grids.sort_by_key(|&(p, q)| (p * q, p.max(q), p));
    let mut best: Option<Scored> = None;
    let consider = |w: &mut Work, lines: Vec<Vec<u32>>, best: &mut Option<Scored>| {
        if lines.is_empty() {
            return;
        }
        if let Some(score) = evaluate(w, side, faces, &lines, bounds) {
            let better = match best {
                None => true,
                Some((b, _)) => (score.0, score.1) < (b.0, b.1) || ((score.0, score.1) == (b.0, b.1) && score.2 < b.2),
                // (expected pieces, parts, worst ratio), lexicographically
            };
            if better {
                *best = Some((score, lines));
            }
        }
    };
    // The paper's plan (equal quad counts), measured like the others.
    let mut paper: Vec<Vec<u32>> = Vec::new();
    if q0 > 1 {
        let cuts = equidistant_boundaries(w, view, s_g, q0 - 1);
        paper.extend(cuts.into_iter().map(|b| view.boundaries[b].clone()));
    }
    if p0 > 1 {
        let t = targets(w, &view.strips[s_f], p0, false);
        paper.extend(lines_at(w, side, view, s_f, &t, 1).into_iter().map(|mut c| c.swap_remove(0)));
    }
    candidates.push(paper);
    let mut tried = candidates.len();
    for lines in candidates {
        consider(w, lines, &mut best);
    }
    for (p, q) in grids {
        if tried >= MAX_CANDIDATES {
            break;
        }
        tried += 1;
        if let Some(((expected, _, _), _)) = &best {
            if p * q > *expected {
                break;
            }
        }
        let mut lines: Vec<Vec<u32>> = Vec::new();
        if p > 1 {
            let t = targets(w, &view.strips[s_f], p, true);
            lines.extend(lines_at(w, side, view, s_f, &t, 1).into_iter().map(|mut c| c.swap_remove(0)));
        }
        if q > 1 {
            let ch = as_open(&view.chains[s_g]);
            let t = targets(w, &ch, q, true);
            lines.extend(boundaries_at(view, s_g, &t).into_iter().map(|b| view.boundaries[b].clone()));
        }
        consider(w, lines, &mut best);
    }
    best.map(|(_, lines)| lines).unwrap_or_default()
}

/// For a stack that mixes closed strips (rings) and open ones: the free boundary nearest to the
/// middle (by faces) among those where it changes from one to the other, or the free boundary
/// nearest to such a change.
fn mixed_stack_cut(view: &View) -> Option<usize> {
    let order = view.stack.as_ref()?;
    let closed = |i: usize| view.strips[order[i] as usize].closed;
    let changes: Vec<usize> = (0..order.len().saturating_sub(1)).filter(|&i| closed(i) != closed(i + 1)).collect();
    if changes.is_empty() {
        return None;
    }
    let total = view.faces.len();
    let mut below = Vec::with_capacity(order.len());
    let mut acc = 0usize;
    for &s in order {
        acc += view.strips[s as usize].faces.len();
        below.push(acc);
    }
    let best = *changes.iter().min_by_key(|&&i| (2 * below[i]).abs_diff(total))?;
    nearest_free(best, &view.blocked, &[])
}

/// One round of the size cut on one patch.
pub(crate) fn size_patch(w: &mut Work, side: Family, faces: &[u32], bounds: &[f64; 3], strategy: Strategy) -> Outcome {
    let view = w.view(side, faces);
    let m = w.measure_view(side, &view);
    let ext = m.principal.extents;
    let violated: Vec<usize> = (0..3).filter(|&k| !pca::within(ext[k], bounds[k])).collect();
    let Some(&first) = violated.first() else { return Outcome::Fits };
    let block = |why: String, refine_helps: bool| {
        Outcome::Blocked(Block {
            side,
            first_face: faces[0],
            faces: faces.len(),
            what: BlockKind::Size { axis: first, extent_mm: ext[first], bound_mm: bounds[first] },
            why,
            refine_helps,
        })
    };
    if view.stack.is_none() {
        return block("its strips do not stack in a simple path".into(), false);
    }
    let (s_f, s_g) = w.largest(&view);
    // The matched kind, unless it is impossible here and the other is not.
    let can_stack = view.strips.len() > 1;
    let can_across = !view.strips[s_f].edges.is_empty();
    let kinds = m.kinds.map(|k| match k {
        CutKind::Stack if !can_stack && can_across => CutKind::Across,
        CutKind::Across if !can_across && can_stack => CutKind::Stack,
        k => k,
    });
    let need =
        |kind: CutKind| violated.iter().filter(|&&k| kinds[k] == kind).map(|&k| parts_needed(ext[k], bounds[k])).max();

    // The paper's rule: equidistant stack cuts along the longest strip's neighbours, then rung
    // lines at equal arc length along the longest strip.
    let paper_plan = |w: &Work| {
        let mut plan: Vec<Vec<Vec<u32>>> = Vec::new();
        if let Some(parts) = need(CutKind::Stack) {
            let cuts = equidistant_boundaries(w, &view, s_g, parts - 1);
            plan.extend(cuts.into_iter().map(|b| vec![view.boundaries[b].clone()]));
        }
        if let Some(parts) = need(CutKind::Across) {
            let t = targets(w, &view.strips[s_f], parts, false);
            plan.extend(lines_at(w, side, &view, s_f, &t, 8));
        }
        plan
    };

    // Per cut: candidate lines, best first.
    let mut plan: Vec<Vec<Vec<u32>>> = Vec::new();
    let transition = mixed_stack_cut(&view);
    if let (Some(_), Some(b)) = (need(CutKind::Across), transition) {
        // A rung line only opens the rings of a stack that mixes rings and open strips, so the
        // patch would stay one piece with a branching stack: cut the stack apart first.
        plan.push(vec![view.boundaries[b].clone()]);
    } else {
        match strategy {
            Strategy::Paper => plan = paper_plan(w),
            Strategy::Greedy => {
                let p0 = need(CutKind::Across).unwrap_or(1);
                let q0 = need(CutKind::Stack).unwrap_or(1);
                let lines = if (p0 > 1 && can_across) || (q0 > 1 && can_stack) {
                    greedy_plan(w, side, faces, &view, (s_f, s_g), (p0, q0), bounds)
                } else {
                    Vec::new()
                };
                if lines.is_empty() {
                    // Nothing the search could evaluate (every part infeasible): the paper's plan.
                    plan = paper_plan(w);
                } else {
                    plan.extend(lines.into_iter().map(|l| vec![l]));
                }
            }
        }
    }
    if plan.is_empty() {
        let why = match kinds[first] {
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
        return block(why, true);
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
        block("no cut line keeps its parts simple stacks".into(), true)
    }
}
