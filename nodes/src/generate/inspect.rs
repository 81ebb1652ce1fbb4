//! Combinatorial facts about a `RawMesh`, computed from its faces alone.
//!
//! Used by the generators' tests and for diagnostics: counts, Euler characteristic, boundary
//! loops, genus, interior vertex valences and whether the faces are consistently oriented. It
//! assumes nothing about the input and never fails, but it is not the SDQ validation (that is
//! `mesh::SdqMesh::build`): it does not check the two-colouring, the strips or the geometry.

use crate::mesh::RawMesh;
use std::collections::BTreeMap;

/// What [`inspect`] found. Vertices that no face uses are counted in `vertices` but belong to no
/// component.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawTopology {
    pub vertices: usize,
    pub edges: usize,
    pub faces: usize,
    /// True when every face has four distinct vertices.
    pub all_quads: bool,
    /// Edge-connected components of faces.
    pub components: usize,
    /// Edges with exactly one face.
    pub boundary_edges: usize,
    /// Edges with more than two faces.
    pub non_manifold_edges: usize,
    /// Connected components of the boundary edges (one per boundary loop of a manifold mesh).
    pub boundary_loops: usize,
    /// `V − E + F` over the used vertices.
    pub euler: i64,
    /// Total genus `(2·components − boundary_loops − euler) / 2`, when the mesh is an oriented
    /// manifold (otherwise `None`).
    pub genus: Option<i64>,
    /// No directed edge is used twice: neighbouring faces traverse their shared edge in opposite
    /// directions.
    pub consistently_oriented: bool,
    /// Number of interior vertices of each valence (edges at the vertex).
    pub interior_valences: BTreeMap<usize, usize>,
    /// Interior vertices of valence ≠ 4, as `(vertex, valence)`, by vertex index.
    pub singular: Vec<(u32, usize)>,
}

/// Computes the [`RawTopology`] of `raw`. Out-of-range vertex indices are ignored.
pub fn inspect(raw: &RawMesh) -> RawTopology {
    let nv = raw.positions.len();
    let mut directed: Vec<(u32, u32)> = Vec::new();
    let mut undirected: Vec<(u32, u32, u32)> = Vec::new(); // (lo, hi, face)
    let mut used = vec![false; nv];
    let mut all_quads = true;
    for (f, face) in raw.faces.iter().enumerate() {
        let n = face.len();
        let mut distinct = face.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if n != 4 || distinct.len() != 4 {
            all_quads = false;
        }
        for k in 0..n {
            let (a, b) = (face[k], face[(k + 1) % n]);
            if a as usize >= nv || b as usize >= nv || a == b {
                continue;
            }
            used[a as usize] = true;
            used[b as usize] = true;
            directed.push((a, b));
            undirected.push((a.min(b), a.max(b), f as u32));
        }
    }
    directed.sort_unstable();
    let consistently_oriented = directed.windows(2).all(|w| w[0] != w[1]);
    undirected.sort_unstable();

    let mut faces_uf = UnionFind::new(raw.faces.len());
    let mut boundary_uf = UnionFind::new(nv);
    let mut on_boundary = vec![false; nv];
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); nv];
    let (mut edges, mut boundary_edges, mut non_manifold_edges) = (0, 0, 0);
    let mut i = 0;
    while i < undirected.len() {
        let (lo, hi, f0) = undirected[i];
        let mut j = i + 1;
        while j < undirected.len() && undirected[j].0 == lo && undirected[j].1 == hi {
            faces_uf.union(f0 as usize, undirected[j].2 as usize);
            j += 1;
        }
        edges += 1;
        neighbours[lo as usize].push(hi);
        neighbours[hi as usize].push(lo);
        match j - i {
            1 => {
                boundary_edges += 1;
                on_boundary[lo as usize] = true;
                on_boundary[hi as usize] = true;
                boundary_uf.union(lo as usize, hi as usize);
            }
            2 => {}
            _ => non_manifold_edges += 1,
        }
        i = j;
    }

    let mut boundary_roots: Vec<usize> = (0..nv).filter(|&v| on_boundary[v]).map(|v| boundary_uf.find(v)).collect();
    boundary_roots.sort_unstable();
    boundary_roots.dedup();
    let boundary_loops = boundary_roots.len();

    let mut face_roots: Vec<usize> =
        (0..raw.faces.len()).filter(|&f| !raw.faces[f].is_empty()).map(|f| faces_uf.find(f)).collect();
    face_roots.sort_unstable();
    face_roots.dedup();
    let components = face_roots.len();

    let used_vertices = used.iter().filter(|&&u| u).count();
    let euler = used_vertices as i64 - edges as i64 + raw.faces.len() as i64;
    let twice_genus = 2 * components as i64 - boundary_loops as i64 - euler;
    let genus = (consistently_oriented && non_manifold_edges == 0 && twice_genus % 2 == 0).then_some(twice_genus / 2);

    let mut interior_valences = BTreeMap::new();
    let mut singular = Vec::new();
    for v in 0..nv {
        if !used[v] || on_boundary[v] {
            continue;
        }
        let valence = neighbours[v].len();
        *interior_valences.entry(valence).or_insert(0) += 1;
        if valence != 4 {
            singular.push((v as u32, valence));
        }
    }

    RawTopology {
        vertices: nv,
        edges,
        faces: raw.faces.len(),
        all_quads,
        components,
        boundary_edges,
        non_manifold_edges,
        boundary_loops,
        euler,
        genus,
        consistently_oriented,
        interior_valences,
        singular,
    }
}

struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        Self { parent: (0..n).collect() }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}
