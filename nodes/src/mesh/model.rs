//! The validated SDQ mesh: an all-quad, manifold, consistently oriented mesh with implicit
//! half-edges, its two-colouring into the families U and V, and both families' strips.
//!
//! This module holds the data and the queries the partitioning stages use. Construction and
//! validation are in `build`, strip extraction in `strips`. It does not read files, cut, or
//! compute anything about fabrication.
//!
//! **Half-edges** are implicit: half-edge `he = 4*f + k` runs from `faces[f][k]` to
//! `faces[f][(k+1) % 4]`, with the face on its left (faces are counter-clockwise seen from the
//! front). Only the twins are stored. There are no half-edges outside the mesh: a boundary edge
//! has one half-edge, whose twin is `None`.
//!
//! **Vertex numbers** are compact (`0..positions.len()`); `vertex_source[v]` is the vertex's
//! index in the file as read (its first occurrence when duplicates were welded). Vertices that
//! no face uses are dropped. Faces keep file order, so face `i` is the file's `i`-th face.

use glam::DVec3;

use super::{Family, RawMesh};

/// The next half-edge in the same quad.
#[inline]
pub(crate) fn next_he(he: u32) -> u32 {
    (he & !3) | ((he + 1) & 3)
}

/// The previous half-edge in the same quad.
#[inline]
pub(crate) fn prev_he(he: u32) -> u32 {
    (he & !3) | ((he + 3) & 3)
}

/// The opposite half-edge in the same quad.
#[inline]
pub(crate) fn opposite_he(he: u32) -> u32 {
    (he & !3) | ((he + 2) & 3)
}

/// The face of a half-edge.
#[inline]
pub(crate) fn face_he(he: u32) -> u32 {
    he >> 2
}

/// Stored in the twin table for a half-edge on the boundary (no twin).
pub const NO_TWIN: u32 = u32::MAX;

/// Which colour class is called U.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum UChoice {
    /// Per edge-connected component, the colour class of the first edge (vertices 0→1) of that
    /// component's lowest-numbered face is U. Deterministic.
    #[default]
    First,
    /// The other class: the first edge of each component's lowest-numbered face is V.
    Second,
}

/// Options of [`SdqMesh::build`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildOptions {
    pub u: UChoice,
}

/// An interior vertex whose valence (number of faces) is not 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Singularity {
    /// Compact vertex index (see [`SdqMesh::vertex_source`] for the file index).
    pub vertex: u32,
    /// Number of faces around it: 2 (D2), 6 (D6), 8 (D8), …
    pub valence: u32,
}

/// A strip of one family: a maximal chain of quads joined through their rungs (the edges of
/// the other family's colour). Its two sides are polylines of its own family's colour.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Strip {
    /// The faces in order along the strip.
    pub faces: Vec<u32>,
    /// The rung edges crossed: `rungs[i]` is the rung before `faces[i]` (between `faces[i-1]`
    /// and `faces[i]`). An open strip has `faces.len() + 1` rungs: the first and the last are
    /// boundary edges (the strip's ends). A closed strip has `faces.len()` rungs, `rungs[0]`
    /// lying between the last face and the first.
    pub rungs: Vec<u32>,
    /// Whether the strip closes on itself (a ring of quads).
    pub closed: bool,
}

/// A validated SDQ mesh. Build it with [`SdqMesh::build`] (or `mesh::import`). The public
/// fields are the model's data and must be treated as read-only: the private tables are derived
/// from them.
///
/// It serializes (serde) as its primary data only (positions, faces, vertex sources, the U
/// choice) and is rebuilt, deterministically, when deserialized; so its encoding is compact
/// and its hash identifies the mesh and its colouring.
#[derive(Clone, Debug, PartialEq)]
pub struct SdqMesh {
    /// Vertex positions, compact vertex numbering.
    pub positions: Vec<DVec3>,
    /// Quads, in file order; counter-clockwise seen from the front.
    pub faces: Vec<[u32; 4]>,
    /// For each (compact) vertex, its index in the file as read: the first occurrence in the
    /// file of the vertices welded into it.
    pub vertex_source: Vec<u32>,
    /// How many vertices the input had (before welding and dropping unused ones).
    pub source_vertices: usize,
    /// Undirected edges as sorted vertex pairs, numbered in order of their first half-edge.
    pub edges: Vec<[u32; 2]>,
    /// The colour (family) of each edge. In every quad, opposite edges have the same colour and
    /// neighbouring edges differ.
    pub edge_family: Vec<Family>,
    /// Interior vertices of valence ≠ 4, sorted by vertex.
    pub singularities: Vec<Singularity>,
    /// Boundary loops, each a cycle of boundary **half-edges** in the direction they run in
    /// their faces (the mesh on the left, so outer boundaries run counter-clockwise seen from
    /// the front). A loop's vertices are the half-edges' origins. Loops are ordered by their
    /// lowest half-edge, and each starts at its lowest half-edge.
    pub boundary_loops: Vec<Vec<u32>>,
    /// Number of edge-connected components.
    pub components: usize,
    /// The total genus: for each component, g = (2 − χ − b)/2 with χ = V − E + F and b its
    /// number of boundary loops; summed over the components.
    pub genus: u32,
    /// The choice of U this mesh was built with.
    pub u: UChoice,
    pub(crate) twins: Vec<u32>,
    pub(crate) he_edge: Vec<u32>,
    pub(crate) edge_he: Vec<[u32; 2]>,
    pub(crate) vertex_he: Vec<u32>,
    pub(crate) valence: Vec<u32>,
    pub(crate) strips: [Vec<Strip>; 2],
    /// per family, per face: (strip index, position in strip)
    pub(crate) face_strip: [Vec<[u32; 2]>; 2],
    pub(crate) bbox: (DVec3, DVec3),
}

