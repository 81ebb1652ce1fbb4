//! An independent check of a [`Partition`]: everything is recomputed from the mesh and the cut
//! sets and compared with what the partition lists, so it judges partitions from any stage.
//!
//! Per side: every face in exactly one patch (and `face_patch` agreeing); every patch connected
//! across non-cut edges, and no non-cut edge between two patches; every strip a chain of the
//! patch's faces through non-cut rungs, maximal, closed only if its ends join, the strips
//! covering the patch once; strips in print order a simple stack by the rule of `stack` (no
//! strip adjacent to itself; strip `k` adjacent to `k − 1` and `k + 1` only, and to `k − 1`
//! always; `k − 1` and `k + 1` on different sides of `k`, each on one side only); every singular
//! vertex on a cut (every edge of the side's colour at a D6/D8 cut, both edges at a D2). Across
//! sides: every edge cut on both sides lies within `d_q` edges of a D2 vertex along one of its
//! separatrices (so at most `d_q` per separatrix), or is listed, with its reason, in
//! [`Partition::shared_edges_report`] (then it is reported, not failed). Reported, not failed:
//! each patch's unsupported faces.
//!
//! It does not repair anything, and does not check geometry (sizes, angles).

use crate::mesh::{Family, SdqMesh};

use super::derive::face_half_edges_of;
use super::stack::{self, StackDefect, Touch};
use super::topo::d2_overlaps;
use super::{D2Overlap, Partition};

/// At most this many problems are listed; the rest are only counted.
pub const MAX_PROBLEMS: usize = 200;

/// What [`check_feasibility`] found.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FeasibilityReport {
    /// What makes the partition infeasible (the first [`MAX_PROBLEMS`]).
    pub problems: Vec<Problem>,
    /// Problems found beyond the listed ones.
    pub more_problems: usize,
    /// Per side (U, V), per patch, its unsupported faces as recomputed here.
    pub unsupported: [Vec<UnsupportedFaces>; 2],
    /// The overlaps of the two sides' cuts at each D2 vertex (within `d_q` of it).
    pub d2_overlaps: Vec<D2Overlap>,
    /// Shared edges outside the D2 overlaps that the partition reports with a reason, sorted.
    pub reported_shared_edges: Vec<u32>,
}

/// The unsupported faces of one patch.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct UnsupportedFaces {
    pub patch: u32,
    /// Faces of strip `k ≥ 1` with no neighbour in strip `k − 1`, sorted.
    pub faces: Vec<u32>,
    /// The patch's number of faces.
    pub of: usize,
}

/// One reason a partition is not feasible.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error, serde::Serialize, serde::Deserialize)]
#[error("{}{}{kind}", side.map(|s| format!("side {}: ", s.name())).unwrap_or_default(), patch.map(|p| format!("patch {p}: ")).unwrap_or_default())]
pub struct Problem {
    pub side: Option<Family>,
    pub patch: Option<u32>,
    pub kind: ProblemKind,
}

/// What is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error, serde::Serialize, serde::Deserialize)]
pub enum ProblemKind {
    #[error("the partition lists {found} faces per side, the mesh has {expected}")]
    FaceCount { found: usize, expected: usize },
    #[error("the side is partitioned along {found:?} strips, expected {expected:?}")]
    WrongFamily { found: Family, expected: Family },
    #[error("cut edge {edge} does not exist or the cut list is not sorted without repeats")]
    BadCutList { edge: u32 },
    #[error("face {face} is in {count} patches")]
    FaceNotInOnePatch { face: u32, count: usize },
    #[error("face {face} is listed in patch {listed} but face_patch says {recorded}")]
    FacePatchMismatch { face: u32, listed: u32, recorded: u32 },
    #[error("its faces fall apart into {parts} parts across non-cut edges")]
    Disconnected { parts: usize },
    #[error("edge {edge} joins it to patch {other} without being cut")]
    NotSeparated { edge: u32, other: u32 },
    #[error("strip {strip}: faces {faces:?} follow each other without a non-cut rung between them")]
    StripBroken { strip: usize, faces: [u32; 2] },
    #[error("strip {strip} has no faces")]
    EmptyStrip { strip: usize },
    #[error("strip {strip} is not maximal: face {face} continues through a non-cut rung")]
    StripNotMaximal { strip: usize, face: u32 },
    #[error("face {face} is in {count} of its strips (or in a strip of another patch)")]
    StripCover { face: u32, count: usize },
    #[error("strip {strip} is adjacent to itself across edge {edge}")]
    SelfAdjacent { strip: usize, edge: u32 },
    #[error("strips {a} and {b} (print order) are adjacent across edge {edge}: not a simple stack")]
    NotAStack { a: usize, b: usize, edge: u32 },
    #[error("strip {strip} has no neighbour in strip {} before it", strip - 1)]
    GapInStack { strip: usize },
    #[error(
        "strips {} and {} (print order) both touch strip {strip} on the same side: the stack folds back",
        strip - 1, strip + 1
    )]
    FoldsBack { strip: usize },
    #[error("strip {neighbour} touches strip {strip} (print order) on both of its sides: not a simple stack")]
    WrapsAround { strip: usize, neighbour: usize },
    #[error("lists unsupported faces {listed:?}, recomputed {found:?} (first differences)")]
    UnsupportedMismatch { listed: Vec<u32>, found: Vec<u32> },
    #[error("singular vertex {vertex} (valence {valence}) has edge {edge} at it not cut")]
    SingularityNotCut { vertex: u32, valence: u32, edge: u32 },
    #[error("edge {edge} is cut on both sides, away from every D2 overlap, and not reported")]
    SharedEdge { edge: u32 },
    #[error("lists {listed} shared edges, but {found} edges are cut on both sides")]
    SharedListMismatch { listed: usize, found: usize },
}

