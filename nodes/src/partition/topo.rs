//! The topological cut (paper Section 4.1, Fig. 4; the design brief's settled reading).
//!
//! For side U (mirror everything for V; "U-coloured" is the side's own colour, "V-coloured" the
//! transversal one):
//!
//! 1. **D6, D8, …** (interior valence ≠ 4, ≠ 2), by vertex: every U-coloured separatrix (the
//!    outgoing U-coloured edges, which alternate with V-coloured ones around the vertex) is
//!    traced straight on until the boundary, another singularity, an edge already cut on this
//!    side (head-on, or a T-junction on either side edge), or until it closes (see `trace`).
//!    These cuts run parallel to the U strips and never cross one.
//! 2. **D2**, by vertex: its U-coloured separatrix in full.
//! 3. **D2**, by vertex: its transversal (V-coloured) separatrix for only `d_q` edges; if that
//!    stub reaches a regular interior vertex q at distance `d_q`, the cut C_U through q
//!    perpendicular to it (q's two U-coloured edges, both ways), traced like a separatrix. The
//!    stub cuts the strip that turns around the D2 (the "self-incident strip"); C_U stops the
//!    stub's region from branching into the strips above. Side V cuts the D2's V separatrix in
//!    full and its U one for `d_q` edges, so the sides share at most `d_q` edges per separatrix
//!    (the paper's cyan overlap): [`D2Overlap`].
//! 4. **Seams**: while some patch's strips are not a simple stack (the rule of `stack`: a
//!    cyclic stack on a tube or an annulus, stacks around a handle, a strip adjacent to itself,
//!    a strip with three or more neighbours, or a stack that folds back, with both neighbours of
//!    a strip on one of its sides), cut whole shared side-edge runs between the sides of adjacent
//!    strips. Per patch, on the graph of its strips' sides (an edge per pair of sides that touch,
//!    its cost the number of shared side edges, an edge the other side has already cut counting
//!    as more than all others together): every self-adjacency is cut; at each strip side touched
//!    by more than one strip, every choice of the one to keep is tried (when there are at most
//!    4,096 combinations), and each cycle of strips left is opened at its cheapest pair; the
//!    choice leaving the fewest pieces, then the cheapest, wins. With more crowded sides than
//!    that, a greedy maximum-weight linear forest (pairs kept from the most expensive down while
//!    each side keeps at most one neighbour and no cycle closes) decides instead. What is kept
//!    then alternates sides along every path of strips, which is what a stack needs. One seam
//!    opens a cycle and stays inside one piece; a seam that breaks a branch or a fold may split
//!    the patch. Each round is followed by re-deriving the patches; in practice one round
//!    suffices, and after [`MAX_ROUNDS`] the cut fails with [`TopoError::NotConverged`] naming
//!    the patch.
//! 5. **Closed strips** (rings) stacked in a line are printable as closed paths, like a vase,
//!    and are left alone by default. With [`TopoOptions::cut_closed_strips`], every closed strip
//!    gets one rung cut, so it prints as an open path starting and ending at the cut: a cut
//!    *across* the strip, of the transversal colour. The rung cuts of a stack are lined up along
//!    one transversal edge line where they can be (each strip's cut continues the previous
//!    strip's straight on), so a stack of rings opens into one sheet along one slit, and they
//!    avoid edges cut on the other side (the other side's transversal-coloured cuts are its own
//!    separatrices and seams, which are known by then). The patch stays one piece.
//!
//! Sides are cut independently in steps 1–3; side U's seams are chosen knowing side V's
//! separatrix cuts, side V's seams knowing all of side U's cuts. Shared edges outside the D2
//! overlaps are reported in [`Partition::shared_edges_report`] with what cut them on each side.
//!
//! This module does not cut for size or angle and does not judge feasibility (see `check`).

use std::sync::Arc;

use crate::mesh::{Family, SdqMesh};

