//! Validating a [`RawMesh`] and building the [`SdqMesh`] from it.
//!
//! The checks run in this order, and the first failing one is reported: faces present; every
//! face has at least 3 corners and in-range indices; finite coordinates; no face repeats a
//! vertex; no face of zero area; every edge has at most two faces, which traverse it in
//! opposite directions; every vertex's faces form one fan; every face is a quad; every interior
//! valence is even; the edges can be two-coloured (even holonomy around every hole and
//! handle). Then the edges, the colouring, the strips, the boundary loops, the components and
//! the genus are computed, in O(n).
//!
//! Vertex numbers in error messages are file indices (`vertex_source`). This module does not
//! read files or weld.

use glam::DVec3;

use super::error::{Location, MeshError, MeshErrorKind, OddHole, RangeHint};
use super::model::{face_he, next_he, prev_he, BuildOptions, SdqMesh, Singularity, UChoice, NO_TWIN};
use super::raw::bbox_of;
use super::{strips, Family, RawMesh};
use rayon::prelude::*;

/// How faces are laid out in the flat corner array: all quads (`he = 4f + k`) or general
/// polygons (only used to report what is wrong with a mesh that has non-quads).
trait Layout {
    fn corners(&self) -> &[u32];
    fn next(&self, h: u32) -> u32;
    fn prev(&self, h: u32) -> u32;
    fn face(&self, h: u32) -> u32;
    #[inline]
    fn target(&self, h: u32) -> u32 {
        self.corners()[self.next(h) as usize]
    }
}

struct Quads<'a>(&'a [u32]);

impl Layout for Quads<'_> {
    #[inline]
    fn corners(&self) -> &[u32] {
        self.0
    }
    #[inline]
    fn next(&self, h: u32) -> u32 {
        next_he(h)
    }
    #[inline]
    fn prev(&self, h: u32) -> u32 {
        prev_he(h)
    }
    #[inline]
    fn face(&self, h: u32) -> u32 {
        face_he(h)
    }
}

struct Polys {
    corners: Vec<u32>,
    start: Vec<u32>,
    face_of: Vec<u32>,
}

impl Layout for Polys {
    fn corners(&self) -> &[u32] {
        &self.corners
    }
    fn next(&self, h: u32) -> u32 {
        let f = self.face_of[h as usize] as usize;
        if h + 1 == self.start[f + 1] {
            self.start[f]
        } else {
            h + 1
        }
    }
    fn prev(&self, h: u32) -> u32 {
        let f = self.face_of[h as usize] as usize;
        if h == self.start[f] {
            self.start[f + 1] - 1
        } else {
            h - 1
        }
    }
    fn face(&self, h: u32) -> u32 {
        self.face_of[h as usize]
    }
}

fn err(location: Location, kind: MeshErrorKind) -> MeshError {
    MeshError::new(location, kind)
}

/// The outgoing half-edges of every vertex, with their targets (CSR, ascending half-edge).
struct Outgoing {
    offsets: Vec<u32>,
    entries: Vec<[u32; 2]>,
}