/// The half-edges leaving a vertex, in rotational order; see [`SdqMesh::outgoing`].
#[derive(Clone, Debug)]
pub struct Outgoing<'a> {
    mesh: &'a SdqMesh,
    start: u32,
    cur: u32,
}

impl Iterator for Outgoing<'_> {
    type Item = u32;
    fn next(&mut self) -> Option<u32> {
        if self.cur == NO_TWIN {
            return None;
        }
        let h = self.cur;
        let n = self.mesh.twins[prev_he(h) as usize];
        self.cur = if n == self.start { NO_TWIN } else { n };
        Some(h)
    }
}

impl SdqMesh {
    /// Number of (compact) vertices.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of faces (quads).
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }

    /// Number of undirected edges.
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }

    /// Number of half-edges (4 per face).
    pub fn num_half_edges(&self) -> usize {
        self.twins.len()
    }

    // ---- half-edges ----

    /// The next half-edge in the same face (counter-clockwise).
    #[inline]
    pub fn next(&self, he: u32) -> u32 {
        next_he(he)
    }

    /// The previous half-edge in the same face.
    #[inline]
    pub fn prev(&self, he: u32) -> u32 {
        prev_he(he)
    }

    /// The half-edge opposite in the same quad (`next(next(he))`).
    #[inline]
    pub fn opposite(&self, he: u32) -> u32 {
        opposite_he(he)
    }

    /// The face a half-edge belongs to.
    #[inline]
    pub fn face(&self, he: u32) -> u32 {
        face_he(he)
    }

    /// The vertex a half-edge leaves.
    #[inline]
    pub fn origin(&self, he: u32) -> u32 {
        self.faces[(he >> 2) as usize][(he & 3) as usize]
    }

    /// The vertex a half-edge enters.
    #[inline]
    pub fn target(&self, he: u32) -> u32 {
        self.faces[(he >> 2) as usize][((he + 1) & 3) as usize]
    }

    /// The oppositely directed half-edge of the neighbouring face, `None` on the boundary.
    #[inline]
    pub fn twin(&self, he: u32) -> Option<u32> {
        let t = self.twins[he as usize];
        (t != NO_TWIN).then_some(t)
    }

    /// The twin table: `twins()[he]` is the twin of `he`, or [`NO_TWIN`] on the boundary.
    pub fn twins(&self) -> &[u32] {
        &self.twins
    }

    /// The half-edge leaving `target(he)` straight on: across the opposite edge at a regular
    /// (interior, valence-4) vertex, that is `next(twin(next(he)))`. `None` when `target(he)`
    /// is on the boundary or singular. This is the step of separatrix tracing.
    #[inline]
    pub fn straight(&self, he: u32) -> Option<u32> {
        let b = self.target(he);
        if self.valence[b as usize] != 4 || self.is_boundary_vertex(b) {
            return None;
        }
        self.twin(next_he(he)).map(next_he)
    }

    // ---- edges ----

    /// The undirected edge of a half-edge.
    #[inline]
    pub fn edge(&self, he: u32) -> u32 {
        self.he_edge[he as usize]
    }

    /// The half-edges of an edge: the lower-numbered one, and the other unless on the boundary.
    #[inline]
    pub fn edge_half_edges(&self, e: u32) -> (u32, Option<u32>) {
        let [a, b] = self.edge_he[e as usize];
        (a, (b != NO_TWIN).then_some(b))
    }

    /// Whether an edge has only one face.
    #[inline]
    pub fn is_boundary_edge(&self, e: u32) -> bool {
        self.edge_he[e as usize][1] == NO_TWIN
    }

    /// The edge between two (compact) vertices, if there is one.
    pub fn edge_between(&self, a: u32, b: u32) -> Option<u32> {
        for h in self.outgoing(a) {
            if self.target(h) == b {
                return Some(self.edge(h));
            }
            let p = prev_he(h);
            if self.origin(p) == b {
                return Some(self.edge(p));
            }
        }
        None
    }

    // ---- vertices ----

    /// Number of faces around a vertex (for interior vertices also the number of edges).
    #[inline]
    pub fn valence(&self, v: u32) -> u32 {
        self.valence[v as usize]
    }

    /// Whether a vertex lies on a boundary loop.
    #[inline]
    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        self.twins[self.vertex_he[v as usize] as usize] == NO_TWIN
    }

    /// Whether a vertex is an interior vertex of valence ≠ 4.
    pub fn is_singular(&self, v: u32) -> bool {
        self.valence(v) != 4 && !self.is_boundary_vertex(v)
    }

    /// One half-edge leaving `v`: for a boundary vertex the one along the boundary (the first
    /// of [`outgoing`](Self::outgoing)).
    #[inline]
    pub fn vertex_half_edge(&self, v: u32) -> u32 {
        self.vertex_he[v as usize]
    }

    /// The half-edges leaving `v`, one per face around it (so `valence(v)` of them), in
    /// counter-clockwise order seen from the front (each next one is `twin(prev(he))`). At a
    /// boundary vertex the first one runs along the boundary, and the last face's other
    /// boundary edge (which enters `v`) has no outgoing half-edge, so it is not listed; it is
    /// `prev` of the last one.
    pub fn outgoing(&self, v: u32) -> Outgoing<'_> {
        let start = self.vertex_he[v as usize];
        Outgoing { mesh: self, start, cur: start }
    }

    /// The file index of a (compact) vertex.
    #[inline]
    pub fn file_vertex(&self, v: u32) -> u32 {
        self.vertex_source[v as usize]
    }

    // ---- strips ----

    /// The strips of a family, ordered by their lowest-numbered face. A strip runs in the
    /// direction of that face's lower-numbered edge of the strip's own colour (so on a grid
    /// whose face 0 has its edge 0 along +x, U strips run along +x and V strips along +y).
    pub fn strips(&self, family: Family) -> &[Strip] {
        &self.strips[family.index()]
    }

    /// The strip of `family` through a face, and the face's position in it:
    /// `strips(family)[s].faces[p] == face`.
    pub fn strip_of(&self, family: Family, face: u32) -> (usize, usize) {
        let [s, p] = self.face_strip[family.index()][face as usize];
        (s as usize, p as usize)
    }

    /// Which side of its face's strip of `family` a half-edge of `family`'s colour (a side edge
    /// of that strip) lies on: 0 or 1, the same side for every face along the strip (side 0 is
    /// the one on the right of the strip's direction, seen from the front). So two strips that
    /// touch can say on which of their sides they touch.
    #[inline]
    pub fn strip_side(&self, family: Family, he: u32) -> u8 {
        let f = face_he(he) as usize;
        let [s, p] = self.face_strip[family.index()][f];
        // The face is entered through this rung; its edge after the entry is side 0.
        let entry_rung = self.strips[family.index()][s as usize].rungs[p as usize];
        if self.he_edge[prev_he(he) as usize] == entry_rung {
            0
        } else {
            1
        }
    }

    // ---- geometry ----

    /// The axis-aligned bounding box `(min, max)`.
    pub fn bbox(&self) -> (DVec3, DVec3) {
        self.bbox
    }

    /// The unit normal of a face: the normalised average of the unit normals of its two
    /// triangles (0, 1, 2) and (0, 2, 3). A triangle of zero area contributes nothing.
    pub fn face_normal(&self, f: u32) -> DVec3 {
        let [a, b, c, d] = self.faces[f as usize].map(|v| self.positions[v as usize]);
        let n1 = (b - a).cross(c - a).normalize_or_zero();
        let n2 = (c - a).cross(d - a).normalize_or_zero();
        (n1 + n2).normalize_or_zero()
    }

    /// The average of a face's four vertices.
    pub fn face_centroid(&self, f: u32) -> DVec3 {
        let [a, b, c, d] = self.faces[f as usize].map(|v| self.positions[v as usize]);
        (a + b + c + d) * 0.25
    }

    /// The family of the edges a strip of `family` crosses (its rungs): the other one.
    pub fn rung_family(family: Family) -> Family {
        family.other()
    }
}