use super::derive::{analyse, Adj, Analysis, SideKey};
use super::stack::StackDefect;
use super::trace::{line_edges, trace, SideCuts, TraceEnd};
use super::{CutOrigin, D2Overlap, Partition, PartitionError, Seam, SeamReason, SharedEdge};

/// How many rounds of seams (each followed by re-deriving the patches) are tried before
/// giving up.
pub const MAX_ROUNDS: u32 = 8;

/// The largest `d_q` accepted.
pub const MAX_D_Q: u32 = 1 << 16;

/// Parameters of [`topological_cut`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct TopoOptions {
    /// Distance, in edges, from a D2 vertex at which the transversal cuts C_U / C_V interrupt
    /// its transversal separatrices; the sides share at most this many edges per separatrix.
    /// At least 1.
    pub d_q: u32,
    /// Open every closed strip with one rung cut (see the module docs). Default off: stacked
    /// rings print as closed paths.
    pub cut_closed_strips: bool,
}

impl Default for TopoOptions {
    fn default() -> Self {
        TopoOptions { d_q: 3, cut_closed_strips: false }
    }
}

/// Why the topological cut failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TopoError {
    #[error("topological cut: d_q must be in 1..={MAX_D_Q} (edges from a D2 vertex), got {d_q}")]
    InvalidDq { d_q: u32 },
    #[error(
        "topological cut, side {side:?}: patch {patch} ({faces} faces, lowest face {first_face}) is still not a \
         simple stack of strips after {rounds} rounds of seams: {why}"
    )]
    NotConverged { side: Family, patch: u32, faces: usize, first_face: u32, rounds: u32, why: String },
    #[error(transparent)]
    Partition(#[from] PartitionError),
}

/// Cuts both sides of `mesh` into patches whose strips stack in one sequence (see the module
/// docs for the rules).
pub fn topological_cut(mesh: &Arc<SdqMesh>, opts: &TopoOptions) -> Result<Partition, TopoError> {
    if !(1..=MAX_D_Q).contains(&opts.d_q) {
        return Err(TopoError::InvalidDq { d_q: opts.d_q });
    }
    let n_e = mesh.num_edges();
    let mut cuts = [SideCuts::new(n_e), SideCuts::new(n_e)];
    for family in Family::BOTH {
        separatrix_cuts(mesh, family, opts.d_q, &mut cuts[family.index()]);
    }
    let mut seams: [Vec<Seam>; 2] = [Vec::new(), Vec::new()];
    let mut analyses: Vec<Analysis> = Vec::with_capacity(2);
    for family in Family::BOTH {
        let [u, v] = &mut cuts;
        let (own, other) = if family == Family::U { (u, &*v) } else { (v, &*u) };
        let (side_seams, analysis) = add_seams(mesh, family, own, &other.mask)?;
        seams[family.index()] = side_seams;
        analyses.push(analysis);
    }
    if opts.cut_closed_strips {
        // Both sides' rung cuts avoid the other side's cuts as they were before this step
        // (a side's rung cuts have the other colour from the other side's, so they never meet).
        let before = [cuts[0].mask.clone(), cuts[1].mask.clone()];
        for family in Family::BOTH {
            let k = family.index();
            let extra = open_closed_strips(mesh, family, &analyses[k], &mut cuts[k], &before[1 - k]);
            seams[k].extend(extra);
            analyses[k] = analyse(mesh, family, &cuts[k].mask, None);
            if let Some(p) = analyses[k].patch_defect.iter().position(Option::is_some) {
                return Err(not_converged(&analyses[k], family, p, MAX_ROUNDS));
            }
        }
    }

    let [cu, cv] = cuts;
    let masks = [cu.mask, cv.mask];
    let origins = [cu.origin, cv.origin];
    let analyses: [Analysis; 2] = analyses.try_into().unwrap_or_else(|_| unreachable!("two sides"));
    let mut p = Partition::assemble(mesh, analyses, &masks, seams);
    p.d2_overlaps = d2_overlaps(mesh, &p.shared_edges, opts.d_q);
    let mut in_overlap: Vec<u32> = p.d2_overlaps.iter().flat_map(|o| o.shared_edges.iter().copied()).collect();
    in_overlap.sort_unstable();
    p.shared_edges_report = p
        .shared_edges
        .iter()
        .filter(|e| in_overlap.binary_search(e).is_err())
        .map(|&edge| SharedEdge {
            edge,
            origins: [0, 1].map(|k| origins[k][edge as usize].unwrap_or(CutOrigin::Given)),
        })
        .collect();
    Ok(p)
}

