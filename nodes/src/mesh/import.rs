//! From a mesh file's bytes to a validated [`SdqMesh`] in one call, as the `Import` node does:
//! read (OBJ or OFF), scale or fit to a size, weld duplicate vertices, build.
//!
//! This module does not touch the file system or the engine: the caller reads (and hashes) the
//! file and passes its bytes.

use std::path::Path;

use super::error::{Location, MeshError, MeshErrorKind};
use super::model::{BuildOptions, SdqMesh, UChoice};
use super::raw::DEFAULT_WELD;
use super::{obj, off, RawMesh};

/// A mesh file format shellflow reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum MeshFormat {
    Obj,
    Off,
}

impl MeshFormat {
    /// The format for a file extension (`obj`, `off`; any case).
    pub fn from_extension(ext: &str) -> Option<MeshFormat> {
        match ext.to_ascii_lowercase().as_str() {
            "obj" => Some(MeshFormat::Obj),
            "off" => Some(MeshFormat::Off),
            _ => None,
        }
    }

    /// The format for a path, by its extension.
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        path.extension().and_then(|e| e.to_str()).and_then(MeshFormat::from_extension)
    }

    /// A guess from the content: OFF when the first word that is not a comment ends in `OFF`,
    /// OBJ otherwise.
    pub fn sniff(bytes: &[u8]) -> MeshFormat {
        let head = &bytes[..bytes.len().min(4096)];
        let text = String::from_utf8_lossy(head);
        let first = text.lines().map(|l| l.split('#').next().unwrap_or("")).find_map(|l| l.split_whitespace().next());
        match first {
            Some(w) if w.ends_with("OFF") => MeshFormat::Off,
            _ => MeshFormat::Obj,
        }
    }
}

/// The parameters of an import (the `Import` node's, except the path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    /// Multiplies coordinates (file units → millimetres). Default 1.
    pub scale: f64,
    /// When given, scale so that the largest bounding-box extent is this many millimetres
    /// instead of using `scale`.
    pub fit_mm: Option<f64>,
    /// Weld tolerance relative to the bounding-box diagonal; 0 disables. Default 1e-7.
    pub weld: f64,
    /// Which colour class is U.
    pub u: UChoice,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions { scale: 1.0, fit_mm: None, weld: DEFAULT_WELD, u: UChoice::First }
    }
}

/// Reads bytes of the given format into a [`RawMesh`].
pub fn read(bytes: &[u8], format: MeshFormat) -> Result<RawMesh, MeshError> {
    match format {
        MeshFormat::Obj => obj::read_obj(bytes),
        MeshFormat::Off => off::read_off(bytes),
    }
}

fn bad_option(option: &'static str, message: String) -> MeshError {
    MeshError::new(Location::Mesh, MeshErrorKind::BadOption { option, message })
}

/// Reads, scales (or fits), welds and builds. Errors name file indices.
pub fn import(bytes: &[u8], format: MeshFormat, opts: &ImportOptions) -> Result<SdqMesh, MeshError> {
    if !(opts.scale.is_finite() && opts.scale > 0.0) {
        return Err(bad_option("scale", format!("must be a positive number, not {}", opts.scale)));
    }
    if let Some(f) = opts.fit_mm {
        if !(f.is_finite() && f > 0.0) {
            return Err(bad_option("fit_mm", format!("must be a positive length, not {f}")));
        }
    }
    if !(opts.weld.is_finite() && opts.weld >= 0.0) {
        return Err(bad_option("weld", format!("must be 0 (off) or a small positive fraction, not {}", opts.weld)));
    }
    let mut raw = read(bytes, format)?;
    match opts.fit_mm {
        Some(len) => {
            raw.fit_mm(len);
        }
        None if opts.scale != 1.0 => raw.scale(opts.scale),
        None => {}
    }
    let weld = raw.weld(opts.weld);
    if let Some((face, a, b)) = weld.collapsed {
        return Err(MeshError::new(
            Location::Face(face),
            MeshErrorKind::WeldCollapse { face, a, b, tolerance: weld.tolerance, relative: opts.weld },
        ));
    }
    SdqMesh::build(raw, &BuildOptions { u: opts.u })
}
