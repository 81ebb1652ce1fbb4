//! Tolerances for assembly (the paper's Section 4.3, Fig. 6b): on one side (default V), one
//! strip is removed along every boundary between two of its patches, so neighbouring pieces
//! leave a gap of one strip between them and fit together despite print inaccuracies.
//!
//! **Which faces.** For a boundary between pieces P and Q of the chosen side, the strip along
//! it in P is the row of P's faces that have an edge on that boundary: for a boundary along the
//! strips (a topological cut) a part or the whole of P's first or last strip; for a boundary
//! across them (a size or angle cut) the end face of each strip that reaches it. Only one of the
//! two pieces gives a strip: the one left with fewer unsupported faces (faces of a strip with no
//! neighbour in the strip below: removing part of a strip that another stands on leaves an
//! overhang), then the one where the strip is not its first (the first strip stands on the
//! support), then the one that loses fewer faces, then the lower piece index. A piece never
//! loses all its faces; a boundary where neither piece can give a strip is reported in
//! [`ToleranceReport::skipped`].
//!
//! **After removal** each strip keeps its longest run of remaining faces (a closed strip that
//! loses a face opens there); faces cut off that way are removed too and reported as
//! `extra_faces`, and the piece is printed in the direction (its strips as they were, or
//! reversed) that leaves fewer unsupported faces. Every piece of the side is then traced again (paths and wall, as `offset`
//! does with the stage's parameters), so its paths, walls and checks describe what is printed.
//!
//! Only one side gets gaps, so every face keeps the other side's wall and no hole opens where
//! the two sides' gaps would cross; [`check_tolerance`](super::checks::check_tolerance) checks
//! it. This module does not move pieces or widen gaps beyond one strip.

use super::layout::{StripSpec, NONE};
use super::model::Piece;
use super::offset::{build_walls, specs_of};
use super::{FabError, Shells};
use crate::mesh::{Family, SdqMesh};

/// Parameters of [`tolerance()`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ToleranceOptions {
    /// The side that gets the gaps (default V, the paper's).
    pub side: Family,
}

impl Default for ToleranceOptions {
    fn default() -> Self {
        ToleranceOptions { side: Family::V }
    }
}

/// The strip removed along one boundary.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RemovedStrip {
    /// The piece (index in the stage's `pieces`) that lost the strip.
    pub piece: u32,
    /// The piece on the other side of the boundary.
    pub neighbour: u32,
    /// The faces removed along the boundary, sorted.
    pub faces: Vec<u32>,
    /// Faces removed besides, to keep every strip in one run (sorted).
    pub extra_faces: Vec<u32>,
}

/// What [`tolerance()`] did.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ToleranceReport {
    pub side: Family,
    /// Boundaries between two pieces of the side.
    pub boundaries: u32,
    pub removed: Vec<RemovedStrip>,
    /// Boundaries `[P, Q]` where neither piece could give a strip without vanishing.
    pub skipped: Vec<[u32; 2]>,
    /// `[piece, faces]`: pieces left with unsupported faces after their strips were trimmed
    /// (before trimming they had none more than the partition gave them).
    pub overhangs: Vec<[u32; 2]>,
}

/// The strips of a piece without `removed` faces: each strip's longest run. Returns the strips
/// and the faces cut off besides.
fn trim(piece: &Piece, removed: &[u32]) -> (Vec<StripSpec>, Vec<u32>) {
    let gone = |f: &u32| removed.binary_search(f).is_ok();
    let mut extra = Vec::new();
    let mut out = Vec::new();
    for s in specs_of(piece) {
        let m = s.faces.len();
        if !s.faces.iter().any(gone) {
            out.push(s);
            continue;
        }
        // Runs of kept faces; a closed strip is read from just after a removed face.
        let start = if s.closed { (s.faces.iter().position(gone).unwrap() + 1) % m } else { 0 };
        let order: Vec<u32> = (0..m).map(|i| s.faces[(start + i) % m]).collect();
        let mut runs: Vec<Vec<u32>> = Vec::new();
        let mut cur = Vec::new();
        for f in order {
            if gone(&f) {
                if !cur.is_empty() {
                    runs.push(std::mem::take(&mut cur));
                }
            } else {
                cur.push(f);
            }
        }
        if !cur.is_empty() {
            runs.push(cur);
        }
        let best = (0..runs.len()).max_by_key(|&i| (runs[i].len(), usize::MAX - i));
        for (i, r) in runs.iter().enumerate() {
            if Some(i) != best {
                extra.extend_from_slice(r);
            }
        }
        if let Some(b) = best {
            out.push(StripSpec { faces: runs.swap_remove(b), closed: false });
        }
    }
    extra.sort_unstable();
    (out, extra)
}

/// The number of faces of strips `k ≥ 1` with no side-edge neighbour in strip `k − 1`.
fn unsupported(mesh: &SdqMesh, side: Family, specs: &[StripSpec]) -> usize {
    let mut at: Vec<(u32, u32)> =
        specs.iter().enumerate().flat_map(|(k, s)| s.faces.iter().map(move |&f| (f, k as u32))).collect();
    at.sort_unstable();
    let strip_of = |f: u32| at.binary_search_by_key(&f, |&(g, _)| g).ok().map(|i| at[i].1);
    let mut n = 0;
    for (k, s) in specs.iter().enumerate().skip(1) {
        for &f in &s.faces {
            let rests = (4 * f..4 * f + 4).any(|h| {
                mesh.edge_family[mesh.edge(h) as usize] == side
                    && mesh.twin(h).is_some_and(|t| strip_of(mesh.face(t)) == Some(k as u32 - 1))
            });
            if !rests {
                n += 1;
            }
        }
    }
    n
}

