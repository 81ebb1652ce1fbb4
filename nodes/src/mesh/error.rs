//! Typed errors of mesh import and validation: where ([`Location`]) and what ([`MeshErrorKind`]).
//!
//! Every message is a whole sentence that names the place (line, vertex, face or edge, with
//! indices 0-based into the file as read) and the defect, and where it helps, what to do about
//! it. Messages quote the file's text where it helps (a line that cannot be read); control
//! characters in it are escaped when the error is shown. This module only describes errors; the
//! readers and `SdqMesh::build` decide when to raise them.

use std::fmt;

use shellflow_engine::escape_controls;

/// Where in the input a defect is. Indices are 0-based into the file as read (faces in file
/// order, vertices by their first occurrence); lines are 1-based.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// A line of the file (1-based).
    Line(usize),
    /// A vertex (0-based, as numbered in the file).
    Vertex(u32),
    /// A face (0-based, in file order).
    Face(u32),
    /// An undirected edge between two vertices (as numbered in the file).
    Edge(u32, u32),
    /// The mesh as a whole.
    Mesh,
}

impl Location {
    /// The location with its vertex numbers counted as `numbering` says.
    pub fn renumbered(&self, numbering: Numbering) -> Location {
        let v = |x: u32| numbering.vertex(x);
        match *self {
            Location::Vertex(x) => Location::Vertex(v(x)),
            Location::Edge(a, b) => Location::Edge(v(a), v(b)),
            ref other => other.clone(),
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(n) => write!(f, "line {n}"),
            Location::Vertex(v) => write!(f, "vertex {v}"),
            Location::Face(i) => write!(f, "face {i}"),
            Location::Edge(a, b) => write!(f, "edge ({a}, {b})"),
            Location::Mesh => write!(f, "the mesh"),
        }
    }
}

/// A mesh that cannot be read or is not a valid SDQ mesh. `Display` gives one clear sentence
/// (the [`MeshErrorKind`]'s message, which names the place itself); with [`MeshError::file`]
/// it starts with the line of the place and counts vertices as the file does. The message can
/// quote the file's own text, so it is shown through [`escape_controls`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", escape_controls(&self.message()))]
pub struct MeshError {
    /// Where, 0-based as read (whatever the file's own numbering).
    pub location: Location,
    /// What, with vertex numbers 0-based as read.
    pub kind: MeshErrorKind,
    /// How the file names the place, when the error was found after reading (by validation):
    /// set by `import`, `None` for errors of the readers (their messages have the line).
    pub file: Option<FilePlace>,
}

/// How a mesh file numbers its vertices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Numbering {
    /// From 0 (OFF), or read as such (OBJ's 1-based and relative indices are resolved to the
    /// 0-based file index of the contract).
    #[default]
    ZeroBased,
    /// From 1: an OFF file whose faces never use index 0 and reach the vertex count.
    OneBased,
}

impl Numbering {
    /// The number the file gives to the vertex that is `v` counted from 0.
    pub fn vertex(self, v: u32) -> u32 {
        match self {
            Numbering::ZeroBased => v,
            Numbering::OneBased => v.saturating_add(1),
        }
    }
}

/// The file's own view of an error's place: its vertex numbering and the line of the record
/// (vertex or face) the location names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FilePlace {
    pub numbering: Numbering,
    pub line: Option<usize>,
}

impl MeshError {
    pub fn new(location: Location, kind: MeshErrorKind) -> Self {
        MeshError { location, kind, file: None }
    }

    /// This error as the file names its place (see [`MeshError::file`]).
    pub fn in_file(mut self, place: FilePlace) -> Self {
        self.file = Some(place);
        self
    }

    /// The sentence, before escaping: `line 14 (vertex 12): …` with the file's place, vertex
    /// numbers as the file counts them (and said so when that is from 1).
    fn message(&self) -> String {
        let Some(place) = self.file else {
            return self.kind.to_string();
        };
        let kind = self.kind.renumbered(place.numbering);
        let mut out = match place.line {
            Some(line) => format!("line {line} ({}): {kind}", self.location.renumbered(place.numbering)),
            None => kind.to_string(),
        };
        if place.numbering == Numbering::OneBased {
            out.push_str(" (vertices numbered from 1, as in the file; faces counted from 0 in file order)");
        }
        out
    }
}