/// The outgoing half-edges of `v` whose edges have `family`'s colour.
fn outgoing_of(mesh: &SdqMesh, v: u32, family: Family) -> Vec<u32> {
    mesh.outgoing(v).filter(|&h| mesh.edge_family[mesh.edge(h) as usize] == family).collect()
}

/// Steps 1–3 of the module docs for one side.
fn separatrix_cuts(mesh: &SdqMesh, family: Family, d_q: u32, cuts: &mut SideCuts) {
    let transversal = family.other();
    for s in mesh.singularities.iter().filter(|s| s.valence != 2) {
        for h in outgoing_of(mesh, s.vertex, family) {
            trace(mesh, cuts, h, None, CutOrigin::Separatrix { vertex: s.vertex });
        }
    }
    let d2s: Vec<u32> = mesh.singularities.iter().filter(|s| s.valence == 2).map(|s| s.vertex).collect();
    for &v in &d2s {
        for h in outgoing_of(mesh, v, family) {
            trace(mesh, cuts, h, None, CutOrigin::Separatrix { vertex: v });
        }
    }
    for &v in &d2s {
        for h in outgoing_of(mesh, v, transversal) {
            let (end, _) = trace(mesh, cuts, h, Some(d_q), CutOrigin::D2Transversal { vertex: v });
            if let TraceEnd::Length(q) = end {
                for h2 in outgoing_of(mesh, q, family) {
                    trace(mesh, cuts, h2, None, CutOrigin::D2Perpendicular { vertex: v });
                }
            }
        }
    }
}

/// A cost that makes one edge already cut on the other side weigh more than all plain edges.
fn seam_cost(count: u32, shared: u32, n_edges: usize) -> u64 {
    count as u64 + shared as u64 * (n_edges as u64 + 1)
}

/// Step 4 of the module docs for one side: seams until every patch is a simple stack. Returns
/// the seams and the analysis of the side as it is then.
fn add_seams(
    mesh: &SdqMesh,
    family: Family,
    cuts: &mut SideCuts,
    other: &[bool],
) -> Result<(Vec<Seam>, Analysis), TopoError> {
    let mut seams = Vec::new();
    let mut local = Vec::new();
    for _round in 0..MAX_ROUNDS {
        let an = analyse(mesh, family, &cuts.mask, Some(other));
        local.clear();
        local.resize(an.strips.len(), u32::MAX);
        // (strip sides, reason) for every touching pair of strip sides to separate.
        let mut chosen: Vec<(SideKey, SeamReason)> = Vec::new();
        for p in 0..an.patch_faces.len() {
            if !an.patch_is_stack(p) {
                choose_seams(&an, p, mesh.num_edges(), &mut local, &mut chosen);
            }
        }
        if chosen.is_empty() {
            return Ok((seams, an));
        }
        chosen.sort_unstable_by_key(|&(key, _)| key);
        let mut edges: Vec<Vec<u32>> = vec![Vec::new(); chosen.len()];
        for (e, &fam) in mesh.edge_family.iter().enumerate() {
            if fam != family || cuts.is_cut(e as u32) {
                continue;
            }
            let (h, Some(t)) = mesh.edge_half_edges(e as u32) else { continue };
            let (sa, sb) = (an.face_strip[mesh.face(h) as usize], an.face_strip[mesh.face(t) as usize]);
            let key = Adj::key(sa, mesh.strip_side(family, h), sb, mesh.strip_side(family, t));
            if let Ok(i) = chosen.binary_search_by_key(&key, |&(k, _)| k) {
                edges[i].push(e as u32);
            }
        }
        for ((_, reason), edges) in chosen.into_iter().zip(edges) {
            for &e in &edges {
                cuts.cut(e, CutOrigin::Seam);
            }
            seams.push(Seam { edges, reason });
        }
    }
    let an = analyse(mesh, family, &cuts.mask, None);
    match an.patch_defect.iter().position(Option::is_some) {
        None => Ok((seams, an)),
        Some(p) => Err(not_converged(&an, family, p, MAX_ROUNDS)),
    }
}

