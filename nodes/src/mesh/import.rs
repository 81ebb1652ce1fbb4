//! From a mesh file's bytes to a validated [`SdqMesh`] in one call, as the `Import` node does:
//! read (OBJ or OFF), scale or fit to a size, weld duplicate vertices, build. A defect found
//! after reading is told the file's way: the line of the vertex or face record, vertices counted
//! as the file counts them (from 1 in a 1-based OFF file).
//!
//! This module does not touch the file system or the engine: the caller reads (and hashes) the
//! file and passes its bytes.

use std::path::Path;

use super::error::{FilePlace, Location, MeshError, MeshErrorKind, Numbering};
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
    read_numbered(bytes, format).map(|(raw, _)| raw)
}

/// [`read`], and how the file numbers its vertices.
fn read_numbered(bytes: &[u8], format: MeshFormat) -> Result<(RawMesh, Numbering), MeshError> {
    match format {
        MeshFormat::Obj => obj::read_obj(bytes).map(|raw| (raw, Numbering::ZeroBased)),
        MeshFormat::Off => off::read_off_numbered(bytes),
    }
}

/// The line of the record (vertex or face) a location names, in a file the reader accepted.
fn record_line(bytes: &[u8], format: MeshFormat, location: &Location) -> Option<usize> {
    let line = match (format, location) {
        (MeshFormat::Off, Location::Vertex(v)) => *off::record_lines(bytes)?.vertices.get(*v as usize)?,
        (MeshFormat::Off, Location::Face(f)) => *off::record_lines(bytes)?.faces.get(*f as usize)?,
        (MeshFormat::Obj, Location::Vertex(v)) => obj::vertex_line(bytes, *v as usize)? as u32,
        (MeshFormat::Obj, Location::Face(f)) => obj::face_line(bytes, *f as usize)? as u32,
        _ => return None,
    };
    Some(line as usize)
}

/// Something about an accepted file the caller may want to show the user.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ImportNote {
    /// An OFF file numbers its vertices from 1; it was read as such.
    #[error(
        "the file numbers its vertices from 1 (no face uses index 0 and the largest index is the \
         vertex count, {vertices}), so it was read as 1-based; messages about it count vertices as \
         the file does, outputs (partition.json, OBJ) count from 0"
    )]
    OneBasedOff { vertices: usize },
}

/// A mesh imported, with what the caller may want to tell the user about its file.
#[derive(Clone, Debug)]
pub struct Imported {
    pub mesh: SdqMesh,
    pub notes: Vec<ImportNote>,
}

fn bad_option(option: &'static str, message: String) -> MeshError {
    MeshError::new(Location::Mesh, MeshErrorKind::BadOption { option, message })
}

/// Reads, scales (or fits), welds and builds. Errors name file indices; those found after
/// reading also carry the file's view of the place ([`MeshError::file`]). The notes of
/// [`import_with_notes`] are dropped.
pub fn import(bytes: &[u8], format: MeshFormat, opts: &ImportOptions) -> Result<SdqMesh, MeshError> {
    import_with_notes(bytes, format, opts).map(|imported| imported.mesh)
}

/// [`import`], with the notes about the file (a 1-based OFF file read as such).
pub fn import_with_notes(bytes: &[u8], format: MeshFormat, opts: &ImportOptions) -> Result<Imported, MeshError> {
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
    let (mut raw, numbering) = read_numbered(bytes, format)?;
    let vertices = raw.positions.len();
    let in_file = |e: MeshError| {
        let line = record_line(bytes, format, &e.location);
        e.in_file(FilePlace { numbering, line })
    };
    match opts.fit_mm {
        Some(len) => {
            raw.fit_mm(len);
        }
        None if opts.scale != 1.0 => raw.scale(opts.scale),
        None => {}
    }
    let weld = raw.weld(opts.weld);
    if let Some((face, a, b)) = weld.collapsed {
        return Err(in_file(MeshError::new(
            Location::Face(face),
            MeshErrorKind::WeldCollapse { face, a, b, tolerance: weld.tolerance, relative: opts.weld },
        )));
    }
    let mesh = SdqMesh::build(raw, &BuildOptions { u: opts.u }).map_err(in_file)?;
    let notes = match numbering {
        Numbering::OneBased => vec![ImportNote::OneBasedOff { vertices }],
        Numbering::ZeroBased => Vec::new(),
    };
    Ok(Imported { mesh, notes })
}
