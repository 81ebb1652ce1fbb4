//! From one side's cut edges to its patches, their strips, the strips' adjacency and print order.
//!
//! Everything here is linear in the mesh size, up to one sort of the adjacent strip pairs:
//!
//! 1. **Strips**: each mesh strip of the side's family is split at its cut rungs (a closed
//!    strip with a cut rung becomes open, starting after its first cut rung). A non-cut rung
//!    always joins two consecutive faces of one mesh strip, so these pieces are exactly the
//!    maximal chains of faces through non-cut rungs.
//! 2. **Patches**: strips joined by non-cut side edges (union–find); numbered by lowest face.
//! 3. **Adjacency**: for each non-cut interior side edge, the strips on its two sides and the
//!    side of each strip it lies on, counted per strip pair and pair of sides (a pair `(s, s)`
//!    is a strip adjacent to itself).
//! 4. **Print order**: when a patch's strips are a simple stack (the rule of `stack`), strips
//!    follow it from one end; the end is the one that leaves fewer unsupported faces, ties
//!    broken by the shorter first strip (its centre line: layers then lengthen as they rise, so
//!    the print directions along a layer part rather than converge over the print), then by
//!    the lower strip number. Otherwise (an infeasible patch) a breadth-first order from a
//!    strip of least degree, so the result is still deterministic.
//!
//! It does not decide where cuts go and never fails: feasibility is judged elsewhere.

use crate::mesh::{Family, SdqMesh};

use super::stack::{simple_stack, StackDefect, Touch};
use super::{Patch, PatchStrip, Seam, SidePartition};

/// A strip of the partition: a piece of one mesh strip.
#[derive(Clone, Debug)]
pub(crate) struct Seg {
    pub faces: Vec<u32>,
    pub closed: bool,
    /// The mesh strip (of the side's family) it is part of.
    pub mesh_strip: u32,
}

/// Strip `a` on its side `side_a` and strip `b` on its side `side_b` (`(a, side_a) ≤ (b,
/// side_b)`) share `count` non-cut side edges, the first of them `edge`; `shared` of them the
/// other side has cut (counted only when the other side's cuts are given).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Adj {
    pub a: u32,
    pub side_a: u8,
    pub b: u32,
    pub side_b: u8,
    pub count: u32,
    pub shared: u32,
    pub edge: u32,
}

/// Two touching strip sides, `(strip, side, strip, side)` in order ([`Adj::key`]).
pub(crate) type SideKey = (u32, u8, u32, u8);

impl Adj {
    /// The key of the side edge between `(strip_h, side_h)` and `(strip_t, side_t)`: the two
    /// (strip, side) ends in order.
    pub fn key(strip_h: u32, side_h: u8, strip_t: u32, side_t: u8) -> SideKey {
        if (strip_h, side_h) <= (strip_t, side_t) {
            (strip_h, side_h, strip_t, side_t)
        } else {
            (strip_t, side_t, strip_h, side_h)
        }
    }
}

/// One side, derived from its cut mask.
pub(crate) struct Analysis {
    pub family: Family,
    pub strips: Vec<Seg>,
    pub face_strip: Vec<u32>,
    pub face_patch: Vec<u32>,
    /// Per patch its faces (sorted).
    pub patch_faces: Vec<Vec<u32>>,
    /// Per patch its strips in print order.
    pub patch_order: Vec<Vec<u32>>,
    /// Per patch, why its strips are not a simple stack (the first defect, strips named by
    /// their number in `strips`), `None` when they are one.
    pub patch_defect: Vec<Option<StackDefect>>,
    /// Per patch its unsupported faces (sorted) in the chosen order.
    pub patch_unsupported: Vec<Vec<u32>>,
    /// Adjacent pairs sorted by (patch, a, b).
    pub adjacency: Vec<Adj>,
    /// `adjacency[adj_start[p]..adj_start[p + 1]]` are patch `p`'s pairs.
    pub adj_start: Vec<usize>,
}