/// The most combinations of kept edges at crowded strip sides [`choose_seams`] tries
/// exhaustively.
const MAX_COMBINATIONS: u64 = 4096;

/// The touching strip sides of patch `p` to cut so that what is left is a linear forest of
/// strips that alternates sides (see the module docs), appended to `chosen`. `local` is scratch
/// space of one slot per strip.
fn choose_seams(an: &Analysis, p: usize, n_edges: usize, local: &mut [u32], chosen: &mut Vec<(SideKey, SeamReason)>) {
    let members = &an.patch_order[p];
    for (i, &s) in members.iter().enumerate() {
        local[s as usize] = i as u32;
    }
    let key = |x: &Adj| (x.a, x.side_a, x.b, x.side_b);
    let adjacency = an.patch_adjacency(p);
    for x in adjacency.iter().filter(|x| x.a == x.b) {
        chosen.push((key(x), SeamReason::SelfAdjacent));
    }
    // Local edges between strip sides (port 2·strip + side), with their cost.
    let between: Vec<&Adj> = adjacency.iter().filter(|x| x.a != x.b).collect();
    let port = |strip: u32, side: u8| 2 * local[strip as usize] + side as u32;
    let edges: Vec<(u32, u32, u64)> = between
        .iter()
        .map(|x| (port(x.a, x.side_a), port(x.b, x.side_b), seam_cost(x.count, x.shared, n_edges)))
        .collect();
    let cuts = best_linear_forest(members.len(), &edges).unwrap_or_else(|| greedy_linear_forest(members.len(), &edges));
    for (e, reason) in cuts {
        chosen.push((key(between[e]), reason));
    }
}