impl Outgoing {
    fn new<L: Layout>(l: &L, n_v: usize) -> Outgoing {
        let corners = l.corners();
        let mut offsets = vec![0u32; n_v + 1];
        for &v in corners {
            offsets[v as usize + 1] += 1;
        }
        for i in 0..n_v {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![[0u32; 2]; corners.len()];
        for (h, &v) in corners.iter().enumerate() {
            let slot = &mut fill[v as usize];
            entries[*slot as usize] = [h as u32, l.target(h as u32)];
            *slot += 1;
        }
        Outgoing { offsets, entries }
    }

    #[inline]
    fn of(&self, v: u32) -> &[[u32; 2]] {
        &self.entries[self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize]
    }
}

/// Marks a half-edge or vertex with a defect in the parallel passes.
const BAD: u32 = u32::MAX - 1;

/// Pairs half-edges into twins; refuses edges with more than two faces and edges two faces
/// traverse in the same direction. Runs in parallel; on a defect, the sequential pass below
/// finds and words it.
fn pair_twins<L: Layout + Sync>(l: &L, out: &Outgoing, src: &[u32]) -> Result<Vec<u32>, MeshError> {
    let corners = l.corners();
    let twins: Vec<u32> = (0..corners.len() as u32)
        .into_par_iter()
        .map(|h| {
            let (a, b) = (corners[h as usize], l.target(h));
            let n_same = out.of(a).iter().filter(|e| e[1] == b).count();
            let mut rev = out.of(b).iter().filter(|e| e[1] == a);
            let t = rev.next();
            if n_same > 1 || rev.next().is_some() {
                BAD
            } else {
                t.map_or(NO_TWIN, |e| e[0])
            }
        })
        .collect();
    if twins.contains(&BAD) {
        return pair_twins_sequential(l, out, src);
    }
    Ok(twins)
}

fn pair_twins_sequential<L: Layout>(l: &L, out: &Outgoing, src: &[u32]) -> Result<Vec<u32>, MeshError> {
    let n_h = l.corners().len();
    let mut twins = vec![NO_TWIN; n_h];
    let n_v = out.offsets.len() - 1;
    for a in 0..n_v as u32 {
        let list = out.of(a);
        for (i, &[h, b]) in list.iter().enumerate() {
            if twins[h as usize] != NO_TWIN {
                continue;
            }
            let same = list.iter().enumerate().filter(|&(j, e)| j != i && e[1] == b).map(|(_, e)| e[0]);
            let rev = out.of(b).iter().filter(|e| e[1] == a).map(|e| e[0]);
            let (n_same, n_rev) = (same.clone().count() + 1, rev.clone().count());
            if n_same + n_rev > 2 {
                let mut faces: Vec<u32> = std::iter::once(h).chain(same).chain(rev).map(|h| l.face(h)).collect();
                faces.sort_unstable();
                let (fa, fb) = (src[a as usize], src[b as usize]);
                return Err(err(
                    Location::Edge(fa.min(fb), fa.max(fb)),
                    MeshErrorKind::NonManifoldEdge { a: fa.min(fb), b: fa.max(fb), faces },
                ));
            }
            if n_same == 2 {
                let other = same.clone().next().unwrap_or(h);
                let (f1, f2) = (l.face(h), l.face(other));
                let (fa, fb) = (src[a as usize], src[b as usize]);
                return Err(err(
                    Location::Edge(fa.min(fb), fa.max(fb)),
                    MeshErrorKind::InconsistentOrientation { a: fa, b: fb, face_a: f1.min(f2), face_b: f1.max(f2) },
                ));
            }
            if let Some(t) = rev.clone().next() {
                twins[h as usize] = t;
                twins[t as usize] = h;
            }
        }
    }
    Ok(twins)
}

/// The first outgoing half-edge of `v` (the boundary one at a boundary vertex) if its faces
/// form one fan, else `BAD`.
fn fan_start<L: Layout>(l: &L, list: &[[u32; 2]], twins: &[u32]) -> u32 {
    let deg = list.len() as u32;
    let mut boundary = list.iter().filter(|e| twins[e[0] as usize] == NO_TWIN);
    let start = match boundary.next() {
        Some(e) => e[0],
        None => list[0][0],
    };
    if boundary.next().is_some() {
        return BAD;
    }
    let mut count = 1u32;
    let mut h = start;
    loop {
        let n = twins[l.prev(h) as usize];
        if n == NO_TWIN || n == start || count > deg {
            break;
        }
        h = n;
        count += 1;
    }
    if count == deg {
        start
    } else {
        BAD
    }
}

/// Checks that every vertex's faces form one fan; returns, per vertex, its first outgoing
/// half-edge (the boundary one at a boundary vertex) and its valence (number of faces).
fn fans<L: Layout + Sync>(
    l: &L,
    out: &Outgoing,
    twins: &[u32],
    src: &[u32],
) -> Result<(Vec<u32>, Vec<u32>), MeshError> {
    let n_v = out.offsets.len() - 1;
    let (vertex_he, valence): (Vec<u32>, Vec<u32>) = (0..n_v as u32)
        .into_par_iter()
        .map(|v| {
            let list = out.of(v);
            (fan_start(l, list, twins), list.len() as u32)
        })
        .unzip();
    if !vertex_he.contains(&BAD) {
        return Ok((vertex_he, valence));
    }
    // Report the first vertex whose faces do not form one fan.
    let v = vertex_he.iter().position(|&h| h == BAD).expect("a BAD entry exists") as u32;
    let list = out.of(v);
    Err(err(
        Location::Vertex(src[v as usize]),
        MeshErrorKind::NonManifoldVertex {
            vertex: src[v as usize],
            faces: list.len() as u32,
            fans: count_fans(l, list, twins),
        },
    ))
}

fn count_fans<L: Layout>(l: &L, list: &[[u32; 2]], twins: &[u32]) -> u32 {
    let mut seen = vec![false; list.len()];
    let pos = |h: u32| list.iter().position(|e| e[0] == h);
    let mut fans = 0;
    // boundary fans first (from their boundary half-edge), then cycles
    let starts: Vec<usize> =
        (0..list.len()).filter(|&i| twins[list[i][0] as usize] == NO_TWIN).chain(0..list.len()).collect();
    for i in starts {
        if seen[i] {
            continue;
        }
        fans += 1;
        let mut h = list[i][0];
        while let Some(p) = pos(h) {
            if seen[p] {
                break;
            }
            seen[p] = true;
            let n = twins[l.prev(h) as usize];
            if n == NO_TWIN {
                break;
            }
            h = n;
        }
    }
    fans
}

/// Boundary loops as cycles of half-edges (see [`SdqMesh::boundary_loops`]).
fn boundary_loops<L: Layout>(l: &L, twins: &[u32]) -> Vec<Vec<u32>> {
    let mut seen = vec![false; twins.len()];
    let mut loops = Vec::new();
    for h0 in 0..twins.len() as u32 {
        if twins[h0 as usize] != NO_TWIN || seen[h0 as usize] {
            continue;
        }
        let mut lp = Vec::new();
        let mut h = h0;
        loop {
            seen[h as usize] = true;
            lp.push(h);
            // the next boundary half-edge leaves target(h): rotate clockwise from next(h)
            let mut g = l.next(h);
            let mut guard = 0usize;
            while twins[g as usize] != NO_TWIN && guard <= twins.len() {
                g = l.next(twins[g as usize]);
                guard += 1;
            }
            h = g;
            if h == h0 || seen[h as usize] {
                break;
            }
        }
        loops.push(lp);
    }
    loops
}

impl SdqMesh {
    /// Validates `raw` and builds the model. Vertex indices in `raw` are file indices (as
    /// produced by the readers, after `RawMesh::weld`, which only redirects indices); vertices
    /// that no face uses are dropped, and `vertex_source` maps each kept vertex to its file
    /// index. Every defect is reported as a [`MeshError`]; bad input never panics.
    pub fn build(raw: RawMesh, opts: &BuildOptions) -> Result<SdqMesh, MeshError> {
        let RawMesh { positions, faces } = raw;
        let n_file = positions.len();
        if faces.is_empty() {
            return Err(err(
                Location::Mesh,
                if n_file == 0 { MeshErrorKind::Empty } else { MeshErrorKind::NoFaces { vertices: n_file } },
            ));
        }
        if n_file >= u32::MAX as usize || faces.len() >= (u32::MAX / 4) as usize {
            return Err(err(
                Location::Mesh,
                MeshErrorKind::TooLarge { what: format!("{n_file} vertices and {} faces", faces.len()) },
            ));
        }

        // Corners: at least 3, in range, no repeats.
        let mut all_quads = true;
        let mut n_corners = 0usize;
        for (fi, f) in faces.iter().enumerate() {
            if f.len() < 3 {
                return Err(err(
                    Location::Face(fi as u32),
                    MeshErrorKind::TooFewSides { face: fi as u32, sides: f.len(), line: None },
                ));
            }
            all_quads &= f.len() == 4;
            n_corners += f.len();
            if let Some(&i) = f.iter().find(|&&i| i as usize >= n_file) {
                let (lo, hi) = faces.iter().flatten().fold((u32::MAX, 0), |(lo, hi), &i| (lo.min(i), hi.max(i)));
                let hint = if lo >= 1 && hi as usize == n_file { RangeHint::LooksOneBased } else { RangeHint::None };
                return Err(err(
                    Location::Face(fi as u32),
                    MeshErrorKind::IndexOutOfRange {
                        face: fi as u32,
                        index: i as i64,
                        vertices: n_file,
                        line: None,
                        hint,
                    },
                ));
            }
        }
        if n_corners >= u32::MAX as usize {
            return Err(err(Location::Mesh, MeshErrorKind::TooLarge { what: format!("{n_corners} face corners") }));
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            let p = positions[i];
            return Err(err(
                Location::Vertex(i as u32),
                MeshErrorKind::NonFinite { vertex: i as u32, line: None, x: p.x, y: p.y, z: p.z },
            ));
        }
        for (fi, f) in faces.iter().enumerate() {
            if let Some(v) = repeated(f) {
                return Err(err(
                    Location::Face(fi as u32),
                    MeshErrorKind::RepeatedVertex { face: fi as u32, vertex: v },
                ));
            }
        }

        // Drop unused vertices; `src` maps compact → file index.
        let mut new_index = vec![u32::MAX; n_file];
        for f in &faces {
            for &i in f {
                new_index[i as usize] = 0;
            }
        }
        let mut src = Vec::with_capacity(n_file);
        let mut compact = Vec::with_capacity(n_file);
        for (i, slot) in new_index.iter_mut().enumerate() {
            if *slot == 0 {
                *slot = src.len() as u32;
                src.push(i as u32);
                compact.push(positions[i]);
            }
        }
        let positions = compact;
        let n_v = positions.len();
        let mut corners = Vec::with_capacity(n_corners);
        for f in &faces {
            corners.extend(f.iter().map(|&i| new_index[i as usize]));
        }
        drop(new_index);

        // Zero area (relative to the face's own size).
        {
            let degenerate = |c: &[u32]| {
                let area = face_area(&positions, c);
                (area.is_nan() || area <= 1e-12 * perimeter(&positions, c).powi(2)).then_some(area)
            };
            let zero = if all_quads {
                corners.par_chunks_exact(4).position_first(|c| degenerate(c).is_some())
            } else {
                let mut start = 0usize;
                faces.iter().position(|f| {
                    start += f.len();
                    degenerate(&corners[start - f.len()..start]).is_some()
                })
            };
            if let Some(fi) = zero {
                let start: usize = faces[..fi].iter().map(|f| f.len()).sum();
                let area = degenerate(&corners[start..start + faces[fi].len()]).unwrap_or(0.0);
                return Err(err(Location::Face(fi as u32), MeshErrorKind::ZeroArea { face: fi as u32, area }));
            }
        }

        if !all_quads {
            return Err(polygon_error(faces, corners, n_v, &src));
        }
        drop(faces);

        // Topology.
        let quads = Quads(&corners);
        let out = Outgoing::new(&quads, n_v);
        let twins = pair_twins(&quads, &out, &src)?;
        let (vertex_he, valence) = fans(&quads, &out, &twins, &src)?;
        drop(out);
        let is_boundary = |v: usize| twins[vertex_he[v] as usize] == NO_TWIN;

        // Odd interior valences.
        {
            let mut odd: Vec<(u32, u32)> =
                (0..n_v).filter(|&v| valence[v] % 2 == 1 && !is_boundary(v)).map(|v| (valence[v], src[v])).collect();
            if !odd.is_empty() {
                odd.sort_unstable();
                let mut groups: Vec<(u32, Vec<u32>)> = Vec::new();
                for (val, v) in odd {
                    match groups.last_mut() {
                        Some((g, vs)) if *g == val => vs.push(v),
                        _ => groups.push((val, vec![v])),
                    }
                }
                let first = groups[0].1[0];
                return Err(err(Location::Vertex(first), MeshErrorKind::OddValence { groups }));
            }
        }

        // Colouring: one bit per face, the colour class of its edge 0 (0 = U); edge k of
        // face f has class bit[f] ^ (k & 1).
        let n_f = corners.len() / 4;
        let start_bit = match opts.u {
            UChoice::First => 0u8,
            UChoice::Second => 1u8,
        };
        let mut bit = vec![2u8; n_f];
        let mut comp = vec![0u32; n_f];
        let mut components = 0u32;
        let mut stack = Vec::new();
        for f0 in 0..n_f {
            if bit[f0] != 2 {
                continue;
            }
            bit[f0] = start_bit;
            comp[f0] = components;
            stack.push(f0 as u32);
            while let Some(f) = stack.pop() {
                let bf = bit[f as usize];
                for k in 0..4u32 {
                    let t = twins[(4 * f + k) as usize];
                    if t == NO_TWIN {
                        continue;
                    }
                    let g = (t >> 2) as usize;
                    let want = bf ^ ((k ^ t) & 1) as u8;
                    if bit[g] == 2 {
                        bit[g] = want;
                        comp[g] = components;
                        stack.push(g as u32);
                    } else if bit[g] != want {
                        let h = 4 * f + k;
                        let (a, b) = (src[corners[h as usize] as usize], src[quads.target(h) as usize]);
                        let loops = boundary_loops(&quads, &twins);
                        let holes = loops
                            .iter()
                            .filter(|lp| comp[face_he(lp[0]) as usize] == components)
                            .filter_map(|lp| {
                                let odd: Vec<u32> = lp
                                    .iter()
                                    .map(|&h| corners[h as usize])
                                    .filter(|&v| valence[v as usize] % 2 == 1)
                                    .map(|v| src[v as usize])
                                    .collect();
                                (odd.len() % 2 == 1).then_some(OddHole { edges: lp.len(), odd_vertices: odd })
                            })
                            .collect();
                        return Err(err(
                            Location::Edge(a.min(b), a.max(b)),
                            MeshErrorKind::OddHolonomy {
                                a: a.min(b),
                                b: a.max(b),
                                face_a: f.min(g as u32),
                                face_b: f.max(g as u32),
                                holes,
                            },
                        ));
                    }
                }
            }
            components += 1;
        }
        drop(stack);

        // Edges, numbered by their first half-edge.
        let n_h = corners.len();
        let mut he_edge = vec![0u32; n_h];
        let mut edges = Vec::with_capacity(n_h / 2 + n_h / 8);
        let mut edge_he = Vec::with_capacity(n_h / 2 + n_h / 8);
        let mut edge_family = Vec::with_capacity(n_h / 2 + n_h / 8);
        for h in 0..n_h as u32 {
            let t = twins[h as usize];
            if t != NO_TWIN && t < h {
                he_edge[h as usize] = he_edge[t as usize];
                continue;
            }
            let e = edges.len() as u32;
            he_edge[h as usize] = e;
            let (a, b) = (corners[h as usize], quads.target(h));
            edges.push([a.min(b), a.max(b)]);
            edge_he.push([h, t]);
            let class = bit[(h >> 2) as usize] ^ (h & 1) as u8;
            edge_family.push(if class == 0 { Family::U } else { Family::V });
        }
        drop(bit);

        let boundary_loops = boundary_loops(&quads, &twins);

        // Genus per component.
        let nc = components as usize;
        let mut counts = vec![[0i64; 4]; nc]; // V, E, F, loops
        for &c in &comp {
            counts[c as usize][2] += 1;
        }
        for eh in &edge_he {
            counts[comp[(eh[0] >> 2) as usize] as usize][1] += 1;
        }
        for &h in &vertex_he {
            counts[comp[(h >> 2) as usize] as usize][0] += 1;
        }
        for lp in &boundary_loops {
            counts[comp[(lp[0] >> 2) as usize] as usize][3] += 1;
        }
        let genus = counts.iter().map(|[v, e, f, b]| ((2 - (v - e + f) - b) / 2).max(0) as u32).sum();
        drop(comp);

        let singularities = (0..n_v)
            .filter(|&v| valence[v] != 4 && !is_boundary(v))
            .map(|v| Singularity { vertex: v as u32, valence: valence[v] })
            .collect();

        let faces: Vec<[u32; 4]> = corners.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
        drop(corners);
        let bbox = bbox_of(&positions).unwrap_or((DVec3::ZERO, DVec3::ZERO));

        let mut mesh = SdqMesh {
            positions,
            faces,
            vertex_source: src,
            source_vertices: n_file,
            edges,
            edge_family,
            singularities,
            boundary_loops,
            components: nc,
            genus,
            u: opts.u,
            twins,
            he_edge,
            edge_he,
            vertex_he,
            valence,
            strips: [Vec::new(), Vec::new()],
            face_strip: [Vec::new(), Vec::new()],
            bbox,
        };
        let ((su, fu), (sv, fv)) =
            rayon::join(|| strips::extract(&mesh, Family::U), || strips::extract(&mesh, Family::V));
        mesh.strips = [su, sv];
        mesh.face_strip = [fu, fv];
        Ok(mesh)
    }
}

/// The area of a polygon as the sum of its fan triangles' areas (from corner 0).
fn face_area(positions: &[DVec3], c: &[u32]) -> f64 {
    let p0 = positions[c[0] as usize];
    (1..c.len() - 1)
        .map(|k| 0.5 * (positions[c[k] as usize] - p0).cross(positions[c[k + 1] as usize] - p0).length())
        .sum()
}

fn perimeter(positions: &[DVec3], c: &[u32]) -> f64 {
    (0..c.len()).map(|k| positions[c[k] as usize].distance(positions[c[(k + 1) % c.len()] as usize])).sum()
}

/// A vertex that a face uses twice.
fn repeated(f: &[u32]) -> Option<u32> {
    if let [a, b, c, d] = *f {
        if a == b || a == c || a == d {
            return Some(a);
        }
        if b == c || b == d {
            return Some(b);
        }
        return (c == d).then_some(c);
    }
    for i in 0..f.len() {
        if f[i + 1..].contains(&f[i]) {
            return Some(f[i]);
        }
    }
    None
}

/// The error for a mesh with non-quad faces: a topology defect if there is one, else the first
/// interior non-quad (or, failing that, the first boundary one).
fn polygon_error(faces: Vec<Vec<u32>>, corners: Vec<u32>, n_v: usize, src: &[u32]) -> MeshError {
    let n_f = faces.len();
    let mut start = Vec::with_capacity(n_f + 1);
    let mut face_of = Vec::with_capacity(corners.len());
    start.push(0u32);
    for (fi, f) in faces.iter().enumerate() {
        face_of.extend(std::iter::repeat_n(fi as u32, f.len()));
        start.push(face_of.len() as u32);
    }
    let polys = Polys { corners, start, face_of };
    let out = Outgoing::new(&polys, n_v);
    let twins = match pair_twins(&polys, &out, src) {
        Ok(t) => t,
        Err(e) => return e,
    };
    if let Err(e) = fans(&polys, &out, &twins, src) {
        return e;
    }
    let non_quads = faces.iter().filter(|f| f.len() != 4).count();
    let triangles = faces.iter().filter(|f| f.len() == 3).count();
    let on_boundary = |fi: usize| (polys.start[fi]..polys.start[fi + 1]).any(|h| twins[h as usize] == NO_TWIN);
    let interior = (0..n_f).find(|&fi| faces[fi].len() != 4 && !on_boundary(fi));
    let (fi, boundary) = match interior {
        Some(fi) => (fi, false),
        None => ((0..n_f).find(|&fi| faces[fi].len() != 4).unwrap_or(0), true),
    };
    err(
        Location::Face(fi as u32),
        MeshErrorKind::NonQuad { face: fi as u32, sides: faces[fi].len(), boundary, non_quads, triangles, total: n_f },
    )
}
