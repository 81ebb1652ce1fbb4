//! One step of quad midpoint subdivision: every quad split into four.
//!
//! New vertices are edge midpoints (one per undirected edge, shared by the faces on both sides)
//! and face centres (the mean of the four corners). The refined mesh keeps every original vertex
//! with its index and valence, so singularities, boundary loops and genus are unchanged, and
//! every new vertex is regular; an SDQ mesh stays SDQ. Positions are linear: nothing is projected
//! back onto an analytic surface (refine the generator's resolution for that) and nothing is
//! smoothed.
//!
//! Numbering, so that the default U family of the refined mesh is the original one:
//!
//! - vertices: the `V` original vertices, then the `E` edge midpoints in the order their edges
//!   are first met (faces in order, edges `k = 0..4` of each), then the `F` face centres;
//! - faces: sub-face `4f + k` of face `f = [c0, c1, c2, c3]` is `[c_k, m_k, centre, m_(k−1)]`,
//!   where `m_k` is the midpoint of edge `k` (`c_k → c_(k+1)`): it starts at corner `k` and runs
//!   along edge `k`, so its first edge has edge `k`'s colour.

use super::{check_faces, GenerateError};
use crate::mesh::RawMesh;

/// Splits every quad of `raw` into four (see the module docs for the numbering). Refuses faces
/// that are not quads, that use a vertex twice or that name a vertex out of range.
pub fn refine(raw: &RawMesh) -> Result<RawMesh, GenerateError> {
    let nv = raw.positions.len();
    let nf = raw.faces.len();
    check_faces("refine", 4 * nf as u64)?;
    let mut corners: Vec<[u32; 4]> = Vec::with_capacity(nf);
    for (f, face) in raw.faces.iter().enumerate() {
        let quad: [u32; 4] =
            face.as_slice().try_into().map_err(|_| GenerateError::NotQuad { face: f, sides: face.len() })?;
        for (k, &v) in quad.iter().enumerate() {
            if v as usize >= nv {
                return Err(GenerateError::VertexOutOfRange { face: f, vertex: v, vertices: nv });
            }
            if quad[..k].contains(&v) {
                return Err(GenerateError::RepeatedVertex { face: f, vertex: v });
            }
        }
        corners.push(quad);
    }

    // Half-edge h = 4f + k runs c_k → c_(k+1). Bucket the half-edges by their lower endpoint
    // (compressed rows); an undirected edge is then named by the first slot of its lower
    // endpoint's row whose upper endpoint matches.
    let nh = 4 * nf;
    let mut row_start = vec![0u32; nv + 1];
    for quad in &corners {
        for k in 0..4 {
            let lo = quad[k].min(quad[(k + 1) % 4]);
            row_start[lo as usize + 1] += 1;
        }
    }
    for v in 0..nv {
        row_start[v + 1] += row_start[v];
    }
    let mut fill = row_start.clone();
    let mut slot_hi = vec![0u32; nh];
    for quad in &corners {
        for k in 0..4 {
            let (a, b) = (quad[k], quad[(k + 1) % 4]);
            let (lo, hi) = (a.min(b), a.max(b));
            let s = &mut fill[lo as usize];
            slot_hi[*s as usize] = hi;
            *s += 1;
        }
    }
    drop(fill);

    const NONE: u32 = u32::MAX;
    let mut slot_mid = vec![NONE; nh];
    let mut he_mid = vec![0u32; nh];
    let mut positions = raw.positions.clone();
    positions.reserve(nh / 2 + nf + 4);
    for (f, quad) in corners.iter().enumerate() {
        for k in 0..4 {
            let (a, b) = (quad[k], quad[(k + 1) % 4]);
            let (lo, hi) = (a.min(b), a.max(b));
            let row = row_start[lo as usize] as usize..row_start[lo as usize + 1] as usize;
            let first = row.start
                + slot_hi[row].iter().position(|&x| x == hi).expect("every half-edge was bucketed in its row");
            if slot_mid[first] == NONE {
                slot_mid[first] = positions.len() as u32;
                positions.push(0.5 * (raw.positions[a as usize] + raw.positions[b as usize]));
            }
            he_mid[4 * f + k] = slot_mid[first];
        }
    }
    let centre0 = positions.len() as u32;
    positions.extend(corners.iter().map(|q| 0.25 * q.iter().map(|&v| raw.positions[v as usize]).sum::<glam::DVec3>()));

    let mut faces = Vec::with_capacity(nh);
    for (f, quad) in corners.iter().enumerate() {
        let centre = centre0 + f as u32;
        for k in 0..4 {
            faces.push(vec![quad[k], he_mid[4 * f + k], centre, he_mid[4 * f + (k + 3) % 4]]);
        }
    }
    Ok(RawMesh { positions, faces })
}
