//! Tracing cuts along edge lines: from a half-edge, straight on through regular vertices.
//!
//! A trace cuts the edge of its current half-edge and moves to the straight continuation at the
//! half-edge's end vertex `b`. It stops, after cutting, when `b` is on the boundary or singular,
//! when a given number of edges has been cut, or when a cut of the same side already meets `b`
//! from either side (a T-junction: both side edges at `b` are checked); and, before cutting, when
//! the edge is already cut (it joined an existing cut head-on, or closed on itself). Every step
//! cuts a new edge, so a trace ends after at most as many steps as there are edges.
//!
//! This module only walks and marks edges; which traces to start is `topo`'s business.

use crate::mesh::SdqMesh;

use super::CutOrigin;

/// One side's cut edges while they are being made, with what made each.
pub(crate) struct SideCuts {
    pub mask: Vec<bool>,
    pub origin: Vec<Option<CutOrigin>>,
}

impl SideCuts {
    pub fn new(edges: usize) -> Self {
        SideCuts { mask: vec![false; edges], origin: vec![None; edges] }
    }

    #[inline]
    pub fn is_cut(&self, e: u32) -> bool {
        self.mask[e as usize]
    }

    /// Cuts `e` (recording `origin` unless it was cut before). Returns whether it was new.
    pub fn cut(&mut self, e: u32, origin: CutOrigin) -> bool {
        if self.mask[e as usize] {
            return false;
        }
        self.mask[e as usize] = true;
        self.origin[e as usize] = Some(origin);
        true
    }
}

/// Where a trace stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TraceEnd {
    /// At this boundary vertex.
    Boundary(u32),
    /// At this singular vertex.
    Singular(u32),
    /// At this vertex, on a cut already there (head-on, closing, or a T-junction).
    Cut(u32),
    /// At this regular interior vertex, after the requested number of edges.
    Length(u32),
}

/// Cuts from half-edge `he` straight on (see the module docs), at most `max_edges` edges when
/// given. Returns where it stopped and how many edges it cut.
pub(crate) fn trace(
    mesh: &SdqMesh,
    cuts: &mut SideCuts,
    mut he: u32,
    max_edges: Option<u32>,
    origin: CutOrigin,
) -> (TraceEnd, u32) {
    let mut n = 0u32;
    loop {
        let e = mesh.edge(he);
        if cuts.is_cut(e) {
            return (TraceEnd::Cut(mesh.origin(he)), n);
        }
        cuts.cut(e, origin);
        n += 1;
        let b = mesh.target(he);
        if mesh.is_boundary_vertex(b) {
            return (TraceEnd::Boundary(b), n);
        }
        if mesh.valence(b) != 4 {
            return (TraceEnd::Singular(b), n);
        }
        if max_edges == Some(n) {
            return (TraceEnd::Length(b), n);
        }
        // b is interior and regular, so `he` has a twin and a straight continuation.
        let left = mesh.edge(mesh.next(he));
        let right = mesh.edge(mesh.prev(mesh.twin(he).expect("an edge into an interior vertex is interior")));
        if cuts.is_cut(left) || cuts.is_cut(right) {
            return (TraceEnd::Cut(b), n);
        }
        he = mesh.straight(he).expect("a regular interior vertex has a straight continuation");
    }
}

/// The edges from half-edge `he` straight on, at most `max_edges` of them, stopping after the
/// boundary or a singular vertex, or when the line closes (cuts are ignored). For measuring, not
/// cutting.
pub(crate) fn line_edges(mesh: &SdqMesh, start: u32, max_edges: u32) -> Vec<u32> {
    let mut out = Vec::new();
    let mut he = start;
    while (out.len() as u32) < max_edges {
        out.push(mesh.edge(he));
        match mesh.straight(he) {
            Some(h) if h != start => he = h,
            _ => break,
        }
    }
    out
}