impl FeasibilityReport {
    /// No problems.
    pub fn is_feasible(&self) -> bool {
        self.problems.is_empty()
    }

    /// The first problem, if any: what a node reports as its error.
    pub fn first_problem(&self) -> Option<&Problem> {
        self.problems.first()
    }

    /// The total number of unsupported faces of a side.
    pub fn unsupported_count(&self, family: Family) -> usize {
        self.unsupported[family.index()].iter().map(|u| u.faces.len()).sum()
    }

    fn push(&mut self, side: Option<Family>, patch: Option<u32>, kind: ProblemKind) {
        if self.problems.len() < MAX_PROBLEMS {
            self.problems.push(Problem { side, patch, kind });
        } else {
            self.more_problems += 1;
        }
    }
}

/// Checks `p` (see the module docs), with `d_q` the bound on the D2 overlaps.
pub fn check_feasibility(p: &Partition, d_q: u32) -> FeasibilityReport {
    let mesh = &*p.mesh;
    let mut report = FeasibilityReport::default();
    let mut masks: Vec<Option<Vec<bool>>> = Vec::with_capacity(2);
    for family in Family::BOTH {
        masks.push(check_side(mesh, p, family, &mut report));
    }
    let (Some(mu), Some(mv)) = (&masks[0], &masks[1]) else { return report };

    let shared: Vec<u32> = (0..mesh.num_edges() as u32).filter(|&e| mu[e as usize] && mv[e as usize]).collect();
    if shared != p.shared_edges {
        report.push(None, None, ProblemKind::SharedListMismatch { listed: p.shared_edges.len(), found: shared.len() });
    }
    report.d2_overlaps = d2_overlaps(mesh, &shared, d_q);
    let mut near_d2: Vec<u32> = report.d2_overlaps.iter().flat_map(|o| o.shared_edges.iter().copied()).collect();
    near_d2.sort_unstable();
    for &e in &shared {
        if near_d2.binary_search(&e).is_ok() {
            continue;
        }
        if p.shared_edges_report.iter().any(|s| s.edge == e) {
            report.reported_shared_edges.push(e);
        } else {
            report.push(None, None, ProblemKind::SharedEdge { edge: e });
        }
    }
    report
}

/// Whether faces `f` and `g` share an edge of `family`'s colour that is not cut.
fn joined(mesh: &SdqMesh, cut: &[bool], family: Family, f: u32, g: u32) -> bool {
    face_half_edges_of(mesh, f, family)
        .into_iter()
        .any(|h| !cut[mesh.edge(h) as usize] && mesh.twin(h).is_some_and(|t| mesh.face(t) == g))
}

/// The faces across `f`'s non-cut edges of `family`'s colour, with the edges.
fn across<'a>(mesh: &'a SdqMesh, cut: &'a [bool], family: Family, f: u32) -> impl Iterator<Item = (u32, u32)> + 'a {
    face_half_edges_of(mesh, f, family).into_iter().filter_map(move |h| {
        let e = mesh.edge(h);
        if cut[e as usize] {
            None
        } else {
            mesh.twin(h).map(|t| (mesh.face(t), e))
        }
    })
}