/// The strips in the print direction (as given, or reversed) that leaves fewer unsupported
/// faces (as given on a tie), and that number.
fn best_order(mesh: &SdqMesh, side: Family, specs: Vec<StripSpec>) -> (Vec<StripSpec>, usize) {
    let forward = unsupported(mesh, side, &specs);
    if forward == 0 {
        return (specs, 0);
    }
    let reversed: Vec<StripSpec> = specs.iter().rev().cloned().collect();
    let back = unsupported(mesh, side, &reversed);
    if back < forward {
        (reversed, back)
    } else {
        (specs, forward)
    }
}

/// The Tolerance stage (module docs).
pub fn tolerance(shells: &Shells, opts: &ToleranceOptions) -> Result<Shells, FabError> {
    let offset_opts = shells
        .params
        .offset
        .ok_or_else(|| FabError::invalid("tolerance", "shells", "the output of Offset", "shells without walls"))?;
    let mesh = &*shells.mesh;
    let side = opts.side;
    let mut owner = vec![NONE; mesh.num_faces()];
    for (i, p) in shells.pieces.iter().enumerate() {
        if p.side == side {
            for &f in &p.faces {
                owner[f as usize] = i as u32;
            }
        }
    }
    // (P, Q, face of P, face of Q) with P < Q, over every edge between two pieces of the side.
    let mut contacts: Vec<(u32, u32, u32, u32)> = Vec::new();
    for (i, p) in shells.pieces.iter().enumerate() {
        if p.side != side {
            continue;
        }
        for f in p.printed_faces() {
            for h in 4 * f..4 * f + 4 {
                if let Some(t) = mesh.twin(h) {
                    let g = mesh.face(t);
                    let q = owner[g as usize];
                    if q != NONE && q != i as u32 && (i as u32) < q {
                        contacts.push((i as u32, q, f, g));
                    }
                }
            }
        }
    }
    contacts.sort_unstable();
    let mut removed: Vec<Vec<u32>> = vec![Vec::new(); shells.pieces.len()];
    let mut report =
        ToleranceReport { side, boundaries: 0, removed: Vec::new(), skipped: Vec::new(), overhangs: Vec::new() };
    let mut k = 0;
    while k < contacts.len() {
        let (pa, pb) = (contacts[k].0, contacts[k].1);
        let mut end = k;
        while end < contacts.len() && contacts[end].0 == pa && contacts[end].1 == pb {
            end += 1;
        }
        report.boundaries += 1;
        let mut fa: Vec<u32> = contacts[k..end].iter().map(|c| c.2).collect();
        let mut fb: Vec<u32> = contacts[k..end].iter().map(|c| c.3).collect();
        for v in [&mut fa, &mut fb] {
            v.sort_unstable();
            v.dedup();
        }
        let candidate = |piece: u32, faces: &[u32]| -> Option<(usize, u32, usize, u32)> {
            let p = &shells.pieces[piece as usize];
            let first = &p.strips[0].faces;
            let on_first = faces.iter().any(|f| first.contains(f)) as u32;
            let mut after: Vec<u32> = removed[piece as usize].iter().chain(faces).copied().collect();
            after.sort_unstable();
            after.dedup();
            let left = p.printed_faces().iter().filter(|f| after.binary_search(f).is_err()).count();
            if left == 0 {
                return None;
            }
            let (_, unsupported) = best_order(mesh, side, trim(p, &after).0);
            Some((unsupported, on_first, faces.len(), piece))
        };
        let choice = match (candidate(pa, &fa), candidate(pb, &fb)) {
            (Some(a), Some(b)) => Some(if a <= b { (pa, pb, fa) } else { (pb, pa, fb) }),
            (Some(_), None) => Some((pa, pb, fa)),
            (None, Some(_)) => Some((pb, pa, fb)),
            (None, None) => None,
        };
        match choice {
            Some((piece, neighbour, faces)) => {
                removed[piece as usize].extend_from_slice(&faces);
                removed[piece as usize].sort_unstable();
                removed[piece as usize].dedup();
                report.removed.push(RemovedStrip { piece, neighbour, faces, extra_faces: Vec::new() });
            }
            None => report.skipped.push([pa, pb]),
        }
        k = end;
    }
    // Trim and rebuild the pieces that lost faces.
    let mut list = Vec::with_capacity(shells.pieces.len());
    let keep: Vec<Option<&Piece>> =
        shells.pieces.iter().enumerate().map(|(i, p)| removed[i].is_empty().then_some(p)).collect();
    for (i, p) in shells.pieces.iter().enumerate() {
        if removed[i].is_empty() {
            list.push((p.side, p.patch, p.faces.clone(), p.removed_faces.clone(), specs_of(p)));
            continue;
        }
        let (specs, extra) = trim(p, &removed[i]);
        let before = unsupported(mesh, side, &specs_of(p));
        let (specs, after) = best_order(mesh, side, specs);
        if after > before {
            report.overhangs.push([i as u32, (after - before) as u32]);
        }
        if let Some(r) = report.removed.iter_mut().rev().find(|r| r.piece == i as u32) {
            r.extra_faces = extra.clone();
        }
        let mut all: Vec<u32> = p.removed_faces.iter().chain(&removed[i]).chain(&extra).copied().collect();
        all.sort_unstable();
        all.dedup();
        list.push((p.side, p.patch, p.faces.clone(), all, specs));
    }
    let pieces = build_walls(mesh, &list, &keep, &shells.params.paths, &offset_opts)?;
    let mut params = shells.params.clone();
    params.tolerance = Some(*opts);
    Ok(Shells { mesh: shells.mesh.clone(), params, pieces, screws: shells.screws.clone(), tolerance: Some(report) })
}