/// ` (line 12)` when the line is known, else nothing.
fn at_line(line: &Option<usize>) -> String {
    match line {
        Some(n) => format!(" (line {n})"),
        None => String::new(),
    }
}

/// A short list of indices: `0, 5, 9` or `0, 5, 9, … (40 more)`.
pub(crate) fn list(items: &[u32], max: usize) -> String {
    let mut s = items.iter().take(max).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    if items.len() > max {
        s.push_str(&format!(", … ({} more)", items.len() - max));
    }
    s
}

fn polygon_name(sides: usize) -> String {
    match sides {
        3 => "a triangle".to_string(),
        5 => "a pentagon".to_string(),
        6 => "a hexagon".to_string(),
        n => format!("a {n}-gon"),
    }
}

fn odd_valence_list(groups: &[(u32, Vec<u32>)]) -> String {
    groups
        .iter()
        .enumerate()
        .map(|(i, (valence, vs))| {
            let what = if i == 0 {
                if vs.len() == 1 {
                    "interior vertex"
                } else {
                    "interior vertices"
                }
            } else {
                ""
            };
            let of = if what.is_empty() { "of".to_string() } else { format!("{what} of") };
            format!("{} {of} valence {valence} ({})", vs.len(), list(vs, 12))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// One hole of the mesh around which the strip directions turn by a quarter turn.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OddHole {
    /// Number of edges of the boundary loop.
    pub edges: usize,
    /// Boundary vertices of the loop with an odd number of faces.
    pub odd_vertices: Vec<u32>,
}

fn holonomy_hint(holes: &[OddHole]) -> String {
    if holes.is_empty() {
        return "the loop goes around a handle (no boundary loop has an odd number of vertices \
                with an odd face count), and the strip directions come back turned by a quarter \
                turn"
            .to_string();
    }
    let parts = holes
        .iter()
        .map(|h| {
            let mut vs = h.odd_vertices.clone();
            vs.sort_unstable();
            format!("the loop of {} edges ({} such vertices: {})", h.edges, vs.len(), list(&vs, 8))
        })
        .collect::<Vec<_>>()
        .join(" and ");
    format!(
        "the strip directions turn by a quarter turn around every boundary loop with an odd \
         number of vertices of odd face count, here {parts}"
    )
}

/// What is wrong. Vertex and face numbers inside are 0-based into the file as read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshErrorKind {
    #[error("the file is empty")]
    Empty,

    #[error("{}", if *vertices == 0 { "the file has no vertices and no faces".to_string() } else { format!("the mesh has no faces (it has {vertices} vertices and no face records)") })]
    NoFaces { vertices: usize },

    #[error("line {line}: {message}")]
    Syntax { line: usize, message: String },

    #[error("{format} files of this kind are not supported: {what}")]
    Unsupported { format: &'static str, what: String },

    #[error("the header promises {expected} {what}, but the file ends after {found} (at line {line})")]
    Truncated { what: &'static str, expected: usize, found: usize, line: usize },

    #[error("the import option `{option}` {message}")]
    BadOption { option: &'static str, message: String },

    #[error("the mesh is too large: {what}")]
    TooLarge { what: String },

    #[error("{}", index_out_of_range(*face, *index, *vertices, *line, hint))]
    IndexOutOfRange {
        face: u32,
        /// The index as resolved to 0-based.
        index: i64,
        vertices: usize,
        line: Option<usize>,
        hint: RangeHint,
    },

    #[error("vertex {vertex}{} has a non-finite coordinate ({x}, {y}, {z})", at_line(line))]
    NonFinite { vertex: u32, line: Option<usize>, x: f64, y: f64, z: f64 },

    #[error("face {face}{} has only {sides} vertices, but a face needs at least 3 (a degenerate face)", at_line(line))]
    TooFewSides { face: u32, sides: usize, line: Option<usize> },

    #[error("face {face} uses vertex {vertex} twice (a degenerate face)")]
    RepeatedVertex { face: u32, vertex: u32 },

    #[error(
        "face {face} collapses when duplicate vertices are welded: its vertices {a} and {b} are \
         closer than the weld tolerance ({tolerance:e}, that is {relative:e} of the bounding-box \
         diagonal); lower `weld` or set it to 0 to keep them apart"
    )]
    WeldCollapse { face: u32, a: u32, b: u32, tolerance: f64, relative: f64 },

    #[error(
        "face {face} has zero area (area {area:e}; its vertices coincide or lie on one line), a \
         degenerate face"
    )]
    ZeroArea { face: u32, area: f64 },

    #[error(
        "edge ({a}, {b}) is shared by {} faces ({}), but an edge of a surface may have at most two \
         (a non-manifold edge)",
        faces.len(), list(faces, 8)
    )]
    NonManifoldEdge { a: u32, b: u32, faces: Vec<u32> },

    #[error(
        "faces {face_a} and {face_b} both run along edge ({a}, {b}) in the same direction \
         ({a}→{b}), so their orientations disagree (one of them is flipped, or the surface cannot \
         be oriented)"
    )]
    InconsistentOrientation { a: u32, b: u32, face_a: u32, face_b: u32 },

    #[error(
        "vertex {vertex} is non-manifold: its {faces} faces form {fans} separate fans (the surface \
         touches itself at this point)"
    )]
    NonManifoldVertex { vertex: u32, faces: u32, fans: u32 },

    #[error("{}", non_quad(*face, *sides, *boundary, *non_quads, *triangles, *total))]
    NonQuad {
        face: u32,
        sides: usize,
        /// Whether the face touches the boundary.
        boundary: bool,
        /// How many faces of the mesh are not quads.
        non_quads: usize,
        /// How many faces of the mesh are triangles.
        triangles: usize,
        total: usize,
    },

    #[error(
        "the mesh has interior vertices of odd valence, so its edges cannot be two-coloured into \
         strips (inside an SDQ mesh every valence is even: 2, 4, 6, 8, …): {}",
        odd_valence_list(groups)
    )]
    OddValence {
        /// (valence, interior vertices of that valence), by valence.
        groups: Vec<(u32, Vec<u32>)>,
    },

    #[error(
        "the edges cannot be two-coloured into strips although every interior valence is even: \
         going around a loop through edge ({a}, {b}) (between faces {face_a} and {face_b}) the \
         colour comes back swapped; {}; an SDQ mesh needs even holonomy around every hole and \
         handle",
        holonomy_hint(holes)
    )]
    OddHolonomy { a: u32, b: u32, face_a: u32, face_b: u32, holes: Vec<OddHole> },
}