/// Checks one side; returns its cut mask when the cut list is usable.
fn check_side(mesh: &SdqMesh, p: &Partition, family: Family, report: &mut FeasibilityReport) -> Option<Vec<bool>> {
    let side = &p.sides[family.index()];
    let s = Some(family);
    let n_f = mesh.num_faces();
    let problems_before = report.problems.len() + report.more_problems;
    if side.family != family {
        report.push(s, None, ProblemKind::WrongFamily { found: side.family, expected: family });
    }
    let mut cut = vec![false; mesh.num_edges()];
    let mut prev: Option<u32> = None;
    for &e in &side.cut {
        if e as usize >= cut.len() || prev.is_some_and(|q| q >= e) {
            report.push(s, None, ProblemKind::BadCutList { edge: e });
            return None;
        }
        cut[e as usize] = true;
        prev = Some(e);
    }
    if side.face_patch.len() != n_f {
        report.push(s, None, ProblemKind::FaceCount { found: side.face_patch.len(), expected: n_f });
        return Some(cut);
    }

    // Each face in exactly one patch, agreeing with face_patch.
    let mut count = vec![0u32; n_f];
    for (pi, patch) in side.patches.iter().enumerate() {
        for &f in &patch.faces {
            let Some(c) = count.get_mut(f as usize) else {
                report.push(s, Some(pi as u32), ProblemKind::FaceNotInOnePatch { face: f, count: 0 });
                continue;
            };
            *c += 1;
            if side.face_patch[f as usize] != pi as u32 {
                report.push(
                    s,
                    Some(pi as u32),
                    ProblemKind::FacePatchMismatch {
                        face: f,
                        listed: pi as u32,
                        recorded: side.face_patch[f as usize],
                    },
                );
            }
        }
    }
    for (f, &c) in count.iter().enumerate() {
        if c != 1 {
            report.push(s, None, ProblemKind::FaceNotInOnePatch { face: f as u32, count: c as usize });
        }
    }
    // Patches that do not cover the faces once cannot be judged further (this side's only:
    // the other side's problems do not stop this one's check).
    if report.problems.len() + report.more_problems > problems_before {
        return Some(cut);
    }

    // Connected and separated: components of faces across non-cut edges.
    let mut parent: Vec<u32> = (0..n_f as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    for e in 0..mesh.num_edges() as u32 {
        if cut[e as usize] {
            continue;
        }
        let (h, Some(t)) = mesh.edge_half_edges(e) else { continue };
        let (f, g) = (mesh.face(h), mesh.face(t));
        let (pf, pg) = (side.face_patch[f as usize], side.face_patch[g as usize]);
        if pf != pg {
            report.push(s, Some(pf), ProblemKind::NotSeparated { edge: e, other: pg });
        }
        let (rf, rg) = (find(&mut parent, f), find(&mut parent, g));
        if rf != rg {
            parent[rf.max(rg) as usize] = rf.min(rg);
        }
    }
    for (pi, patch) in side.patches.iter().enumerate() {
        let mut roots: Vec<u32> = patch.faces.iter().map(|&f| find(&mut parent, f)).collect();
        roots.sort_unstable();
        roots.dedup();
        if roots.len() > 1 {
            report.push(s, Some(pi as u32), ProblemKind::Disconnected { parts: roots.len() });
        }
    }

    // Strips and their stacking.
    let rung = family.other();
    let mut strip_pos = vec![u32::MAX; n_f]; // index of the face's strip in its patch's order
    let non_cut_rungs = |f: u32| {
        face_half_edges_of(mesh, f, rung)
            .into_iter()
            .filter(|&h| !cut[mesh.edge(h) as usize] && mesh.twin(h).is_some())
            .count()
    };
    for (pi, patch) in side.patches.iter().enumerate() {
        let pp = Some(pi as u32);
        let mut bad_cover = false;
        for (k, strip) in patch.strips.iter().enumerate() {
            if strip.faces.is_empty() {
                report.push(s, pp, ProblemKind::EmptyStrip { strip: k });
                bad_cover = true;
            }
            for &f in &strip.faces {
                let ok =
                    (f as usize) < n_f && side.face_patch[f as usize] == pi as u32 && strip_pos[f as usize] == u32::MAX;
                if !ok {
                    report.push(s, pp, ProblemKind::StripCover { face: f, count: 2 });
                    bad_cover = true;
                    continue;
                }
                strip_pos[f as usize] = k as u32;
            }
        }
        for &f in &patch.faces {
            if strip_pos[f as usize] == u32::MAX {
                report.push(s, pp, ProblemKind::StripCover { face: f, count: 0 });
                bad_cover = true;
            }
        }
        if bad_cover {
            continue;
        }
        let mut touches: Vec<Touch> = Vec::new();
        for (k, strip) in patch.strips.iter().enumerate() {
            let fs = &strip.faces;
            for w in fs.windows(2) {
                if !joined(mesh, &cut, rung, w[0], w[1]) {
                    report.push(s, pp, ProblemKind::StripBroken { strip: k, faces: [w[0], w[1]] });
                }
            }
            let (first, last) = (fs[0], fs[fs.len() - 1]);
            if strip.closed {
                if !joined(mesh, &cut, rung, last, first) {
                    report.push(s, pp, ProblemKind::StripBroken { strip: k, faces: [last, first] });
                }
            } else {
                let inner = if fs.len() == 1 { 0 } else { 1 };
                for end in [first, last] {
                    if non_cut_rungs(end) > inner {
                        report.push(s, pp, ProblemKind::StripNotMaximal { strip: k, face: end });
                    }
                }
            }
            // Every non-cut side edge inside the patch, once, with the sides it joins.
            for &f in fs {
                for h in face_half_edges_of(mesh, f, family) {
                    let e = mesh.edge(h);
                    let Some(t) = mesh.twin(h).filter(|&t| !cut[e as usize] && h < t) else { continue };
                    let g = mesh.face(t);
                    if side.face_patch[g as usize] != pi as u32 {
                        continue; // reported above as not separated
                    }
                    touches.push(Touch {
                        a: k as u32,
                        side_a: mesh.strip_side(family, h),
                        b: strip_pos[g as usize],
                        side_b: mesh.strip_side(family, t),
                        edge: e,
                    });
                }
            }
        }
        let positions: Vec<u32> = (0..patch.strips.len() as u32).collect();
        for defect in stack::defects(&positions, &touches) {
            let kind = match defect {
                StackDefect::SelfAdjacent { strip, edge } => ProblemKind::SelfAdjacent { strip: strip as usize, edge },
                StackDefect::NotConsecutive { a, b, edge } => {
                    ProblemKind::NotAStack { a: a as usize, b: b as usize, edge }
                }
                StackDefect::Gap { strip } => ProblemKind::GapInStack { strip: strip as usize },
                StackDefect::FoldsBack { strip, .. } => ProblemKind::FoldsBack { strip: strip as usize },
                StackDefect::Wraps { strip, neighbour } => {
                    ProblemKind::WrapsAround { strip: strip as usize, neighbour: neighbour as usize }
                }
            };
            report.push(s, pp, kind);
        }
        // Unsupported faces, recomputed.
        let mut unsupported = Vec::new();
        for strip in patch.strips.iter().skip(1) {
            for &f in &strip.faces {
                let k = strip_pos[f as usize];
                if !across(mesh, &cut, family, f).any(|(g, _)| strip_pos[g as usize].wrapping_add(1) == k) {
                    unsupported.push(f);
                }
            }
        }
        unsupported.sort_unstable();
        if unsupported != patch.unsupported {
            let first = |v: &[u32]| v.iter().take(8).copied().collect::<Vec<_>>();
            report.push(
                s,
                pp,
                ProblemKind::UnsupportedMismatch { listed: first(&patch.unsupported), found: first(&unsupported) },
            );
        }
        report.unsupported[family.index()].push(UnsupportedFaces {
            patch: pi as u32,
            faces: unsupported,
            of: patch.faces.len(),
        });
    }

    // Singular vertices end on this side's cuts.
    for sing in &mesh.singularities {
        for h in mesh.outgoing(sing.vertex) {
            let e = mesh.edge(h);
            let needed = sing.valence == 2 || mesh.edge_family[e as usize] == family;
            if needed && !cut[e as usize] {
                report.push(
                    s,
                    Some(side.face_patch[mesh.face(h) as usize]),
                    ProblemKind::SingularityNotCut { vertex: sing.vertex, valence: sing.valence, edge: e },
                );
            }
        }
    }
    Some(cut)
}
