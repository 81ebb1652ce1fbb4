//! The working state the size and angle cuts share: the mesh, both sides' cut masks while cuts
//! are being added, per-mesh geometry (face areas, the print-direction step angle at every
//! edge), and the queries on one patch that both cuts need: its strips and transversal chains,
//! its stack order and the boundaries between consecutive strips, straight rung lines through
//! it, a quick feasibility test, and its measure (PCA extents, angle variation).
//!
//! Patches here are recomputed from the masks by flood fill, so a cut added to one patch never
//! needs bookkeeping elsewhere; the final [`crate::partition::Partition`] is derived once, at
//! the end, by the partition module. This module decides nothing about where to cut.

use std::sync::Arc;

use glam::DVec3;

use super::pca::{self, Principal};
use crate::mesh::normals::{vertex_normals, VertexNormals};
use crate::mesh::{Family, SdqMesh};
use crate::partition::{simple_stack, Touch};

pub(crate) const NONE: u32 = u32::MAX;

/// A chain of faces of a face set joined through edges of one colour (a strip, or a piece of
/// one): `edges[i]` joins `faces[i]` and `faces[i + 1]` (and, when `closed`, the last edge
/// joins the last face to the first).
#[derive(Clone, Debug, Default)]
pub(crate) struct Chain {
    pub faces: Vec<u32>,
    pub edges: Vec<u32>,
    pub closed: bool,
}

/// Which way a cut runs through a side's patch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CutKind {
    /// Between two consecutive strips, along the side's own colour (parallel to the paths).
    Stack,
    /// Across the strips, along a straight line of rungs (the transversal colour).
    Across,
}

/// A patch's strips (chains through rungs), transversal chains (through side edges), and the
/// stack: strips in order with the side edges between consecutive ones.
pub(crate) struct View {
    pub faces: Vec<u32>,
    pub strips: Vec<Chain>,
    pub chains: Vec<Chain>,
    /// Per face of `faces` (same index): its strip and its chain.
    pub strip_of: Vec<u32>,
    pub chain_of: Vec<u32>,
    /// Strips in stack order, when the strips are a simple stack (else `None`).
    pub stack: Option<Vec<u32>>,
    /// Per strip, its position in `stack`.
    pub stack_pos: Vec<u32>,
    /// `boundaries[i]`: the (non-cut) side edges between `stack[i]` and `stack[i + 1]`.
    pub boundaries: Vec<Vec<u32>>,
    /// `blocked[i]`: some edge of `boundaries[i]` is cut on the other side.
    pub blocked: Vec<bool>,
}

impl View {
    pub fn local(&self, f: u32) -> usize {
        self.faces.binary_search(&f).expect("a face of the view")
    }
}

/// A patch's measure: its principal frame and extents, the kind of cut each principal axis
/// calls for, and its largest angle variation.
#[derive(Clone, Debug)]
pub(crate) struct Measure {
    pub principal: Principal,
    pub kinds: [CutKind; 3],
    /// Largest total angle variation along a transversal chain, degrees.
    pub a_max: f64,
}

/// A straight line of rung edges through a patch.
#[derive(Clone, Debug)]
pub(crate) struct Line {
    pub edges: Vec<u32>,
    /// Some edge is cut on the other side.
    pub blocked: bool,
    /// The largest step of the other side's print direction across one of its edges, degrees:
    /// the other side's angle cut may need exactly this line when that exceeds its γ.
    pub crease_deg: f64,
}

pub(crate) struct Work {
    pub mesh: Arc<SdqMesh>,
    /// Per side (U, V), per edge: cut.
    pub cut: [Vec<bool>; 2],
    /// Per side, the edges this stage added (in the current mesh's numbering).
    pub added: [Vec<u32>; 2],
    /// Per side, the cut lines this stage added (one per stack boundary or rung line).
    pub lines: [usize; 2],
    /// Per face, its area (mm²).
    pub area: Vec<f64>,
    /// Per interior edge, the angle (degrees) between the print directions T of its two faces
    /// along the strip that crosses it; 0 on the boundary.
    pub alpha: Vec<f64>,
    /// The mesh's vertex normals and offset directions (where the walls will be).
    pub normals: VertexNormals,
    /// Per refinement, old edge → its two child edges.
    pub edge_maps: Vec<Vec<[u32; 2]>>,
    /// Rung lines along which the other side's print direction turns by more than this in one
    /// step (degrees) are used for across cuts only when no other line is free.
    pub reserve_crease_deg: f64,
    face_mark: Vec<u32>,
    face_epoch: u32,
    vert_mark: Vec<u32>,
    vert_epoch: u32,
    edge_mark: Vec<u32>,
    edge_epoch: u32,
    face_tag: Vec<u32>,
    face_label: Vec<u32>,
}