impl MeshErrorKind {
    /// The same defect with every vertex number counted as `numbering` says (face numbers and
    /// everything else unchanged). The one place that knows which fields are vertices.
    pub fn renumbered(&self, numbering: Numbering) -> MeshErrorKind {
        let v = |x: u32| numbering.vertex(x);
        let mut k = self.clone();
        match &mut k {
            MeshErrorKind::NonFinite { vertex, .. }
            | MeshErrorKind::RepeatedVertex { vertex, .. }
            | MeshErrorKind::NonManifoldVertex { vertex, .. } => *vertex = v(*vertex),
            MeshErrorKind::WeldCollapse { a, b, .. }
            | MeshErrorKind::NonManifoldEdge { a, b, .. }
            | MeshErrorKind::InconsistentOrientation { a, b, .. } => {
                (*a, *b) = (v(*a), v(*b));
            }
            MeshErrorKind::OddValence { groups } => {
                groups.iter_mut().flat_map(|(_, vs)| vs.iter_mut()).for_each(|x| *x = v(*x));
            }
            MeshErrorKind::OddHolonomy { a, b, holes, .. } => {
                (*a, *b) = (v(*a), v(*b));
                holes.iter_mut().flat_map(|h| h.odd_vertices.iter_mut()).for_each(|x| *x = v(*x));
            }
            MeshErrorKind::IndexOutOfRange { index, .. } => {
                if numbering == Numbering::OneBased {
                    *index += 1;
                }
            }
            MeshErrorKind::Empty
            | MeshErrorKind::NoFaces { .. }
            | MeshErrorKind::Syntax { .. }
            | MeshErrorKind::Unsupported { .. }
            | MeshErrorKind::Truncated { .. }
            | MeshErrorKind::BadOption { .. }
            | MeshErrorKind::TooLarge { .. }
            | MeshErrorKind::TooFewSides { .. }
            | MeshErrorKind::ZeroArea { .. }
            | MeshErrorKind::NonQuad { .. } => {}
        }
        k
    }
}

