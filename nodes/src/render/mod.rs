//! Software rendering of meshes, cuts and paths to PNG, for looking at what every stage made
//! (and for `shellflow snapshot`).
//!
//! A [`Scene`] is a bag of world-space primitives: flat-coloured triangles, lines with a width in
//! pixels, and round points. A [`Camera`] (orthographic or perspective, with [`Camera::fit`] and
//! canonical [`View`]s) maps them to the image. [`render`] sorts everything back to front
//! (painter's algorithm; lines and points get a small depth bias so that edges drawn on a surface
//! stay visible), shades triangles with a headlight Lambert term (back faces, seen from behind
//! their winding, are drawn dark so flipped normals stand out), rasterizes with `tiny-skia`
//! (anti-aliased fills and strokes) and returns PNG bytes. [`palette`] has colours for patches,
//! families and singularities.
//!
//! It does not do per-pixel depth testing (intersecting triangles may be drawn in the wrong
//! order), textures, text or any interactivity, and it knows nothing about the pipeline's data
//! types beyond positions and faces.

mod camera;
pub mod palette;
mod raster;
mod scene;

pub use camera::{Camera, Projection, View};
pub use raster::{render, save_png, RenderError};
pub use scene::{Line, Point, Scene, Triangle};