/// The two half-edges of face `f` whose edges have `family`'s colour.
#[inline]
pub(crate) fn half_edges_of(mesh: &SdqMesh, f: u32, family: Family) -> [u32; 2] {
    let k = if mesh.edge_family[mesh.edge(4 * f) as usize] == family { 0 } else { 1 };
    [4 * f + k, 4 * f + k + 2]
}

#[inline]
fn mid(mesh: &SdqMesh, he: u32) -> DVec3 {
    0.5 * (mesh.positions[mesh.origin(he) as usize] + mesh.positions[mesh.target(he) as usize])
}

/// Per face its area, per edge the print-direction step angle (see [`Work::alpha`]).
fn geometry(mesh: &SdqMesh) -> (Vec<f64>, Vec<f64>) {
    let area = (0..mesh.num_faces() as u32)
        .map(|f| {
            let [a, b, c, d] = mesh.faces[f as usize].map(|v| mesh.positions[v as usize]);
            0.5 * (c - a).cross(d - b).length()
        })
        .collect();
    let alpha = (0..mesh.num_edges() as u32)
        .map(|e| {
            let (h, t) = mesh.edge_half_edges(e);
            let Some(t) = t else { return 0.0 };
            // T in h's face points towards the edge, in t's face away from it: both along the
            // strip crossing the edge, in the same sense.
            let ta = mid(mesh, h) - mid(mesh, mesh.opposite(h));
            let tb = mid(mesh, mesh.opposite(t)) - mid(mesh, t);
            match (ta.try_normalize(), tb.try_normalize()) {
                (Some(x), Some(y)) => x.dot(y).clamp(-1.0, 1.0).acos().to_degrees(),
                _ => 0.0,
            }
        })
        .collect();
    (area, alpha)
}

impl Work {
    pub fn new(mesh: Arc<SdqMesh>, cut: [Vec<bool>; 2]) -> Work {
        let (area, alpha) = geometry(&mesh);
        let normals = vertex_normals(&mesh);
        let (nf, nv, ne) = (mesh.num_faces(), mesh.num_vertices(), mesh.num_edges());
        Work {
            mesh,
            cut,
            added: [Vec::new(), Vec::new()],
            lines: [0, 0],
            area,
            alpha,
            normals,
            edge_maps: Vec::new(),
            reserve_crease_deg: f64::INFINITY,
            face_mark: vec![0; nf],
            face_epoch: 0,
            vert_mark: vec![0; nv],
            vert_epoch: 0,
            edge_mark: vec![0; ne],
            edge_epoch: 0,
            face_tag: vec![NONE; nf],
            face_label: vec![NONE; nf],
        }
    }

    /// Replaces the mesh (after a refinement) and recomputes everything derived from it.
    pub fn reset_mesh(&mut self, mesh: Arc<SdqMesh>, cut: [Vec<bool>; 2]) {
        let (area, alpha) = geometry(&mesh);
        let (nf, nv, ne) = (mesh.num_faces(), mesh.num_vertices(), mesh.num_edges());
        self.normals = vertex_normals(&mesh);
        self.mesh = mesh;
        self.cut = cut;
        self.area = area;
        self.alpha = alpha;
        self.face_mark = vec![0; nf];
        self.face_epoch = 0;
        self.vert_mark = vec![0; nv];
        self.vert_epoch = 0;
        self.edge_mark = vec![0; ne];
        self.edge_epoch = 0;
        self.face_tag = vec![NONE; nf];
        self.face_label = vec![NONE; nf];
    }

    fn bump_face(&mut self) -> u32 {
        self.face_epoch = self.face_epoch.wrapping_add(1);
        if self.face_epoch == 0 {
            self.face_mark.iter_mut().for_each(|m| *m = 0);
            self.face_epoch = 1;
        }
        self.face_epoch
    }

