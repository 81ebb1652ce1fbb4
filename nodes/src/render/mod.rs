//! Software rendering of meshes, cuts and paths to PNG, for looking at what every stage made
//! (and for `shellflow snapshot`).
//!
//! A [`Scene`] is a bag of world-space primitives: flat-coloured triangles, lines with a width in
//! pixels, and round points. A [`Camera`] (orthographic or perspective, with [`Camera::fit`] and
//! canonical [`View`]s) maps them to the image. [`render`] sorts everything back to front
//! (painter's algorithm; lines and points get a small depth bias so that edges drawn on a surface
//! stay visible), shades triangles with a headlight Lambert term (back faces, seen from behind
//! their winding, are drawn dark so flipped normals stand out), rasterizes with `tiny-skia`
//! (anti-aliased fills and strokes) and returns PNG bytes; [`render_sheet`] puts several views
//! of one scene on one PNG. [`palette`] has colours for patches, families and singularities.
//!
//! It does not do per-pixel depth testing (intersecting triangles may be drawn in the wrong
//! order), textures, text or any interactivity. Of the pipeline's data it knows only meshes
//! (`RawMesh`, and an `SdqMesh`'s strips and singularities); callers turn cuts, paths and
//! pieces into lines, points and coloured faces.

mod camera;
pub mod palette;
mod raster;
mod scene;

pub use camera::{Camera, Projection, View};
pub use raster::{render, render_sheet, save_png, RenderError, MAX_SIZE};
pub use scene::{Line, Point, Scene, Triangle};
