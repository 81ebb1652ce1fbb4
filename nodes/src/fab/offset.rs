//! Surface thickening (the paper's Section 4.3, "offsetting"): the two walls of the double
//! shell, each side's paths moved onto its wall.
//!
//! **Normals.** Vertex normals and offset directions come from [`crate::mesh::normals`]: a
//! vertex is moved by `o · d`, `d` its offset direction (the unit normal on a smooth mesh, longer
//! where the faces around it bend, so the wall stays `o` from every face's plane); a path
//! point's normal interpolates its rung's two unit vertex normals.
//!
//! **Walls.** The total thickness is `t` (default `4n`, nozzle `n` = 2.5 mm) and each side is
//! moved `o = t/2 − 0.5n` (default `1.5n`) along the vertex normals: the U side to the front
//! (`+o`) and the V side to the back (`−o`), or the other way round with
//! [`UWall::Back`]. The bead centres of the two walls are then `2o = t − n` apart, the beads
//! (width `n`) fill `[o − n/2, o + n/2]` on each side, the outer faces are `t` apart and the
//! hollow between the inner faces is `2o − n = t − 2n` wide.
//!
//! **Paths on the walls.** Each side's strips are traced again (see `paths`) on its wall, the
//! mesh with every vertex moved by `±o` along its normal, with the layer width set to `n`. The
//! rungs of the wall have their own lengths (longer on the convex side, shorter on the concave
//! one), so N is chosen again per strip and `h`, `T` are exact on the wall: a path point minus
//! `h·T` is the point below it on the wall. The paths lie on the wall mesh's bilinear quads.
//!
//! [`WallMesh`] is that moved mesh, per piece, for viewing. This module does not detect
//! self-intersections of strongly curved offsets (the paper's normal offset is "adequate for low
//! surface detail").

use glam::DVec3;
use rayon::prelude::*;

use super::checks;
use super::layout::{SideIndex, StripSpec};
use super::model::{Piece, WallMesh};
pub use super::options::{OffsetOptions, UWall};
use super::paths::{build_piece, wall_options};
use super::{summary, FabError, PathSet, Shells};
use crate::mesh::normals::{self, VertexNormals};
use crate::mesh::{Family, SdqMesh};

/// Unit vertex normals: the normalised mean of each vertex's face normals.
pub fn vertex_normals(mesh: &SdqMesh) -> Vec<DVec3> {
    normals::vertex_normals(mesh).unit
}

/// Per vertex, the displacement of a unit offset (see [`crate::mesh::normals`]).
pub fn offset_directions(mesh: &SdqMesh) -> Vec<DVec3> {
    normals::vertex_normals(mesh).offset
}

/// The wall mesh of `faces` moved by `offset` along the offset directions.
pub(crate) fn wall_mesh(mesh: &SdqMesh, normals: &VertexNormals, faces: &[u32], offset: f64) -> WallMesh {
    let mut verts: Vec<u32> = faces.iter().flat_map(|&f| mesh.faces[f as usize]).collect();
    verts.sort_unstable();
    verts.dedup();
    let local = |v: u32| verts.binary_search(&v).expect("vertex of a listed face") as u32;
    WallMesh {
        positions: verts.iter().map(|&v| mesh.positions[v as usize] + normals.offset[v as usize] * offset).collect(),
        faces: faces.iter().map(|&f| mesh.faces[f as usize].map(local)).collect(),
        mesh_vertex: verts.clone(),
        mesh_face: faces.to_vec(),
    }
}

/// What a piece is rebuilt from: side, patch, faces, removed faces, strips.
pub(crate) type PieceSpec = (Family, u32, Vec<u32>, Vec<u32>, Vec<StripSpec>);

/// Rebuilds every piece of a stage on its wall (module docs): strips re-traced with the layer
/// width `n`, wall meshes, layer checks, and the wall-distance check across the two sides.
/// Where `keep[i]` is given, piece `i` is that piece as it is (only its wall check is redone).
/// Pieces are built in parallel; the result does not depend on the thread count.
pub(crate) fn build_walls(
    mesh: &SdqMesh,
    pieces: &[PieceSpec],
    keep: &[Option<&Piece>],
    path_opts: &super::PathOptions,
    opts: &OffsetOptions,
) -> Result<Vec<Piece>, FabError> {
    let normals = normals::vertex_normals(mesh);
    let wall_opts = wall_options(path_opts, opts);
    let mut index = [SideIndex::new(mesh.num_faces()), SideIndex::new(mesh.num_faces())];
    for (key, p) in pieces.iter().enumerate() {
        index[p.0.index()].add(key as u32, &p.4);
    }
    let mut pieces: Vec<Piece> = pieces
        .par_iter()
        .enumerate()
        .map(|(key, (side, patch, faces, removed, specs))| {
            if let Some(Some(piece)) = keep.get(key) {
                return Ok((*piece).clone());
            }
            let o = opts.signed_offset(*side);
            let mut piece = build_piece(
                mesh,
                &normals,
                *side,
                *patch,
                faces.clone(),
                removed.clone(),
                specs,
                &index[side.index()],
                key as u32,
                &wall_opts,
                o,
            )?;
            let printed = piece.printed_faces();
            piece.wall = Some(wall_mesh(mesh, &normals, &printed, o));
            piece.summary = summary::summarize(&piece);
            Ok(piece)
        })
        .collect::<Result<_, FabError>>()?;
    let walls = checks::check_walls(mesh, &pieces, opts);
    for (piece, check) in pieces.iter_mut().zip(walls) {
        piece.checks.walls = Some(check);
    }
    Ok(pieces)
}

/// The specification of a piece's strips, to rebuild it.
pub(crate) fn specs_of(piece: &Piece) -> Vec<StripSpec> {
    piece.strips.iter().map(|s| StripSpec { faces: s.faces.clone(), closed: s.closed }).collect()
}

/// The Offset stage: both sides' paths moved onto their walls (module docs).
pub fn offset(paths: &PathSet, opts: &OffsetOptions) -> Result<Shells, FabError> {
    opts.validate()?;
    let list: Vec<_> =
        paths.pieces.iter().map(|p| (p.side, p.patch, p.faces.clone(), p.removed_faces.clone(), specs_of(p))).collect();
    let pieces = build_walls(&paths.mesh, &list, &[], &paths.params.paths, opts)?;
    let mut params = paths.params.clone();
    params.offset = Some(*opts);
    Ok(Shells { mesh: paths.mesh.clone(), params, pieces, screws: Vec::new(), tolerance: None })
}
