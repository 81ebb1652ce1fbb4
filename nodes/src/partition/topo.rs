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
//! 4. **Seams**: while some patch's strips do not form a simple path (a cyclic stack on a tube
//!    or an annulus, stacks around a handle, a strip adjacent to itself, a strip with three or
//!    more neighbours), cut whole shared side-edge runs between adjacent strips: per patch, the
//!    strip pairs are taken from the most expensive to cut to the cheapest (cost = number of
//!    shared side edges, with an edge the other side has already cut counted as more than all
//!    others together) and kept, greedily, while they keep every strip at ≤ 2 neighbours and
//!    close no cycle (a maximum-weight linear forest); every pair not kept, and every
//!    self-adjacency, is cut. One seam opens a cycle and stays inside one piece; a seam that
//!    breaks a branch splits the patch. Each round is followed by re-deriving the patches; in
//!    practice one round suffices, and after [`MAX_ROUNDS`] the cut fails with
//!    [`TopoError::NotConverged`] naming the patch.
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

use super::derive::{analyse, Analysis};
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
            if let Some(p) = analyses[k].patch_is_path.iter().position(|ok| !ok) {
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
        // (a, b, reason) for every strip pair to separate.
        let mut chosen: Vec<(u32, u32, SeamReason)> = Vec::new();
        for p in 0..an.patch_faces.len() {
            if !an.patch_is_path[p] {
                choose_seams(&an, p, mesh.num_edges(), &mut local, &mut chosen);
            }
        }
        if chosen.is_empty() {
            return Ok((seams, an));
        }
        chosen.sort_unstable_by_key(|&(a, b, _)| (a, b));
        let mut edges: Vec<Vec<u32>> = vec![Vec::new(); chosen.len()];
        for (e, &fam) in mesh.edge_family.iter().enumerate() {
            if fam != family || cuts.is_cut(e as u32) {
                continue;
            }
            let (h, Some(t)) = mesh.edge_half_edges(e as u32) else { continue };
            let (sa, sb) = (an.face_strip[mesh.face(h) as usize], an.face_strip[mesh.face(t) as usize]);
            let key = (sa.min(sb), sa.max(sb));
            if let Ok(i) = chosen.binary_search_by_key(&key, |&(a, b, _)| (a, b)) {
                edges[i].push(e as u32);
            }
        }
        for ((_, _, reason), edges) in chosen.into_iter().zip(edges) {
            for &e in &edges {
                cuts.cut(e, CutOrigin::Seam);
            }
            seams.push(Seam { edges, reason });
        }
    }
    let an = analyse(mesh, family, &cuts.mask, None);
    match an.patch_is_path.iter().position(|ok| !ok) {
        None => Ok((seams, an)),
        Some(p) => Err(not_converged(&an, family, p, MAX_ROUNDS)),
    }
}

/// The strip pairs of patch `p` to cut so that what is left is a linear forest (see the module
/// docs), appended to `chosen`. `local` is scratch space of one slot per strip.
fn choose_seams(an: &Analysis, p: usize, n_edges: usize, local: &mut [u32], chosen: &mut Vec<(u32, u32, SeamReason)>) {
    let members = &an.patch_order[p];
    for (i, &s) in members.iter().enumerate() {
        local[s as usize] = i as u32;
    }
    let mut pairs: Vec<_> = an.patch_adjacency(p).to_vec();
    for x in pairs.iter().filter(|x| x.a == x.b) {
        chosen.push((x.a, x.b, SeamReason::SelfAdjacent));
    }
    pairs.retain(|x| x.a != x.b);
    pairs.sort_by_key(|x| (std::cmp::Reverse(seam_cost(x.count, x.shared, n_edges)), x.a, x.b));
    let mut parent: Vec<u32> = (0..members.len() as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    let mut degree = vec![0u8; members.len()];
    for x in pairs {
        let (la, lb) = (local[x.a as usize], local[x.b as usize]);
        let (ra, rb) = (find(&mut parent, la), find(&mut parent, lb));
        if ra == rb {
            chosen.push((x.a, x.b, SeamReason::Cycle));
        } else if degree[la as usize] >= 2 || degree[lb as usize] >= 2 {
            chosen.push((x.a, x.b, SeamReason::Branch));
        } else {
            parent[ra.max(rb) as usize] = ra.min(rb);
            degree[la as usize] += 1;
            degree[lb as usize] += 1;
        }
    }
}

/// Why patch `p` of `an` is not a simple stack, in words.
pub(crate) fn why_not_a_path(an: &Analysis, p: usize) -> String {
    let adj = an.patch_adjacency(p);
    if let Some(x) = adj.iter().find(|x| x.a == x.b) {
        let f = an.strips[x.a as usize].faces[0];
        return format!("the strip through face {f} is adjacent to itself along {} side edges", x.count);
    }
    let mut degree = std::collections::BTreeMap::new();
    for x in adj {
        *degree.entry(x.a).or_insert(0u32) += 1;
        *degree.entry(x.b).or_insert(0u32) += 1;
    }
    if let Some((&s, &d)) = degree.iter().find(|(_, &d)| d > 2) {
        let f = an.strips[s as usize].faces[0];
        return format!("the strip through face {f} has {d} neighbouring strips (a branching stack)");
    }
    format!("its {} strips and {} adjacencies close a cycle", an.patch_order[p].len(), adj.len())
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
