//! The primitives a picture is made of, in world coordinates (millimetres), and helpers that add
//! meshes and polylines. Nothing here projects or draws; see `raster`.

use super::palette;
use crate::mesh::{Family, RawMesh, SdqMesh};
use glam::DVec3;

/// A flat-coloured triangle. `normal`, when given, is used for shading instead of the
/// triangle's own (so both halves of a non-planar quad shade alike); either way the winding of
/// `p` decides which side is the front.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub p: [DVec3; 3],
    /// RGBA, not premultiplied.
    pub color: [u8; 4],
    pub normal: Option<DVec3>,
}

/// A line segment drawn `width_px` wide with round caps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub a: DVec3,
    pub b: DVec3,
    pub color: [u8; 4],
    pub width_px: f32,
}

/// A filled disc of `radius_px` around `p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub p: DVec3,
    pub color: [u8; 4],
    pub radius_px: f32,
}

/// Everything to draw, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub triangles: Vec<Triangle>,
    pub lines: Vec<Line>,
    pub points: Vec<Point>,
    /// RGBA of the image background.
    pub background: [u8; 4],
    /// Draw faces seen from their back side dark (default), so flipped normals show; otherwise
    /// shade both sides alike.
    pub dim_back_faces: bool,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            triangles: Vec::new(),
            lines: Vec::new(),
            points: Vec::new(),
            background: [250, 250, 248, 255],
            dim_back_faces: true,
        }
    }
}

impl Scene {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds polygon faces (quads or any polygon, fan-triangulated from its first corner), face
    /// `i` coloured `color(i)`, shaded with the polygon's (Newell) normal. Faces with an index
    /// out of range or fewer than three corners are skipped.
    pub fn add_faces<F: AsRef<[u32]>>(
        &mut self,
        positions: &[DVec3],
        faces: &[F],
        mut color: impl FnMut(usize) -> [u8; 4],
    ) {
        for (i, face) in faces.iter().enumerate() {
            let face = face.as_ref();
            if face.len() < 3 || face.iter().any(|&v| v as usize >= positions.len()) {
                continue;
            }
            let c = color(i);
            let p = |k: usize| positions[face[k] as usize];
            let normal = newell_normal(face.iter().map(|&v| positions[v as usize]));
            for k in 1..face.len() - 1 {
                self.triangles.push(Triangle { p: [p(0), p(k), p(k + 1)], color: c, normal });
            }
        }
    }

    /// [`Scene::add_faces`] for a `RawMesh`.
    pub fn add_raw_mesh(&mut self, raw: &RawMesh, color: impl FnMut(usize) -> [u8; 4]) {
        self.add_faces(&raw.positions, &raw.faces, color);
    }

    /// Adds the faces of `mesh`, each coloured by the strip of `family` it lies in
    /// (`palette::patch_color` of the strip index), and the edges of `family`'s colour (the
    /// strips' sides, along which paths of that side run) in dark grey.
    pub fn add_strips(&mut self, mesh: &SdqMesh, family: Family, edge_width_px: f32) {
        self.add_faces(&mesh.positions, &mesh.faces, |f| palette::patch_color(mesh.strip_of(family, f as u32).0));
        if edge_width_px > 0.0 {
            for (e, [a, b]) in mesh.edges.iter().enumerate() {
                if mesh.edge_family[e] == family {
                    self.add_line(
                        mesh.positions[*a as usize],
                        mesh.positions[*b as usize],
                        palette::EDGE,
                        edge_width_px,
                    );
                }
            }
        }
    }

    /// Marks every singular vertex of `mesh` with a disc coloured by its valence
    /// (`palette::singularity_color`).
    pub fn add_singularities(&mut self, mesh: &SdqMesh, radius_px: f32) {
        for s in &mesh.singularities {
            self.add_point(
                mesh.positions[s.vertex as usize],
                palette::singularity_color(s.valence as usize),
                radius_px,
            );
        }
    }

    /// Adds every edge of the faces once (an edge shared by two faces is one line).
    pub fn add_edges<F: AsRef<[u32]>>(&mut self, positions: &[DVec3], faces: &[F], color: [u8; 4], width_px: f32) {
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for face in faces {
            let face = face.as_ref();
            let n = face.len();
            for k in 0..n {
                let (a, b) = (face[k], face[(k + 1) % n]);
                if a != b && (a as usize) < positions.len() && (b as usize) < positions.len() {
                    edges.push((a.min(b), a.max(b)));
                }
            }
        }
        edges.sort_unstable();
        edges.dedup();
        self.lines.extend(edges.into_iter().map(|(a, b)| Line {
            a: positions[a as usize],
            b: positions[b as usize],
            color,
            width_px,
        }));
    }

    /// Adds a polyline through `points`, closing it back to the first point when `closed`.
    pub fn add_polyline(&mut self, points: &[DVec3], closed: bool, color: [u8; 4], width_px: f32) {
        for w in points.windows(2) {
            self.add_line(w[0], w[1], color, width_px);
        }
        if closed && points.len() > 2 {
            self.add_line(points[points.len() - 1], points[0], color, width_px);
        }
    }

    pub fn add_line(&mut self, a: DVec3, b: DVec3, color: [u8; 4], width_px: f32) {
        self.lines.push(Line { a, b, color, width_px });
    }

    pub fn add_point(&mut self, p: DVec3, color: [u8; 4], radius_px: f32) {
        self.points.push(Point { p, color, radius_px });
    }

    /// The bounding box `(min, max)` of everything in the scene, or `None` when it is empty.
    pub fn bbox(&self) -> Option<(DVec3, DVec3)> {
        let all = self
            .triangles
            .iter()
            .flat_map(|t| t.p)
            .chain(self.lines.iter().flat_map(|l| [l.a, l.b]))
            .chain(self.points.iter().map(|p| p.p))
            .filter(|p| p.is_finite());
        all.fold(None, |acc, p| match acc {
            None => Some((p, p)),
            Some((lo, hi)) => Some((lo.min(p), hi.max(p))),
        })
    }
}

/// Newell's normal of a polygon (unit length), `None` when it is degenerate.
fn newell_normal(points: impl Iterator<Item = DVec3> + Clone) -> Option<DVec3> {
    let next = points.clone().cycle().skip(1);
    let n = points.zip(next).fold(DVec3::ZERO, |n, (a, b)| {
        n + DVec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y))
    });
    n.try_normalize()
}