/// The two half-edges of face `f` whose edges have `family`'s colour (its side edges when
/// `family` is the side's family, its rungs otherwise).
#[inline]
pub(crate) fn face_half_edges_of(mesh: &SdqMesh, f: u32, family: Family) -> [u32; 2] {
    let k = if mesh.edge_family[mesh.edge(4 * f) as usize] == family { 0 } else { 1 };
    [4 * f + k, 4 * f + k + 2]
}

struct UnionFind(Vec<u32>);

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n as u32).collect())
    }
    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let p = self.0[x as usize];
            self.0[x as usize] = self.0[p as usize];
            x = p;
        }
        x
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.0[hi as usize] = lo;
        }
    }
}

/// Splits the mesh strips of `family` at cut rungs.
fn split_strips(mesh: &SdqMesh, family: Family, cut: &[bool]) -> Vec<Seg> {
    let mut segs = Vec::new();
    for (ms, strip) in mesh.strips(family).iter().enumerate() {
        let ms = ms as u32;
        let n = strip.faces.len();
        if n == 0 {
            continue;
        }
        let rung_cut = |i: usize| cut[strip.rungs[i] as usize];
        if !strip.closed {
            let mut cur = vec![strip.faces[0]];
            for i in 1..n {
                if rung_cut(i) {
                    segs.push(Seg { faces: std::mem::take(&mut cur), closed: false, mesh_strip: ms });
                }
                cur.push(strip.faces[i]);
            }
            segs.push(Seg { faces: cur, closed: false, mesh_strip: ms });
        } else {
            match (0..n).find(|&i| rung_cut(i)) {
                None => segs.push(Seg { faces: strip.faces.clone(), closed: true, mesh_strip: ms }),
                Some(i0) => {
                    let mut cur = Vec::new();
                    for j in i0..i0 + n {
                        let i = j % n;
                        if j != i0 && rung_cut(i) {
                            segs.push(Seg { faces: std::mem::take(&mut cur), closed: false, mesh_strip: ms });
                        }
                        cur.push(strip.faces[i]);
                    }
                    segs.push(Seg { faces: cur, closed: false, mesh_strip: ms });
                }
            }
        }
    }
    segs
}