    fn bump_vert(&mut self) -> u32 {
        self.vert_epoch = self.vert_epoch.wrapping_add(1);
        if self.vert_epoch == 0 {
            self.vert_mark.iter_mut().for_each(|m| *m = 0);
            self.vert_epoch = 1;
        }
        self.vert_epoch
    }

    /// Starts a new set of temporarily blocked edges (see [`Work::block_edge`]).
    pub fn clear_blocked_edges(&mut self) {
        self.edge_epoch = self.edge_epoch.wrapping_add(1);
        if self.edge_epoch == 0 {
            self.edge_mark.iter_mut().for_each(|m| *m = 0);
            self.edge_epoch = 1;
        }
    }

    /// Marks `e` as a barrier for [`Work::components`] until the next
    /// [`Work::clear_blocked_edges`], without cutting it.
    pub fn block_edge(&mut self, e: u32) {
        self.edge_mark[e as usize] = self.edge_epoch;
    }

    #[inline]
    fn is_barrier(&self, side: usize, e: u32) -> bool {
        self.cut[side][e as usize] || (self.edge_epoch != 0 && self.edge_mark[e as usize] == self.edge_epoch)
    }

    /// Every patch of `side`: faces connected across edges not cut on that side, each sorted,
    /// in order of their lowest face.
    pub fn patches(&mut self, side: Family) -> Vec<Vec<u32>> {
        let all: Vec<u32> = (0..self.mesh.num_faces() as u32).collect();
        self.clear_blocked_edges();
        self.components(side, &all)
    }

    /// The connected parts of the face set `faces` across edges that are neither cut on `side`
    /// nor temporarily blocked, each sorted, in order of their lowest face.
    pub fn components(&mut self, side: Family, faces: &[u32]) -> Vec<Vec<u32>> {
        let s = side.index();
        let epoch = self.bump_face();
        for &f in faces {
            self.face_mark[f as usize] = epoch;
        }
        let sorted: std::borrow::Cow<[u32]> = if faces.is_sorted() {
            faces.into()
        } else {
            let mut v = faces.to_vec();
            v.sort_unstable();
            v.into()
        };
        // Label by flood fill from each lowest unvisited face, then bucket in face order so every
        // component comes out sorted.
        let mut sizes: Vec<usize> = Vec::new();
        let mut stack = Vec::new();
        let mesh = self.mesh.clone();
        for &f0 in sorted.iter() {
            if self.face_mark[f0 as usize] != epoch {
                continue;
            }
            let label = sizes.len() as u32;
            // Visited faces get any mark other than `epoch`; their label goes in `face_label`.
            let seen = epoch.wrapping_sub(1);
            self.face_mark[f0 as usize] = seen;
            self.face_label[f0 as usize] = label;
            let mut n = 1usize;
            stack.push(f0);
            while let Some(f) = stack.pop() {
                for k in 0..4 {
                    let h = 4 * f + k;
                    let e = mesh.edge(h);
                    if self.is_barrier(s, e) {
                        continue;
                    }
                    let Some(t) = mesh.twin(h) else { continue };
                    let g = mesh.face(t);
                    if self.face_mark[g as usize] == epoch {
                        self.face_mark[g as usize] = seen;
                        self.face_label[g as usize] = label;
                        n += 1;
                        stack.push(g);
                    }
                }
            }
            sizes.push(n);
        }
        let mut out: Vec<Vec<u32>> = sizes.iter().map(|&n| Vec::with_capacity(n)).collect();
        for &f in sorted.iter() {
            out[self.face_label[f as usize] as usize].push(f);
        }
        out
    }

