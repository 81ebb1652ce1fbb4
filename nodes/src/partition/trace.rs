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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{cylinder, enneper};
    use crate::mesh::{BuildOptions, RawMesh};
    use glam::DVec3;

    /// A flat `n × n` grid; vertex `(i, j)` is `j (n + 1) + i`.
    fn grid(n: u32) -> SdqMesh {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                positions.push(DVec3::new(i as f64, j as f64, 0.0));
            }
        }
        let id = |i: u32, j: u32| j * (n + 1) + i;
        let faces = (0..n * n)
            .map(|k| (k % n, k / n))
            .map(|(i, j)| vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        SdqMesh::build(RawMesh { positions, faces: faces.collect() }, &BuildOptions::default()).unwrap()
    }

    fn half_edge(mesh: &SdqMesh, a: u32, b: u32) -> u32 {
        (0..mesh.num_half_edges() as u32).find(|&h| mesh.origin(h) == a && mesh.target(h) == b).unwrap()
    }

    const O: CutOrigin = CutOrigin::Given;

    #[test]
    fn a_trace_runs_straight_to_the_boundary() {
        let m = grid(4);
        let mut cuts = SideCuts::new(m.num_edges());
        // Along y = 2 from (0, 2): vertices 10, 11, …, 14.
        assert_eq!(trace(&m, &mut cuts, half_edge(&m, 10, 11), None, O), (TraceEnd::Boundary(14), 4));
        for i in 10..14 {
            assert!(cuts.is_cut(m.edge_between(i, i + 1).unwrap()));
        }
        assert_eq!(cuts.mask.iter().filter(|&&c| c).count(), 4);
    }

    #[test]
    fn a_trace_stops_at_a_t_junction_on_either_side() {
        let m = grid(4);
        // A cut touching (2, 2) = vertex 12 from above, then from below.
        for side_edge in [(12, 17), (7, 12)] {
            let mut cuts = SideCuts::new(m.num_edges());
            cuts.cut(m.edge_between(side_edge.0, side_edge.1).unwrap(), O);
            assert_eq!(trace(&m, &mut cuts, half_edge(&m, 10, 11), None, O), (TraceEnd::Cut(12), 2), "{side_edge:?}");
        }
    }

    #[test]
    fn a_trace_stops_before_a_cut_ahead_and_after_its_length() {
        let m = grid(4);
        let mut cuts = SideCuts::new(m.num_edges());
        cuts.cut(m.edge_between(13, 14).unwrap(), O);
        assert_eq!(trace(&m, &mut cuts, half_edge(&m, 10, 11), None, O), (TraceEnd::Cut(13), 3));
        let mut cuts = SideCuts::new(m.num_edges());
        assert_eq!(trace(&m, &mut cuts, half_edge(&m, 10, 11), Some(2), O), (TraceEnd::Length(12), 2));
        assert_eq!(line_edges(&m, half_edge(&m, 10, 11), 9).len(), 4);
    }

    #[test]
    fn a_trace_around_a_tube_stops_when_it_closes() {
        // 8 quads around, 3 along: the two inner parallels are closed lines of regular vertices.
        let m = SdqMesh::build(cylinder(50.0, 100.0, 360.0, 8, 3).unwrap(), &BuildOptions::default()).unwrap();
        let v = 8; // first vertex of the second parallel
        let h = m.outgoing(v).find(|&h| m.target(h) / 8 == 1).unwrap();
        let mut cuts = SideCuts::new(m.num_edges());
        assert_eq!(trace(&m, &mut cuts, h, None, O), (TraceEnd::Cut(v), 8));
        assert_eq!(line_edges(&m, h, 100).len(), 8);
    }

    #[test]
    fn a_trace_stops_at_a_singular_vertex() {
        let m = SdqMesh::build(enneper(2, 300.0, 3).unwrap(), &BuildOptions::default()).unwrap();
        // Vertex 0 is the D6; come in along one of its spokes from the boundary.
        let out = m.outgoing(0).next().unwrap();
        let far = line_edges(&m, out, 10);
        assert_eq!(far.len(), 3);
        let start =
            (0..m.num_half_edges() as u32).find(|&h| m.edge(h) == far[2] && m.is_boundary_vertex(m.origin(h))).unwrap();
        let mut cuts = SideCuts::new(m.num_edges());
        assert_eq!(trace(&m, &mut cuts, start, None, O), (TraceEnd::Singular(0), 3));
    }
}