/// Derives one side from its cut mask (`cut[e]` for every edge); `other`, the other side's
/// mask, only serves to count [`Adj::shared`].
pub(crate) fn analyse(mesh: &SdqMesh, family: Family, cut: &[bool], other: Option<&[bool]>) -> Analysis {
    let n_f = mesh.num_faces();
    let strips = split_strips(mesh, family, cut);
    let mut face_strip = vec![u32::MAX; n_f];
    for (s, seg) in strips.iter().enumerate() {
        for &f in &seg.faces {
            face_strip[f as usize] = s as u32;
        }
    }

    // Adjacent pairs across non-cut interior side edges, and the patches they make.
    let mut uf = UnionFind::new(strips.len());
    let mut pairs: Vec<(SideKey, u32, bool)> = Vec::new();
    for (e, &fam) in mesh.edge_family.iter().enumerate() {
        if fam != family || cut[e] {
            continue;
        }
        let (h, t) = mesh.edge_half_edges(e as u32);
        let Some(t) = t else { continue };
        let (sa, sb) = (face_strip[mesh.face(h) as usize], face_strip[mesh.face(t) as usize]);
        let key = Adj::key(sa, mesh.strip_side(family, h), sb, mesh.strip_side(family, t));
        pairs.push((key, e as u32, other.is_some_and(|o| o[e])));
        uf.union(sa, sb);
    }

    // Patches numbered in order of their lowest face.
    let mut root_patch = vec![u32::MAX; strips.len()];
    let mut face_patch = vec![0u32; n_f];
    let mut patch_faces: Vec<Vec<u32>> = Vec::new();
    for f in 0..n_f {
        let r = uf.find(face_strip[f]) as usize;
        if root_patch[r] == u32::MAX {
            root_patch[r] = patch_faces.len() as u32;
            patch_faces.push(Vec::new());
        }
        let p = root_patch[r];
        face_patch[f] = p;
        patch_faces[p as usize].push(f as u32);
    }
    let strip_patch: Vec<u32> = (0..strips.len() as u32).map(|s| root_patch[uf.find(s) as usize]).collect();
    let n_p = patch_faces.len();

    // Count the pairs, then group them by patch.
    pairs.sort_unstable();
    let mut adjacency: Vec<Adj> = Vec::new();
    for &((a, side_a, b, side_b), edge, shared) in &pairs {
        match adjacency.last_mut() {
            Some(last) if (last.a, last.side_a, last.b, last.side_b) == (a, side_a, b, side_b) => {
                last.count += 1;
                last.shared += shared as u32;
            }
            _ => adjacency.push(Adj { a, side_a, b, side_b, count: 1, shared: shared as u32, edge }),
        }
    }
    drop(pairs);
    adjacency.sort_by_key(|x| (strip_patch[x.a as usize], x.a, x.side_a, x.b, x.side_b));
    let mut adj_start = vec![0usize; n_p + 1];
    for x in &adjacency {
        adj_start[strip_patch[x.a as usize] as usize + 1] += 1;
    }
    for p in 0..n_p {
        adj_start[p + 1] += adj_start[p];
    }
    let mut patch_strips: Vec<Vec<u32>> = vec![Vec::new(); n_p];
    for (s, &p) in strip_patch.iter().enumerate() {
        patch_strips[p as usize].push(s as u32);
    }

    // Print order per patch.
    let mut local = vec![u32::MAX; strips.len()];
    let mut pos = vec![u32::MAX; strips.len()];
    let mut patch_order = Vec::with_capacity(n_p);
    let mut patch_defect = Vec::with_capacity(n_p);
    let mut patch_unsupported = Vec::with_capacity(n_p);
    for p in 0..n_p {
        let members = &patch_strips[p];
        for (i, &s) in members.iter().enumerate() {
            local[s as usize] = i as u32;
        }
        let adj = &adjacency[adj_start[p]..adj_start[p + 1]];
        let (order, defect) = order_strips(members, adj, &local);
        for (k, &s) in order.iter().enumerate() {
            pos[s as usize] = k as u32;
        }
        let (order, unsupported) =
            choose_direction(mesh, family, cut, &strips, &face_strip, &patch_faces[p], &mut pos, order);
        patch_order.push(order);
        patch_defect.push(defect);
        patch_unsupported.push(unsupported);
    }

    Analysis {
        family,
        strips,
        face_strip,
        face_patch,
        patch_faces,
        patch_order,
        patch_defect,
        patch_unsupported,
        adjacency,
        adj_start,
    }
}

/// A patch's strips in print order (up to direction), and why they are not a simple stack
/// (`None` when they are one; strips named by their number in the side's list), by the rule of
/// `stack`. `local[s]` is strip `s`'s index in `members`.
fn order_strips(members: &[u32], adj: &[Adj], local: &[u32]) -> (Vec<u32>, Option<StackDefect>) {
    let touches: Vec<Touch> = adj
        .iter()
        .map(|x| Touch {
            a: local[x.a as usize],
            side_a: x.side_a,
            b: local[x.b as usize],
            side_b: x.side_b,
            edge: x.edge,
        })
        .collect();
    let global = |order: Vec<u32>| order.into_iter().map(|i| members[i as usize]).collect::<Vec<u32>>();
    match simple_stack(members.len(), &touches) {
        Ok(order) => (global(order), None),
        Err((order, defect)) => {
            // The defect names positions in `order`; name the strips instead.
            let strip = |k: u32| members[order[k as usize] as usize];
            let named = match defect {
                StackDefect::SelfAdjacent { strip: k, edge } => StackDefect::SelfAdjacent { strip: strip(k), edge },
                StackDefect::NotConsecutive { a, b, edge } => {
                    StackDefect::NotConsecutive { a: strip(a), b: strip(b), edge }
                }
                StackDefect::Gap { strip: k } => StackDefect::Gap { strip: strip(k) },
                StackDefect::FoldsBack { strip: k, side } => StackDefect::FoldsBack { strip: strip(k), side },
                StackDefect::Wraps { strip: k, neighbour } => {
                    StackDefect::Wraps { strip: strip(k), neighbour: strip(neighbour) }
                }
            };
            (global(order), Some(named))
        }
    }
}