/// The serialized form of an [`SdqMesh`]: what it is built from.
#[derive(serde::Serialize)]
struct Wire<'a> {
    positions: &'a [DVec3],
    faces: &'a [[u32; 4]],
    vertex_source: &'a [u32],
    source_vertices: usize,
    u: UChoice,
}

#[derive(serde::Deserialize)]
struct WireOwned {
    positions: Vec<DVec3>,
    faces: Vec<[u32; 4]>,
    vertex_source: Vec<u32>,
    source_vertices: usize,
    u: UChoice,
}

impl serde::Serialize for SdqMesh {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        Wire {
            positions: &self.positions,
            faces: &self.faces,
            vertex_source: &self.vertex_source,
            source_vertices: self.source_vertices,
            u: self.u,
        }
        .serialize(serializer)
    }
}

impl<'de> serde::Deserialize<'de> for SdqMesh {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let w = WireOwned::deserialize(deserializer)?;
        let raw = RawMesh { positions: w.positions, faces: w.faces.iter().map(|f| f.to_vec()).collect() };
        let mut mesh = SdqMesh::build(raw, &super::BuildOptions { u: w.u }).map_err(D::Error::custom)?;
        if w.vertex_source.len() != mesh.positions.len() {
            return Err(D::Error::custom("an SdqMesh's vertex sources do not match its vertices"));
        }
        mesh.vertex_source = w.vertex_source;
        mesh.source_vertices = w.source_vertices;
        Ok(mesh)
    }
}