/// Union–find with path halving.
fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// The edges to cut (by index, with why) so that `n` strips joined by `edges` between their
/// sides (ports `2·strip + side`, with a cost) become a linear forest in which every strip side
/// keeps at most one neighbour, with as few paths (pieces) as possible, then as cheap a cut as
/// possible: every way of keeping one edge at each side touched by several is tried, and each
/// cycle of strips left is opened at its cheapest edge. `None` when there are too many ways.
fn best_linear_forest(n: usize, edges: &[(u32, u32, u64)]) -> Option<Vec<(usize, SeamReason)>> {
    let mut incident: Vec<Vec<usize>> = vec![Vec::new(); 2 * n];
    for (e, &(a, b, _)) in edges.iter().enumerate() {
        incident[a as usize].push(e);
        incident[b as usize].push(e);
    }
    let junctions: Vec<usize> = (0..2 * n).filter(|&port| incident[port].len() > 1).collect();
    let mut combinations: u64 = 1;
    for &j in &junctions {
        combinations = combinations.checked_mul(incident[j].len() as u64)?;
        if combinations > MAX_COMBINATIONS {
            return None;
        }
    }
    if combinations.saturating_mul((n + edges.len()) as u64) > 20_000_000 {
        return None;
    }
    // For combination `c`, which edges the junctions drop: each keeps one of its edges.
    let dropped = |mut c: u64, drop: &mut Vec<bool>| {
        drop.iter_mut().for_each(|d| *d = false);
        for &j in &junctions {
            let inc = &incident[j];
            let keep = (c % inc.len() as u64) as usize;
            c /= inc.len() as u64;
            for (i, &e) in inc.iter().enumerate() {
                if i != keep {
                    drop[e] = true;
                }
            }
        }
    };
    let strip = |port: u32| port / 2;
    // Components, then cut cost, of the forest left by `drop`; with each cycle's cheapest edge.
    let evaluate = |drop: &[bool], parent: &mut Vec<u32>, cheapest: &mut Vec<Option<usize>>, cyclic: &mut Vec<bool>| {
        parent.clear();
        parent.extend(0..n as u32);
        cheapest.clear();
        cheapest.resize(n, None);
        cyclic.clear();
        cyclic.resize(n, false);
        let mut cost = 0u64;
        let mut components = n;
        let better = |a: Option<usize>, b: Option<usize>| match (a, b) {
            (Some(x), Some(y)) => Some(if (edges[y].2, y) < (edges[x].2, x) { y } else { x }),
            (x, None) => x,
            (None, y) => y,
        };
        for (e, &(a, b, c)) in edges.iter().enumerate() {
            if drop[e] {
                cost += c;
                continue;
            }
            let (ra, rb) = (find(parent, strip(a)), find(parent, strip(b)));
            if ra == rb {
                cyclic[ra as usize] = true;
                cheapest[ra as usize] = better(cheapest[ra as usize], Some(e));
            } else {
                let (lo, hi) = (ra.min(rb), ra.max(rb));
                parent[hi as usize] = lo;
                cheapest[lo as usize] = better(better(cheapest[lo as usize], cheapest[hi as usize]), Some(e));
                cyclic[lo as usize] |= cyclic[hi as usize];
                components -= 1;
            }
        }
        for v in 0..n {
            if parent[v] == v as u32 && cyclic[v] {
                cost += edges[cheapest[v].expect("a cycle has an edge")].2;
            }
        }
        (components, cost)
    };
    let (mut drop, mut parent, mut cheapest, mut cyclic) =
        (vec![false; edges.len()], Vec::new(), Vec::new(), Vec::new());
    let mut best: Option<((usize, u64), u64)> = None;
    for c in 0..combinations {
        dropped(c, &mut drop);
        let key = evaluate(&drop, &mut parent, &mut cheapest, &mut cyclic);
        if best.is_none_or(|(k, _)| key < k) {
            best = Some((key, c));
        }
    }
    let (_, c) = best?;
    dropped(c, &mut drop);
    evaluate(&drop, &mut parent, &mut cheapest, &mut cyclic);
    let mut cuts: Vec<(usize, SeamReason)> =
        (0..edges.len()).filter(|&e| drop[e]).map(|e| (e, SeamReason::Branch)).collect();
    for v in 0..n {
        if parent[v] == v as u32 && cyclic[v] {
            cuts.push((cheapest[v].expect("a cycle has an edge"), SeamReason::Cycle));
        }
    }
    Some(cuts)
}

/// The fallback of [`best_linear_forest`] for graphs with many crowded strip sides: edges from
/// the most expensive to cut to the cheapest are kept while both their strip sides are still free
/// and they close no cycle of strips (a maximum-weight linear forest, greedily); the others are
/// cut.
fn greedy_linear_forest(n: usize, edges: &[(u32, u32, u64)]) -> Vec<(usize, SeamReason)> {
    let mut order: Vec<usize> = (0..edges.len()).collect();
    order.sort_by_key(|&e| (std::cmp::Reverse(edges[e].2), e));
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let mut taken = vec![false; 2 * n];
    let mut cuts = Vec::new();
    for e in order {
        let (a, b, _) = edges[e];
        let (ra, rb) = (find(&mut parent, a / 2), find(&mut parent, b / 2));
        if ra == rb {
            cuts.push((e, SeamReason::Cycle));
        } else if taken[a as usize] || taken[b as usize] {
            cuts.push((e, SeamReason::Branch));
        } else {
            parent[ra.max(rb) as usize] = ra.min(rb);
            taken[a as usize] = true;
            taken[b as usize] = true;
        }
    }
    cuts
}