    /// The chains of the face set marked with the current face epoch through non-cut edges of
    /// `through`'s colour on `side`. Tags each face with its chain index in `face_tag`.
    fn chains_marked(&mut self, side: Family, faces: &[u32], through: Family, epoch: u32) -> Vec<Chain> {
        let s = side.index();
        let mesh = self.mesh.clone();
        for &f in faces {
            self.face_tag[f as usize] = NONE;
        }
        // The half-edge through which a chain continues from face f, when it does.
        let exit = |w: &Work, h: u32| -> Option<u32> {
            let e = mesh.edge(h);
            if w.cut[s][e as usize] {
                return None;
            }
            let t = mesh.twin(h)?;
            (w.face_mark[mesh.face(t) as usize] == epoch).then_some(t)
        };
        let mut chains = Vec::new();
        let mut walk = |w: &mut Work, f0: u32, mut out: Option<u32>, closed: bool| {
            let id = chains.len() as u32;
            let mut ch = Chain { faces: vec![f0], edges: Vec::new(), closed };
            w.face_tag[f0 as usize] = id;
            while let Some(h) = out {
                let Some(t) = exit(w, h) else { break };
                let g = mesh.face(t);
                ch.edges.push(mesh.edge(h));
                if g == f0 {
                    break;
                }
                if w.face_tag[g as usize] != NONE {
                    break; // cannot happen on a valid mesh: chains follow mesh strips
                }
                w.face_tag[g as usize] = id;
                ch.faces.push(g);
                out = Some(mesh.opposite(t));
            }
            chains.push(ch);
        };
        for &f in faces {
            if self.face_tag[f as usize] != NONE {
                continue;
            }
            let [h0, h1] = half_edges_of(&mesh, f, through);
            match (exit(self, h0).is_some(), exit(self, h1).is_some()) {
                (true, true) => continue,
                (true, false) => walk(self, f, Some(h0), false),
                (false, true) => walk(self, f, Some(h1), false),
                (false, false) => walk(self, f, None, false),
            }
        }
        for &f in faces {
            if self.face_tag[f as usize] == NONE {
                let [h0, _] = half_edges_of(&mesh, f, through);
                walk(self, f, Some(h0), true);
            }
        }
        chains
    }

    /// The strips (chains through rungs) of a face set that is a union of whole patches or a
    /// patch, and whether they stack in a simple path; see [`Work::view`] for the full view.
    pub fn view(&mut self, side: Family, faces: &[u32]) -> View {
        let mesh = self.mesh.clone();
        let s = side.index();
        let other = 1 - s;
        let mut faces = faces.to_vec();
        if !faces.is_sorted() {
            faces.sort_unstable();
        }
        let epoch = self.bump_face();
        for &f in &faces {
            self.face_mark[f as usize] = epoch;
        }
        let strips = self.chains_marked(side, &faces, side.other(), epoch);
        let strip_of: Vec<u32> = faces.iter().map(|&f| self.face_tag[f as usize]).collect();

        // Strip adjacency across non-cut side edges inside the set, with the side of each strip
        // (`face_tag` still holds each face's strip).
        let mut pairs: Vec<Touch> = Vec::new();
        for &f in &faces {
            for h in half_edges_of(&mesh, f, side) {
                let e = mesh.edge(h);
                if self.cut[s][e as usize] {
                    continue;
                }
                let Some(t) = mesh.twin(h) else { continue };
                let g = mesh.face(t);
                if self.face_mark[g as usize] != epoch || g < f {
                    continue;
                }
                pairs.push(Touch {
                    a: self.face_tag[f as usize],
                    side_a: mesh.strip_side(side, h),
                    b: self.face_tag[g as usize],
                    side_b: mesh.strip_side(side, t),
                    edge: e,
                });
            }
        }
        let chains = self.chains_marked(side, &faces, side, epoch);
        let chain_of: Vec<u32> = faces.iter().map(|&f| self.face_tag[f as usize]).collect();
        // Whether the strips are a simple stack is the partition's one rule.
        let n = strips.len();
        let mut stack_pos = vec![NONE; n];
        let (stack, boundaries, blocked) = match simple_stack(n, &pairs) {
            Ok(order) => {
                for (k, &strip) in order.iter().enumerate() {
                    stack_pos[strip as usize] = k as u32;
                }
                let mut boundaries = vec![Vec::new(); n.saturating_sub(1)];
                let mut blocked = vec![false; n.saturating_sub(1)];
                for t in &pairs {
                    let (pa, pb) = (stack_pos[t.a as usize], stack_pos[t.b as usize]);
                    let i = pa.min(pb) as usize;
                    debug_assert_eq!(pa.abs_diff(pb), 1);
                    boundaries[i].push(t.edge);
                    blocked[i] |= self.cut[other][t.edge as usize];
                }
                (Some(order), boundaries, blocked)
            }
            Err(_) => (None, Vec::new(), Vec::new()),
        };
        View { faces, strips, chains, strip_of, chain_of, stack, stack_pos, boundaries, blocked }
    }