/// What an out-of-range index suggests about the file's numbering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RangeHint {
    None,
    /// The file's faces never use vertex 0 and reach exactly one past the last vertex.
    LooksOneBased,
    /// OBJ numbering: index as written (1-based, or negative = relative).
    Obj {
        written: i64,
    },
}

fn index_out_of_range(face: u32, index: i64, vertices: usize, line: Option<usize>, hint: &RangeHint) -> String {
    let at = at_line(&line);
    match hint {
        RangeHint::Obj { written } => {
            if *written == 0 {
                format!(
                    "face {face}{at} refers to vertex index 0, which OBJ does not allow (OBJ \
                     numbers vertices from 1, or from -1 backwards)"
                )
            } else if *written < 0 {
                format!(
                    "face {face}{at} refers to vertex {written} (relative), which points before \
                     the first vertex (only {} vertices precede it)",
                    (index - *written).max(0)
                )
            } else {
                format!(
                    "face {face}{at} refers to vertex {written} (OBJ numbering from 1), but the \
                     file has {vertices} vertices (1..{vertices})"
                )
            }
        }
        _ => {
            let range = if vertices == 0 { "none".to_string() } else { format!("indices 0..{}", vertices - 1) };
            let mut s = if index < 0 {
                format!(
                    "face {face}{at} refers to vertex {index}, but vertex indices cannot be \
                     negative (the file has {vertices} vertices, {range})"
                )
            } else {
                format!(
                    "face {face}{at} refers to vertex {index}, but the file has {vertices} \
                     vertices ({range})"
                )
            };
            if *hint == RangeHint::LooksOneBased {
                s.push_str("; the file looks 1-based (no face uses vertex 0)");
            }
            s
        }
    }
}

fn non_quad(face: u32, sides: usize, boundary: bool, non_quads: usize, triangles: usize, total: usize) -> String {
    let shape = polygon_name(sides);
    let mut s = if boundary {
        format!("face {face} is {shape} ({sides} sides) on the boundary")
    } else {
        format!("face {face} is {shape} ({sides} sides) inside the mesh")
    };
    if triangles == total {
        s.push_str(&format!(
            "; all {total} faces are triangles: this is a triangle mesh (such as the input of an \
             SDQ generator), not an SDQ quad mesh"
        ));
    } else if non_quads > 1 {
        s.push_str(&format!("; {non_quads} of the {total} faces are not quads"));
    }
    s.push_str("; shellflow needs all-quad SDQ (strip-decomposable quad) meshes, on the boundary too");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_message_reads_like_the_brief() {
        let e = MeshErrorKind::IndexOutOfRange {
            face: 17,
            index: 1111,
            vertices: 1111,
            line: None,
            hint: RangeHint::LooksOneBased,
        };
        assert_eq!(
            e.to_string(),
            "face 17 refers to vertex 1111, but the file has 1111 vertices (indices 0..1110); \
             the file looks 1-based (no face uses vertex 0)"
        );
    }

    #[test]
    fn odd_valence_message_lists_groups() {
        let e = MeshErrorKind::OddValence { groups: vec![(3, vec![0, 5]), (5, vec![7])] };
        let s = e.to_string();
        assert!(s.ends_with("2 interior vertices of valence 3 (0, 5), 1 of valence 5 (7)"), "{s}");
    }
}