/// Why patch `p` of `an` is not a simple stack, in words.
pub(crate) fn why_not_a_path(an: &Analysis, p: usize) -> String {
    let face = |s: u32| an.strips[s as usize].faces[0];
    let adj = an.patch_adjacency(p);
    match an.patch_defect[p] {
        None => "it is a simple stack".to_string(),
        Some(StackDefect::SelfAdjacent { strip, edge }) => {
            format!("the strip through face {} is adjacent to itself across edge {edge}", face(strip))
        }
        Some(StackDefect::FoldsBack { strip, .. }) => format!(
            "the strips before and after the strip through face {} both touch it on one side (the stack folds back)",
            face(strip)
        ),
        Some(StackDefect::Wraps { strip, neighbour }) => format!(
            "the strip through face {} touches the strip through face {} on both of its sides",
            face(neighbour),
            face(strip)
        ),
        Some(StackDefect::NotConsecutive { .. } | StackDefect::Gap { .. }) => {
            let mut neighbours = std::collections::BTreeMap::<u32, Vec<u32>>::new();
            for x in adj.iter().filter(|x| x.a != x.b) {
                neighbours.entry(x.a).or_default().push(x.b);
                neighbours.entry(x.b).or_default().push(x.a);
            }
            let branching = neighbours.iter_mut().find_map(|(&s, list)| {
                list.sort_unstable();
                list.dedup();
                (list.len() > 2).then_some((s, list.len()))
            });
            match branching {
                Some((s, d)) => {
                    format!("the strip through face {} has {d} neighbouring strips (a branching stack)", face(s))
                }
                None => format!("its {} strips and {} adjacencies close a cycle", an.patch_order[p].len(), adj.len()),
            }
        }
    }
}

fn not_converged(an: &Analysis, side: Family, p: usize, rounds: u32) -> TopoError {
    TopoError::NotConverged {
        side,
        patch: p as u32,
        faces: an.patch_faces[p].len(),
        first_face: an.patch_faces[p][0],
        rounds,
        why: why_not_a_path(an, p),
    }
}

/// Step 5 of the module docs for one side: one rung cut per closed strip, lined up per stack.
fn open_closed_strips(mesh: &SdqMesh, family: Family, an: &Analysis, cuts: &mut SideCuts, other: &[bool]) -> Vec<Seam> {
    let mut seams = Vec::new();
    for order in &an.patch_order {
        let mut edges = Vec::new();
        let mut prev: Option<u32> = None;
        for &s in order {
            let seg = &an.strips[s as usize];
            if !seg.closed {
                prev = None;
                continue;
            }
            let rungs = &mesh.strips(family)[seg.mesh_strip as usize].rungs;
            let free = |e: &u32| !other[*e as usize];
            let along = prev.and_then(|r| continue_rung(mesh, r, s, &an.face_strip)).filter(free);
            let rung = along.or_else(|| rungs.iter().copied().find(free)).unwrap_or(rungs[0]);
            cuts.cut(rung, CutOrigin::ClosedStrip);
            edges.push(rung);
            prev = Some(rung);
        }
        if !edges.is_empty() {
            edges.sort_unstable();
            seams.push(Seam { edges, reason: SeamReason::ClosedStrip });
        }
    }
    seams
}

/// The rung of strip `s` that continues rung edge `r` straight on through one of its ends.
fn continue_rung(mesh: &SdqMesh, r: u32, s: u32, face_strip: &[u32]) -> Option<u32> {
    let (h, t) = mesh.edge_half_edges(r);
    [Some(h), t].into_iter().flatten().find_map(|h| {
        let h2 = mesh.straight(h)?;
        let t2 = mesh.twin(h2)?;
        (face_strip[mesh.face(h2) as usize] == s && face_strip[mesh.face(t2) as usize] == s).then(|| mesh.edge(h2))
    })
}

