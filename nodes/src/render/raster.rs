//! From a scene and a camera to PNG bytes: projection, back-to-front sorting, Lambert shading and
//! rasterization with `tiny-skia`. It does not keep a depth buffer.

use super::camera::{Camera, Frame, Projection, View};
use super::scene::Scene;
use glam::{DVec2, DVec3};
use std::path::Path;
use tiny_skia::{Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// Largest width or height [`render`] accepts, in pixels.
pub const MAX_SIZE: u32 = 16384;

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("image size {width}×{height} px: each side must be in 1..={MAX_SIZE}")]
    InvalidSize { width: u32, height: u32 },
    #[error("camera: {0}")]
    BadCamera(String),
    #[error("{kind} {index} has a coordinate that is not finite")]
    NonFinite { kind: &'static str, index: usize },
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    #[error("writing {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// Renders `scene` seen by `camera` into a `width × height` PNG and returns its bytes.
///
/// Triangles, lines and points are sorted together by depth, far to near (triangles by their
/// centroid; lines, cut into pieces about a triangle long, and points by their nearest point
/// less a bias: the depth range of a typical triangle in this view), so edges on a surface are
/// drawn over it while surfaces well in front still hide them. Front faces get `0.3 + 0.7·max(0, n·l)` of their colour, `l` a
/// light above-left of the camera; back faces `0.12 + 0.23·max(0, −n·l)` when
/// `scene.dim_back_faces`, else the front formula with `−n`.
pub fn render(scene: &Scene, camera: &Camera, width: u32, height: u32) -> Result<Vec<u8>, RenderError> {
    let pixmap = rasterize(scene, camera, width, height)?;
    pixmap.encode_png().map_err(|e| RenderError::Encode(e.to_string()))
}

/// A contact sheet: `scene` from each of `views` (each camera fitted with [`Camera::view`] to
/// the scene's bounding box), as tiles of `tile_width × tile_height` in rows of `columns`,
/// returned as one PNG. For a quick look at a stage's output (`shellflow snapshot`).
pub fn render_sheet(
    scene: &Scene,
    views: &[View],
    columns: u32,
    tile_width: u32,
    tile_height: u32,
) -> Result<Vec<u8>, RenderError> {
    let columns = columns.clamp(1, views.len().max(1) as u32);
    let rows = (views.len() as u32).div_ceil(columns).max(1);
    let (width, height) = (columns.saturating_mul(tile_width), rows.saturating_mul(tile_height));
    if !(1..=MAX_SIZE).contains(&width) || !(1..=MAX_SIZE).contains(&height) {
        return Err(RenderError::InvalidSize { width, height });
    }
    let bbox = scene.bbox().unwrap_or((DVec3::ZERO, DVec3::ONE));
    let mut sheet = Pixmap::new(width, height).ok_or(RenderError::InvalidSize { width, height })?;
    let [r, g, b, a] = scene.background;
    sheet.fill(Color::from_rgba8(r, g, b, a));
    for (k, view) in views.iter().enumerate() {
        let tile = rasterize(scene, &Camera::view(bbox, *view), tile_width, tile_height)?;
        let (col, row) = (k as u32 % columns, k as u32 / columns);
        sheet.draw_pixmap(
            (col * tile_width) as i32,
            (row * tile_height) as i32,
            tile.as_ref(),
            &tiny_skia::PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }
    sheet.encode_png().map_err(|e| RenderError::Encode(e.to_string()))
}

/// [`render`], then writes the PNG to `path` atomically (a temporary file beside it, then a
/// rename). The parent folder must exist.
pub fn save_png(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    path: impl AsRef<Path>,
) -> Result<(), RenderError> {
    let path = path.as_ref();
    let bytes = render(scene, camera, width, height)?;
    let io = |source| RenderError::Io { path: path.display().to_string(), source };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{}.{}.tmp", name.as_deref().unwrap_or("render.png"), std::process::id()));
    std::fs::write(&tmp, &bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Projects camera-space points to pixels.
struct Projector {
    frame: Frame,
    width: f64,
    height: f64,
    kind: ProjKind,
}

enum ProjKind {
    Ortho { scale: f64 },
    Persp { focal: f64, near: f64 },
}

impl Projector {
    fn new(camera: &Camera, width: u32, height: u32, scene_size: f64) -> Result<Self, RenderError> {
        let frame = camera.frame().map_err(RenderError::BadCamera)?;
        let (w, h) = (width as f64, height as f64);
        let kind = match camera.projection {
            Projection::Orthographic { half_width, half_height } => {
                if !(half_width.is_finite() && half_height.is_finite() && half_width > 0.0 && half_height > 0.0) {
                    return Err(RenderError::BadCamera(format!(
                        "orthographic half sizes must be finite and > 0, got \
                         {half_width} × {half_height}"
                    )));
                }
                ProjKind::Ortho { scale: (w / (2.0 * half_width)).min(h / (2.0 * half_height)) }
            }
            Projection::Perspective { fov_deg } => {
                if !(fov_deg.is_finite() && fov_deg > 0.0 && fov_deg < 180.0) {
                    return Err(RenderError::BadCamera(format!(
                        "perspective field of view must be in (0, 180) degrees, got {fov_deg}"
                    )));
                }
                let half = (fov_deg / 2.0).to_radians();
                ProjKind::Persp { focal: 0.5 * w.min(h) / half.tan(), near: (scene_size * 1e-4).max(1e-9) }
            }
        };
        Ok(Self { frame, width: w, height: h, kind })
    }

    /// Pixel position of a camera-space point, `None` behind the near plane.
    fn pixel(&self, c: DVec3) -> Option<DVec2> {
        let (x, y) = match self.kind {
            ProjKind::Ortho { scale } => (c.x * scale, c.y * scale),
            ProjKind::Persp { focal, near } => {
                if c.z < near {
                    return None;
                }
                (focal * c.x / c.z, focal * c.y / c.z)
            }
        };
        let p = DVec2::new(0.5 * self.width + x, 0.5 * self.height - y);
        // Keep far-off coordinates within what f32 rasterization handles gracefully.
        let limit = 64.0 * (self.width + self.height);
        (p.is_finite() && p.x.abs() < limit && p.y.abs() < limit).then_some(p)
    }

    /// Unit vector from `p` (world) towards the viewer.
    fn to_viewer(&self, p: DVec3) -> DVec3 {
        match self.kind {
            ProjKind::Ortho { .. } => -self.frame.forward,
            ProjKind::Persp { .. } => (self.frame.eye - p).normalize_or(-self.frame.forward),
        }
    }
}

/// A projected, shaded triangle: centroid depth, pixel corners, colour.
type Shaded = (f64, [DVec2; 3], [u8; 4]);

enum Item {
    Polygon { pts: Vec<DVec2>, color: [u8; 4] },
    Line { a: DVec2, b: DVec2, color: [u8; 4], width: f32 },
    Point { p: DVec2, color: [u8; 4], radius: f32 },
}

fn rasterize(scene: &Scene, camera: &Camera, width: u32, height: u32) -> Result<Pixmap, RenderError> {
    if !(1..=MAX_SIZE).contains(&width) || !(1..=MAX_SIZE).contains(&height) {
        return Err(RenderError::InvalidSize { width, height });
    }
    for (index, t) in scene.triangles.iter().enumerate() {
        if !t.p.iter().all(|p| p.is_finite()) || t.normal.is_some_and(|n| !n.is_finite()) {
            return Err(RenderError::NonFinite { kind: "triangle", index });
        }
    }
    for (index, l) in scene.lines.iter().enumerate() {
        if !(l.a.is_finite() && l.b.is_finite() && l.width_px.is_finite()) {
            return Err(RenderError::NonFinite { kind: "line", index });
        }
    }
    for (index, p) in scene.points.iter().enumerate() {
        if !(p.p.is_finite() && p.radius_px.is_finite()) {
            return Err(RenderError::NonFinite { kind: "point", index });
        }
    }
    let scene_size = scene.bbox().map(|(lo, hi)| (hi - lo).length()).unwrap_or(1.0);
    let proj = Projector::new(camera, width, height, scene_size)?;
    let frame = proj.frame;
    let light = (-frame.forward + 0.55 * frame.up - 0.35 * frame.right).normalize();

    // Depth bias for lines and points: how much depth typically varies across one triangle in
    // this view (the upper quartile), at least a hair of the scene size to break ties. An edge
    // of a triangle is never deeper than the triangle's centroid by more than its depth range.
    let mut ranges: Vec<f64> = scene
        .triangles
        .iter()
        .map(|t| {
            let d = t.p.map(|p| (p - frame.eye).dot(frame.forward));
            d[0].max(d[1]).max(d[2]) - d[0].min(d[1]).min(d[2])
        })
        .collect();
    let hair = 1e-6 * scene_size;
    let bias = if ranges.is_empty() {
        hair
    } else {
        let q = ranges.len() * 3 / 4;
        ranges.select_nth_unstable_by(q, f64::total_cmp).1.max(hair)
    };
    // Lines are cut into pieces about as long as a typical triangle is wide, so each piece is
    // sorted by its own depth.
    let mut sizes: Vec<f64> =
        scene.triangles.iter().map(|t| (t.p[0] - t.p[1]).length().max((t.p[1] - t.p[2]).length())).collect();
    let piece = if sizes.is_empty() {
        f64::INFINITY
    } else {
        let mid = sizes.len() / 2;
        (*sizes.select_nth_unstable_by(mid, f64::total_cmp).1).max(hair)
    };

    let mut items: Vec<(f64, Item)> =
        Vec::with_capacity(scene.triangles.len() + scene.lines.len() + scene.points.len());
    let shaded: Vec<Option<Shaded>> = scene
        .triangles
        .iter()
        .map(|t| {
            let cam = t.p.map(|p| frame.local(p));
            let (Some(a), Some(b), Some(c)) = (proj.pixel(cam[0]), proj.pixel(cam[1]), proj.pixel(cam[2])) else {
                return None;
            };
            let own = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).try_normalize()?;
            // The winding decides the front; a supplied normal only refines the shading.
            let normal = match t.normal {
                Some(n) if n.dot(own) > 0.0 => n,
                Some(n) if n.dot(own) < 0.0 => -n,
                _ => own,
            };
            let centroid = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
            let front = own.dot(proj.to_viewer(centroid)) >= 0.0;
            let intensity = if front {
                0.3 + 0.7 * normal.dot(light).max(0.0)
            } else if scene.dim_back_faces {
                0.12 + 0.23 * (-normal).dot(light).max(0.0)
            } else {
                0.3 + 0.7 * (-normal).dot(light).max(0.0)
            };
            let shade = |c: u8| (c as f64 * intensity).round().clamp(0.0, 255.0) as u8;
            let color = [shade(t.color[0]), shade(t.color[1]), shade(t.color[2]), t.color[3]];
            Some(((cam[0].z + cam[1].z + cam[2].z) / 3.0, [a, b, c], color))
        })
        .collect();
    let mut k = 0;
    while k < shaded.len() {
        let Some((depth, pts, color)) = shaded[k] else {
            k += 1;
            continue;
        };
        // The two triangles of a quad (consecutive, as `Scene::add_faces` adds them) are filled
        // as one polygon when they shade alike: no faint anti-aliased seam along the diagonal.
        if let Some(Some((d2, pts2, c2))) = shaded.get(k + 1) {
            if *c2 == color {
                if let Some(quad) = merge_triangles(pts, *pts2) {
                    items.push((0.5 * (depth + d2), Item::Polygon { pts: quad.to_vec(), color }));
                    k += 2;
                    continue;
                }
            }
        }
        items.push((depth, Item::Polygon { pts: pts.to_vec(), color }));
        k += 1;
    }
    for l in &scene.lines {
        let n = if piece.is_finite() { ((l.a - l.b).length() / piece).ceil().clamp(1.0, 64.0) as usize } else { 1 };
        for k in 0..n {
            let pa = l.a.lerp(l.b, k as f64 / n as f64);
            let pb = l.a.lerp(l.b, (k + 1) as f64 / n as f64);
            let (ca, cb) = (frame.local(pa), frame.local(pb));
            let (Some(a), Some(b)) = (proj.pixel(ca), proj.pixel(cb)) else {
                continue;
            };
            items.push((ca.z.min(cb.z) - bias, Item::Line { a, b, color: l.color, width: l.width_px.max(0.0) }));
        }
    }
    for p in &scene.points {
        let c = frame.local(p.p);
        let Some(px) = proj.pixel(c) else {
            continue;
        };
        items.push((c.z - 1.5 * bias, Item::Point { p: px, color: p.color, radius: p.radius_px.max(0.0) }));
    }
    // Far to near; the sort is stable, so ties keep triangles before lines before points.
    items.sort_by(|a, b| b.0.total_cmp(&a.0));

    let mut pixmap = Pixmap::new(width, height).ok_or(RenderError::InvalidSize { width, height })?;
    let [r, g, b, a] = scene.background;
    pixmap.fill(Color::from_rgba8(r, g, b, a));
    let mut paint = Paint { anti_alias: true, ..Paint::default() };
    let seam = Stroke { width: 0.8, ..Stroke::default() };
    for (_, item) in &items {
        match *item {
            Item::Polygon { ref pts, color } => {
                let mut pb = PathBuilder::new();
                pb.move_to(pts[0].x as f32, pts[0].y as f32);
                for p in &pts[1..] {
                    pb.line_to(p.x as f32, p.y as f32);
                }
                pb.close();
                let Some(path) = pb.finish() else { continue };
                paint.set_color_rgba8(color[0], color[1], color[2], color[3]);
                pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
                // A thin outline in the same colour hides the anti-aliasing seams between
                // neighbouring faces (only for opaque ones: it would double translucency).
                if color[3] == 255 {
                    pixmap.stroke_path(&path, &paint, &seam, Transform::identity(), None);
                }
            }
            Item::Line { a, b, color, width } => {
                if width <= 0.0 {
                    continue;
                }
                let mut pb = PathBuilder::new();
                pb.move_to(a.x as f32, a.y as f32);
                pb.line_to(b.x as f32, b.y as f32);
                let Some(path) = pb.finish() else { continue };
                paint.set_color_rgba8(color[0], color[1], color[2], color[3]);
                let stroke = Stroke { width, line_cap: LineCap::Round, ..Stroke::default() };
                pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
            Item::Point { p, color, radius } => {
                if radius <= 0.0 {
                    continue;
                }
                let Some(path) = PathBuilder::from_circle(p.x as f32, p.y as f32, radius) else {
                    continue;
                };
                paint.set_color_rgba8(color[0], color[1], color[2], color[3]);
                pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
            }
        }
    }
    Ok(pixmap)
}

/// The quadrilateral outline of two triangles that share an edge (and lie on opposite sides of
/// it, with the same winding), or `None`.
fn merge_triangles(a: [DVec2; 3], b: [DVec2; 3]) -> Option<[DVec2; 4]> {
    for k in 0..3 {
        let (p, q) = (a[k], a[(k + 1) % 3]);
        // With the same winding, b runs the shared edge the other way: q → p.
        for m in 0..3 {
            if b[m] == q && b[(m + 1) % 3] == p {
                let other = b[(m + 2) % 3];
                let apex = a[(k + 2) % 3];
                let cross = |o: DVec2, u: DVec2, v: DVec2| (u - o).perp_dot(v - o);
                // The two apexes must lie on opposite sides of the shared edge.
                if cross(p, q, apex) * cross(p, q, other) >= 0.0 {
                    return None;
                }
                return Some([p, other, q, apex]);
            }
        }
    }
    None
}