    /// Whether the face set (a connected part of a patch) stacks in a simple path.
    pub fn feasible(&mut self, side: Family, faces: &[u32]) -> bool {
        self.view(side, faces).stack.is_some()
    }

    /// The sum of step angles along a chain (degrees).
    pub fn chain_angle(&self, ch: &Chain) -> f64 {
        ch.edges.iter().map(|&e| self.alpha[e as usize]).sum()
    }

    /// The chain's area.
    pub fn chain_area(&self, ch: &Chain) -> f64 {
        ch.faces.iter().map(|&f| self.area[f as usize]).sum()
    }

    /// A chain's polyline: the midpoint of the edge it enters by, its face centroids, the
    /// midpoint of the edge it leaves by (a closed chain: its centroids, closed).
    pub fn polyline(&self, ch: &Chain, through: Family) -> Vec<DVec3> {
        let mesh = &*self.mesh;
        let mut pts: Vec<DVec3> = Vec::with_capacity(ch.faces.len() + 2);
        let ends = |f: u32, toward: Option<u32>| -> [DVec3; 2] {
            let [h0, h1] = half_edges_of(mesh, f, through);
            let (a, b) = (mid(mesh, h0), mid(mesh, h1));
            // order so that the second point is on the side of `toward` (the next face)
            match toward {
                Some(g) if mesh.twin(h0).is_some_and(|t| mesh.face(t) == g) => [b, a],
                _ => [a, b],
            }
        };
        if !ch.closed {
            pts.push(ends(ch.faces[0], ch.faces.get(1).copied())[0]);
        }
        pts.extend(ch.faces.iter().map(|&f| mesh.face_centroid(f)));
        if !ch.closed {
            let n = ch.faces.len();
            let prev = if n > 1 { Some(ch.faces[n - 2]) } else { None };
            let e = ends(ch.faces[n - 1], prev);
            pts.push(if n > 1 { e[0] } else { e[1] });
        } else if pts.len() > 2 {
            pts.push(pts[0]);
        }
        pts
    }

    /// The length of a chain's [`polyline`](Work::polyline), mm.
    pub fn length(&self, ch: &Chain, through: Family) -> f64 {
        self.polyline(ch, through).windows(2).map(|w| (w[1] - w[0]).length()).sum()
    }