/// The length of a strip's centre line: from face centroid to face centroid (and back to the
/// first for a closed strip).
fn centre_line_length(mesh: &SdqMesh, strip: &Seg) -> f64 {
    let centroids: Vec<_> = strip.faces.iter().map(|&f| mesh.face_centroid(f)).collect();
    let open: f64 = centroids.windows(2).map(|w| w[0].distance(w[1])).sum();
    match (strip.closed && centroids.len() > 2, centroids.first(), centroids.last()) {
        (true, Some(first), Some(last)) => open + first.distance(*last),
        _ => open,
    }
}

/// Picks which end of `order` is printed first (fewer unsupported faces, then the shorter first
/// strip, else as given) and returns the order and its unsupported faces (sorted). `faces` are
/// the patch's faces, sorted (they are visited in that order, which keeps memory access close to
/// sequential). `pos[s]` must hold each strip's index in `order` on entry; it holds the index in
/// the returned order on exit.
#[allow(clippy::too_many_arguments)]
fn choose_direction(
    mesh: &SdqMesh,
    family: Family,
    cut: &[bool],
    strips: &[Seg],
    face_strip: &[u32],
    faces: &[u32],
    pos: &mut [u32],
    mut order: Vec<u32>,
) -> (Vec<u32>, Vec<u32>) {
    let m = order.len() as u32;
    // Per face: bit 0 when it has no neighbour in the strip before it (and is not in the first
    // strip), bit 1 when it has none in the strip after it (and is not in the last).
    let mut hanging = Vec::with_capacity(faces.len());
    let (mut fwd, mut bwd) = (0usize, 0usize);
    for &f in faces {
        let k = pos[face_strip[f as usize] as usize];
        let (mut prev, mut next) = (false, false);
        for h in face_half_edges_of(mesh, f, family) {
            if cut[mesh.edge(h) as usize] {
                continue;
            }
            if let Some(t) = mesh.twin(h) {
                let kg = pos[face_strip[mesh.face(t) as usize] as usize];
                prev |= kg.wrapping_add(1) == k;
                next |= kg == k.wrapping_add(1);
            }
        }
        let bits = (k > 0 && !prev) as u8 | (((k + 1 < m) && !next) as u8) << 1;
        fwd += (bits & 1) as usize;
        bwd += (bits >> 1) as usize;
        hanging.push(bits);
    }
    let first_len = centre_line_length(mesh, &strips[order[0] as usize]);
    let last_len = centre_line_length(mesh, &strips[order[order.len() - 1] as usize]);
    let reverse = bwd < fwd || (bwd == fwd && last_len < first_len);
    if reverse {
        order.reverse();
        for (k, &s) in order.iter().enumerate() {
            pos[s as usize] = k as u32;
        }
    }
    let bit = if reverse { 2 } else { 1 };
    let unsupported = faces.iter().zip(&hanging).filter(|(_, &b)| b & bit != 0).map(|(&f, _)| f).collect();
    (order, unsupported)
}

impl Analysis {
    /// Whether patch `p`'s strips are a simple stack.
    pub fn patch_is_stack(&self, p: usize) -> bool {
        self.patch_defect[p].is_none()
    }

    /// The strips of patch `p` that are adjacent to themselves or to another strip, as pairs.
    pub fn patch_adjacency(&self, p: usize) -> &[Adj] {
        &self.adjacency[self.adj_start[p]..self.adj_start[p + 1]]
    }

    /// The side partition this analysis describes.
    pub fn into_side(self, cut: &[bool], seams: Vec<Seam>) -> SidePartition {
        let Analysis { family, strips, face_patch, patch_faces, patch_order, patch_unsupported, .. } = self;
        let patches = patch_faces
            .into_iter()
            .zip(patch_order)
            .zip(patch_unsupported)
            .map(|((faces, order), unsupported)| Patch {
                faces,
                strips: order
                    .iter()
                    .map(|&s| {
                        let seg = &strips[s as usize];
                        PatchStrip { faces: seg.faces.clone(), closed: seg.closed }
                    })
                    .collect(),
                unsupported,
            })
            .collect();
        let cut = (0..cut.len() as u32).filter(|&e| cut[e as usize]).collect();
        SidePartition { family, cut, face_patch, patches, seams }
    }
}