/// Per D2 vertex, the shared edges within `d_q` edges of it along each of its separatrices.
pub(crate) fn d2_overlaps(mesh: &SdqMesh, shared_edges: &[u32], d_q: u32) -> Vec<D2Overlap> {
    let mut out = Vec::new();
    for s in mesh.singularities.iter().filter(|s| s.valence == 2) {
        let mut overlap = D2Overlap { vertex: s.vertex, shared_edges: Vec::new(), per_separatrix: [0, 0] };
        for family in Family::BOTH {
            for h in outgoing_of(mesh, s.vertex, family) {
                // A straight line never repeats an edge, and the two separatrices have
                // different colours, so nothing is counted twice.
                for e in line_edges(mesh, h, d_q) {
                    if shared_edges.binary_search(&e).is_ok() {
                        overlap.shared_edges.push(e);
                        overlap.per_separatrix[family.index()] += 1;
                    }
                }
            }
        }
        overlap.shared_edges.sort_unstable();
        overlap.shared_edges.dedup();
        out.push(overlap);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The port of a strip's side.
    const fn port(strip: u32, side: u32) -> u32 {
        2 * strip + side
    }

    /// A cycle 1-2-3-5-4-1 with a pendant 0 on 1 (on the side of 1 that also touches 4), listed
    /// so that a greedy choice keeps the cycle's edges at 1 first and has to cut the pendant off.
    const EDGES: [(u32, u32, u64); 6] = [
        (port(1, 0), port(2, 0), 5),
        (port(1, 1), port(4, 0), 5),
        (port(2, 1), port(3, 0), 5),
        (port(3, 1), port(5, 0), 5),
        (port(4, 1), port(5, 1), 5),
        (port(0, 0), port(1, 1), 5),
    ];

    #[test]
    fn the_best_linear_forest_keeps_one_path_where_a_greedy_one_leaves_two() {
        let best = best_linear_forest(6, &EDGES).unwrap();
        assert_eq!(best, [(1, SeamReason::Branch)], "cut 1-4: the path 0-1-2-3-5-4");
        let greedy = greedy_linear_forest(6, &EDGES);
        assert_eq!(greedy.len(), 2, "{greedy:?}");
    }

    #[test]
    fn a_pure_cycle_is_opened_at_its_cheapest_pair() {
        let ring = [
            (port(0, 1), port(1, 0), 4),
            (port(1, 1), port(2, 0), 2),
            (port(2, 1), port(3, 0), 4),
            (port(3, 1), port(0, 0), 4),
        ];
        assert_eq!(best_linear_forest(4, &ring).unwrap(), [(1, SeamReason::Cycle)]);
        let path = [(port(0, 1), port(1, 0), 1), (port(1, 1), port(2, 0), 1)];
        assert!(best_linear_forest(3, &path).unwrap().is_empty());
    }

    #[test]
    fn two_neighbours_on_one_side_keep_only_one_of_them() {
        // Strip 1 has 0 and 2 both on its side 1: a path of neighbours, but a fold.
        let fold = [(port(0, 0), port(1, 1), 3), (port(1, 1), port(2, 0), 2)];
        assert_eq!(best_linear_forest(3, &fold).unwrap(), [(1, SeamReason::Branch)]);
        assert_eq!(greedy_linear_forest(3, &fold), [(1, SeamReason::Branch)]);
    }

    #[test]
    fn too_many_crowded_sides_fall_back_to_the_greedy_choice() {
        // A comb: a spine of 40 strips, each with a tooth on the side it touches the strip
        // before it with: 38 crowded sides, 2^38 choices.
        let mut edges: Vec<(u32, u32, u64)> = (0..39).map(|i| (port(i, 1), port(i + 1, 0), 10)).collect();
        edges.extend((0..40).map(|i| (port(i, if i == 39 { 1 } else { 0 }), port(40 + i, 0), 1)));
        assert!(best_linear_forest(80, &edges).is_none());
        let cuts = greedy_linear_forest(80, &edges);
        assert_eq!(cuts.len(), 38, "every inner tooth is cut, the spine kept");
    }
}