    /// How far a chain runs along direction `d`: the span of its
    /// [`polyline`](Work::polyline) along `d`, mm. A principal axis is matched with the strip
    /// or the chain that spans more of it: cutting that one shortens the patch along the axis.
    pub fn span(&self, ch: &Chain, through: Family, d: DVec3) -> f64 {
        let (lo, hi) = self.polyline(ch, through).iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let x = p.dot(d);
            (lo.min(x), hi.max(x))
        });
        (hi - lo).max(0.0)
    }

    /// The principal frame of the vertices of `faces`.
    pub fn principal(&mut self, faces: &[u32]) -> Principal {
        let epoch = self.bump_vert();
        let mesh = self.mesh.clone();
        let mut verts = Vec::with_capacity(faces.len() + 16);
        for &f in faces {
            for v in mesh.faces[f as usize] {
                if self.vert_mark[v as usize] != epoch {
                    self.vert_mark[v as usize] = epoch;
                    verts.push(v);
                }
            }
        }
        pca::principal(verts.iter().map(|&v| mesh.positions[v as usize]))
    }

    /// The measure of a face set of `side`: principal frame and extents; each principal axis
    /// matched with the largest-area strip or the largest-area transversal chain, whichever
    /// spans more of it ([`Work::span`]; strip: a cut across the strips shortens it; chain: a
    /// cut between strips does); and the largest angle variation along a transversal chain.
    pub fn measure(&mut self, side: Family, faces: &[u32]) -> Measure {
        let view = self.view(side, faces);
        self.measure_view(side, &view)
    }

    pub fn measure_view(&mut self, side: Family, view: &View) -> Measure {
        let principal = self.principal(&view.faces);
        let (s_f, s_g) = self.largest(view);
        let kinds = principal.axes.map(|d| {
            let along_strip = self.span(&view.strips[s_f], side.other(), d);
            let along_chain = self.span(&view.chains[s_g], side, d);
            if along_strip >= along_chain {
                CutKind::Across
            } else {
                CutKind::Stack
            }
        });
        let a_max = view.chains.iter().map(|c| self.chain_angle(c)).fold(0.0, f64::max);
        Measure { principal, kinds, a_max }
    }

    /// The largest-area strip and transversal chain of a view (indices; the lower one on ties).
    pub fn largest(&self, view: &View) -> (usize, usize) {
        let biggest = |chs: &[Chain]| -> usize {
            (0..chs.len())
                .max_by(|&i, &j| self.chain_area(&chs[i]).total_cmp(&self.chain_area(&chs[j])).then(j.cmp(&i)))
                .unwrap_or(0)
        };
        (biggest(&view.strips), biggest(&view.chains))
    }

    /// The straight line of rung edges through `e` (a rung of one of `side`'s strips), traced
    /// both ways until a vertex that is on the boundary, singular, or on a cut of this side, or
    /// until it closes on itself.
    pub fn rung_line(&self, side: Family, e: u32) -> Line {
        let mesh = &*self.mesh;
        let s = side.index();
        let stops = |v: u32| -> bool {
            if mesh.is_boundary_vertex(v) || mesh.valence(v) != 4 {
                return true;
            }
            mesh.outgoing(v).any(|h| self.cut[s][mesh.edge(h) as usize])
        };
        let mut edges = vec![e];
        let (h, t) = mesh.edge_half_edges(e);
        'dir: for start in [Some(h), t].into_iter().flatten() {
            let mut he = start;
            loop {
                if stops(mesh.target(he)) {
                    break;
                }
                let Some(nx) = mesh.straight(he) else { break };
                let ne = mesh.edge(nx);
                if ne == e {
                    break 'dir; // closed on itself
                }
                edges.push(ne);
                he = nx;
            }
        }
        let blocked = edges.iter().any(|&x| self.cut[1 - s][x as usize]);
        let crease_deg = edges.iter().map(|&x| self.alpha[x as usize]).fold(0.0, f64::max);
        Line { edges, blocked, crease_deg }
    }

    /// Cuts `edges` on `side` and records them as added by this stage.
    pub fn apply(&mut self, side: Family, edges: &[u32]) {
        let s = side.index();
        for &e in edges {
            if !self.cut[s][e as usize] {
                self.cut[s][e as usize] = true;
                self.added[s].push(e);
            }
        }
    }

    /// Undoes [`Work::apply`] of exactly these edges (the last ones applied).
    pub fn revert(&mut self, side: Family, edges: &[u32]) {
        let s = side.index();
        let mut drop: Vec<u32> = edges.to_vec();
        drop.sort_unstable();
        for &e in edges {
            self.cut[s][e as usize] = false;
        }
        self.added[s].retain(|e| drop.binary_search(e).is_err());
    }

    /// Applies the cut lines to the patch `faces` of `side` and keeps them when every part of
    /// the patch afterwards still stacks in a simple path; otherwise undoes them. Returns
    /// whether they were kept.
    pub fn try_cut(&mut self, side: Family, faces: &[u32], lines: &[Vec<u32>]) -> bool {
        let s = side.index();
        let mut applied: Vec<u32> = lines.iter().flatten().copied().filter(|&e| !self.cut[s][e as usize]).collect();
        applied.sort_unstable();
        applied.dedup();
        if applied.is_empty() || applied.iter().any(|&e| self.cut[1 - s][e as usize]) {
            return false;
        }
        self.apply(side, &applied);
        self.clear_blocked_edges();
        let parts = self.components(side, faces);
        if parts.iter().all(|p| self.feasible(side, p)) {
            self.lines[s] += lines.len();
            true
        } else {
            self.revert(side, &applied);
            false
        }
    }

    /// [`Work::try_cut`] with every line at once, else with each line alone (keeping those that
    /// leave feasible parts). Returns whether any line was kept.
    pub fn try_cut_all_or_each(&mut self, side: Family, faces: &[u32], lines: &[Vec<u32>]) -> bool {
        if self.try_cut(side, faces, lines) {
            return true;
        }
        let mut any = false;
        for line in lines {
            any |= self.try_cut(side, faces, std::slice::from_ref(line));
        }
        any
    }
}
