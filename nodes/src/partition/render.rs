//! A picture of one side of a partition: faces coloured by patch, the side's strip sides as thin
//! lines, cut edges thick red, edges cut on both sides thick cyan (the D2 overlaps), a dark dot on every unsupported face, singular
//! vertices as discs; back faces are shaded like front ones. It only builds a [`Scene`]; the caller picks the camera and renders.

use super::Partition;
use crate::mesh::Family;
use crate::render::{palette, Scene};

/// Cyan, for edges cut on both sides (the paper draws the D2 overlap so).
pub const SHARED: [u8; 4] = [0x00, 0xB4, 0xD8, 255];

/// Near-black, for a dot on each unsupported face.
pub const UNSUPPORTED: [u8; 4] = [0x10, 0x10, 0x10, 255];

/// The scene of side `family` of `p` (see the module docs).
pub fn side_scene(p: &Partition, family: Family) -> Scene {
    let mesh = &*p.mesh;
    let side = p.side(family);
    let mut scene = Scene::new();
    // Patch colours matter more here than which way faces wind.
    scene.dim_back_faces = false;
    scene.add_faces(&mesh.positions, &mesh.faces, |f| palette::patch_color(side.face_patch[f] as usize));
    let is_shared = |e: u32| p.shared_edges.binary_search(&e).is_ok();
    for (e, &[a, b]) in mesh.edges.iter().enumerate() {
        if mesh.edge_family[e] == family && !side.is_cut(e as u32) {
            scene.add_line(mesh.positions[a as usize], mesh.positions[b as usize], [40, 40, 40, 110], 0.6);
        }
    }
    for &e in &side.cut {
        let [a, b] = mesh.edges[e as usize];
        let color = if is_shared(e) { SHARED } else { palette::CUT };
        scene.add_line(mesh.positions[a as usize], mesh.positions[b as usize], color, 3.0);
    }
    for patch in &side.patches {
        for &f in &patch.unsupported {
            scene.add_point(mesh.face_centroid(f), UNSUPPORTED, 2.0);
        }
    }
    scene.add_singularities(mesh, 5.0);
    scene
}
