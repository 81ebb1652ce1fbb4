//! Vertex normals and offset directions of an SDQ mesh: how far and which way each vertex moves
//! when the surface is thickened into the double shell's walls.
//!
//! A face's normal is the normalised average of its two triangles' unit normals
//! ([`SdqMesh::face_normal`]); the mesh is consistently oriented, so these agree across it (the
//! *front* is the side its faces wind counter-clockwise around). A vertex's **unit normal** is the
//! normalised mean of its faces' normals.
//!
//! A vertex's **offset direction** `d` is the displacement of a unit offset: the vector that
//! puts the vertex at distance 1 from the plane of each of its faces, in the least-squares
//! sense — `(Σ fᵢfᵢᵀ + λI) d = Σ fᵢ + λn`, with the faces' normals `fᵢ`, the unit normal `n` and
//! a small `λ` (a tenth of the face count) that settles the directions the faces leave free
//! (along a crease, around a flat vertex). On a smooth mesh `d ≈ n`, the paper's offset along
//! the normals; where faces bend, `|d| > 1` keeps the walls at the stated distance from every
//! face's plane (a mitre), so a coarse mesh's double shell is as thick as a fine one's. `|d|` is
//! at most [`MAX_OFFSET_STRETCH`].
//!
//! Stages that trace paths on the walls (`fab`) and the tilt cut that measures print directions
//! on them (`geometric`) both use these, so both see the same walls. This module does not
//! offset anything itself.

use glam::{DMat3, DVec3};

use super::SdqMesh;

/// The longest offset direction: a vertex is moved at most this many times the offset (a crease
/// sharper than about 120° is offset by at most twice the distance along its normal).
pub const MAX_OFFSET_STRETCH: f64 = 2.0;

/// Per vertex, its unit normal and its offset direction (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct VertexNormals {
    pub unit: Vec<DVec3>,
    pub offset: Vec<DVec3>,
}

impl VertexNormals {
    /// The position of vertex `v` moved by `distance` (signed, along the front) from the mesh.
    #[inline]
    pub fn offset_position(&self, mesh: &SdqMesh, v: u32, distance: f64) -> DVec3 {
        mesh.positions[v as usize] + self.offset[v as usize] * distance
    }
}

/// The vertex normals and offset directions of `mesh` (module docs).
pub fn vertex_normals(mesh: &SdqMesh) -> VertexNormals {
    let face: Vec<DVec3> = (0..mesh.num_faces() as u32).map(|f| mesh.face_normal(f)).collect();
    let n_v = mesh.num_vertices();
    let mut sum = vec![DVec3::ZERO; n_v];
    let mut outer = vec![DMat3::ZERO; n_v];
    let mut count = vec![0u32; n_v];
    for (f, q) in mesh.faces.iter().enumerate() {
        let n = face[f];
        let nn = DMat3::from_cols(n * n.x, n * n.y, n * n.z);
        for &v in q {
            sum[v as usize] += n;
            outer[v as usize] += nn;
            count[v as usize] += 1;
        }
    }
    let unit: Vec<DVec3> = sum.iter().map(|n| n.normalize_or_zero()).collect();
    let offset = (0..n_v)
        .map(|v| {
            let n = unit[v];
            if count[v] == 0 || n == DVec3::ZERO {
                return n;
            }
            let lambda = 0.1 * count[v] as f64;
            let a = outer[v] + DMat3::from_diagonal(DVec3::splat(lambda));
            let b = sum[v] + n * lambda;
            let d = if a.determinant().abs() > 1e-12 { a.inverse() * b } else { n };
            // Never against the normal, never longer than the stretch allows.
            let along = d.dot(n);
            let d = if along.is_finite() && along > 0.0 { d } else { n };
            let len = d.length();
            if len > MAX_OFFSET_STRETCH {
                d * (MAX_OFFSET_STRETCH / len)
            } else {
                d
            }
        })
        .collect();
    VertexNormals { unit, offset }
}
