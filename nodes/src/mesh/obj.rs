//! Reading Wavefront OBJ bytes into a [`RawMesh`], through the `tobj` crate, without
//! triangulation.
//!
//! `tobj` parses the geometry (positions, `v/vt/vn` references, relative indices, `w`
//! coordinates, groups, objects and materials). It also renumbers vertices per object in
//! first-use order and drops vertices that no face uses, while shellflow's contract is that
//! vertices are numbered as in the file. So a light pre-pass over the text (integers only, no
//! floats) records every face's vertex numbers as written; it also checks every reference, so
//! that an index that would make `tobj` fail (or overflow) is reported with its line first.
//! `tobj`'s corners, which come in the same order, then give each file vertex its position.
//! Every object and group is merged into one mesh in file order; `l` (polyline) records are
//! ignored; `f` records become faces, in file order.
//!
//! `tobj` must be built with its `use_f64` feature (set in this crate's `Cargo.toml`), so that
//! coordinates are read in double precision.
//!
//! This module does not validate topology or weld: that is `SdqMesh::build` and
//! `RawMesh::weld`.

use std::borrow::Cow;

use glam::DVec3;

use super::error::{Location, MeshError, MeshErrorKind, RangeHint};
use super::RawMesh;

/// Reads an OBJ file's bytes. Faces keep file order and vertex indices are 0-based file
/// indices (OBJ's 1-based and negative, relative, indices resolved). Texture coordinates,
/// normals and materials are ignored. Bytes that are not UTF-8 are replaced (they can only
/// matter in comments and names).
pub fn read_obj(bytes: &[u8]) -> Result<RawMesh, MeshError> {
    let text: Cow<str> = match std::str::from_utf8(bytes) {
        Ok(t) => Cow::Borrowed(t),
        Err(_) => String::from_utf8_lossy(bytes),
    };
    if text.trim().is_empty() {
        return Err(MeshError::new(Location::Mesh, MeshErrorKind::Empty));
    }
    let options =
        tobj::LoadOptions { triangulate: false, single_index: false, ignore_points: false, ignore_lines: false };
    let run_tobj = || tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| Ok((Vec::new(), Default::default())));
    // The index pass and tobj are independent, so they run side by side, except when the file
    // may have texture coordinates or normals: a bad `vt`/`vn` reference can make tobj overflow
    // (a panic in debug builds), so then the index pass, which checks every reference, goes
    // first and tobj only sees files it accepted.
    let may_have_vt_vn = text.contains("vt") || text.contains("vn");
    let (scan, parsed) = if may_have_vt_vn {
        let scan = scan(&text)?;
        (scan, run_tobj())
    } else {
        let (scan, parsed) = rayon::join(|| scan(&text), run_tobj);
        (scan?, parsed)
    };
    if scan.face_count == 0 {
        return Err(MeshError::new(Location::Mesh, MeshErrorKind::NoFaces { vertices: scan.vertices }));
    }
    let (models, _materials) = parsed.map_err(|e| diagnose(&text, e))?;

    // Give each file vertex its position from tobj's corners, which are in record order.
    let n = scan.vertices;
    let mut positions = vec![DVec3::ZERO; n];
    let mut have = vec![false; n];
    let mut record = 0usize;
    let disagree = || {
        MeshError::new(
            Location::Mesh,
            MeshErrorKind::Syntax {
                line: 1,
                message: "the OBJ reader (tobj) and shellflow's index pass disagree about this \
                          file's face records; please report this file"
                    .to_string(),
            },
        )
    };
    for model in &models {
        let m = &model.mesh;
        let triangles = [3u32];
        let arities: Box<dyn Iterator<Item = u32>> = if m.face_arities.is_empty() {
            Box::new(triangles.iter().copied().cycle().take(m.indices.len() / 3))
        } else {
            Box::new(m.face_arities.iter().copied())
        };
        let mut p = 0usize;
        for a in arities {
            let a = a as usize;
            let (s, e) = match (scan.starts.get(record), scan.starts.get(record + 1)) {
                (Some(&s), Some(&e)) => (s as usize, e as usize),
                _ => return Err(disagree()),
            };
            if e - s != a || p + a > m.indices.len() {
                return Err(disagree());
            }
            for j in 0..a {
                let local = m.indices[p + j] as usize;
                let global = scan.corners[s + j] as usize;
                if global < n && !have[global] {
                    let c = m.positions.get(3 * local..3 * local + 3).ok_or_else(disagree)?;
                    positions[global] = DVec3::new(c[0], c[1], c[2]);
                    have[global] = true;
                }
            }
            p += a;
            record += 1;
        }
    }
    if record + 1 != scan.starts.len() {
        return Err(disagree());
    }

    // Vertices that no record uses are not in tobj's output; read them here.
    if have.iter().any(|h| !h) {
        for (i, line, rest) in vertex_records(&text) {
            if i < n && !have[i] {
                positions[i] = parse_position(rest)
                    .ok_or_else(|| syntax(line, format!("cannot read the vertex record `v {}`", rest.trim())))?;
            }
        }
    }

    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        let line = vertex_records(&text).find(|r| r.0 == i).map(|r| r.1);
        let p = positions[i];
        return Err(MeshError::new(
            Location::Vertex(i as u32),
            MeshErrorKind::NonFinite { vertex: i as u32, line, x: p.x, y: p.y, z: p.z },
        ));
    }

    let mut faces = Vec::with_capacity(scan.face_count);
    for r in 0..scan.starts.len() - 1 {
        if scan.is_face[r] {
            let (s, e) = (scan.starts[r] as usize, scan.starts[r + 1] as usize);
            faces.push(scan.corners[s..e].to_vec());
        }
    }
    Ok(RawMesh { positions, faces })
}

fn syntax(line: usize, message: String) -> MeshError {
    MeshError::new(Location::Line(line), MeshErrorKind::Syntax { line, message })
}

/// The index pass: every `f` and `l` record (as tobj sees them) with its vertices as 0-based
/// file indices.
struct Scan {
    vertices: usize,
    /// `starts[r]..starts[r+1]` are record r's corners.
    starts: Vec<u32>,
    corners: Vec<u32>,
    /// Whether record r is a face (`f`) rather than a polyline (`l`).
    is_face: Vec<bool>,
    face_count: usize,
}

/// A reference error that only matters if the file turns out to have texture coordinates
/// (or normals): tobj ignores `vt`/`vn` indices when there are none.
struct Pending {
    line: usize,
    message: String,
}

fn scan(text: &str) -> Result<Scan, MeshError> {
    let mut s = Scan {
        vertices: 0,
        starts: vec![0],
        corners: Vec::with_capacity(text.len() / 8),
        is_face: Vec::new(),
        face_count: 0,
    };
    let (mut nvt, mut nvn) = (0usize, 0usize);
    // largest positive vt / vn index (0-based) and its line, checked at the end
    let mut max_vt: Option<(usize, usize)> = None;
    let mut max_vn: Option<(usize, usize)> = None;
    let mut pending_vt: Option<Pending> = None;
    let mut pending_vn: Option<Pending> = None;
    // first positive position index past what precedes it: (record, face index, line)
    let mut record_lines: Vec<u32> = Vec::new();
    let mut record_face: Vec<u32> = Vec::new();

    let mut buf: Vec<u32> = Vec::with_capacity(16);
    for (ln, line) in text.split('\n').enumerate() {
        let line_no = ln + 1;
        // Fast path for plain ASCII records; anything unusual goes the general way below.
        match classify(line.as_bytes()) {
            Fast::Vertex => {
                s.vertices += 1;
                continue;
            }
            Fast::Tex => {
                nvt += 1;
                continue;
            }
            Fast::Normal => {
                nvn += 1;
                continue;
            }
            Fast::Skip => continue,
            Fast::Face(rest) => {
                buf.clear();
                if fast_face(rest, s.vertices, &mut buf, [&mut max_vt, &mut max_vn], line_no)
                    && buf.len() >= 3
                    && s.corners.len() + buf.len() <= u32::MAX as usize
                {
                    s.corners.extend_from_slice(&buf);
                    s.starts.push(s.corners.len() as u32);
                    s.is_face.push(true);
                    record_lines.push(line_no as u32);
                    record_face.push(s.face_count as u32);
                    s.face_count += 1;
                    continue;
                }
            }
            Fast::Slow => {}
        }
        let mut words = line.split_whitespace();
        let kind = match words.next() {
            Some("v") => {
                s.vertices += 1;
                continue;
            }
            Some("vt") => {
                nvt += 1;
                continue;
            }
            Some("vn") => {
                nvn += 1;
                continue;
            }
            Some("f") => true,
            Some("l") => false,
            _ => continue,
        };
        let face = s.face_count as u32;
        let mut count = 0usize;
        for word in words {
            let mut parts = word.split('/');
            let vpart = parts.next().unwrap_or("");
            let what = if kind { "face" } else { "polyline" };
            if vpart.is_empty() {
                return Err(syntax(line_no, format!("the {what} reference `{word}` has no vertex index")));
            }
            let x: i64 = vpart.parse().map_err(|_| {
                syntax(line_no, format!("cannot read `{word}` as a vertex reference (v, v/vt, v//vn or v/vt/vn)"))
            })?;
            let index = if x > 0 { x - 1 } else { s.vertices as i64 + x };
            if x == 0 || index < 0 {
                let kind_err = MeshErrorKind::IndexOutOfRange {
                    face,
                    index,
                    vertices: s.vertices,
                    line: Some(line_no),
                    hint: RangeHint::Obj { written: x },
                };
                if kind {
                    return Err(MeshError::new(Location::Face(face), kind_err));
                }
                return Err(syntax(line_no, format!("the polyline refers to vertex {x}, which does not exist")));
            }
            if index >= u32::MAX as i64 {
                return Err(MeshError::new(
                    Location::Line(line_no),
                    MeshErrorKind::TooLarge { what: format!("vertex index {x} at line {line_no}") },
                ));
            }
            s.corners.push(index as u32);
            for (count_so_far, max, pending, name) in [
                (nvt, &mut max_vt, &mut pending_vt, "texture coordinate"),
                (nvn, &mut max_vn, &mut pending_vn, "normal"),
            ] {
                let Some(part) = parts.next() else { break };
                if part.is_empty() {
                    continue;
                }
                let y: i64 = part
                    .parse()
                    .map_err(|_| syntax(line_no, format!("cannot read `{word}`: `{part}` is not a {name} index")))?;
                if y > 0 {
                    let i = (y - 1) as usize;
                    if max.is_none_or(|(m, _)| i > m) {
                        *max = Some((i, line_no));
                    }
                } else if (y == 0 || (count_so_far as i64) + y < 0) && pending.is_none() {
                    *pending = Some(Pending {
                        line: line_no,
                        message: format!("`{word}` refers to {name} {y}, which does not exist"),
                    });
                }
            }
            if parts.next().is_some() {
                return Err(syntax(
                    line_no,
                    format!("cannot read `{word}` as a vertex reference (it has more than three parts)"),
                ));
            }
            count += 1;
        }
        if kind && count < 3 {
            return Err(MeshError::new(
                Location::Face(face),
                MeshErrorKind::TooFewSides { face, sides: count, line: Some(line_no) },
            ));
        }
        if s.corners.len() > u32::MAX as usize {
            return Err(MeshError::new(
                Location::Mesh,
                MeshErrorKind::TooLarge { what: "more than 2^32 face corners".to_string() },
            ));
        }
        s.starts.push(s.corners.len() as u32);
        s.is_face.push(kind);
        record_lines.push(line_no as u32);
        record_face.push(face);
        if kind {
            s.face_count += 1;
        }
    }

    // positive indices are checked against the whole file
    let n = s.vertices;
    if let Some(c) = s.corners.iter().position(|&i| i as usize >= n) {
        let r = s.starts.partition_point(|&st| st as usize <= c) - 1;
        let line = record_lines[r] as usize;
        let written = s.corners[c] as i64 + 1;
        if !s.is_face[r] {
            return Err(syntax(
                line,
                format!("the polyline refers to vertex {written}, but the file has {n} vertices"),
            ));
        }
        let face = record_face[r];
        return Err(MeshError::new(
            Location::Face(face),
            MeshErrorKind::IndexOutOfRange {
                face,
                index: written - 1,
                vertices: n,
                line: Some(line),
                hint: RangeHint::Obj { written },
            },
        ));
    }
    for (count, max, pending, name) in
        [(nvt, max_vt, pending_vt, "texture coordinates"), (nvn, max_vn, pending_vn, "normals")]
    {
        if count == 0 {
            continue;
        }
        if let Some(p) = pending {
            return Err(syntax(p.line, p.message));
        }
        if let Some((m, line)) = max {
            if m >= count {
                return Err(syntax(
                    line,
                    format!("a face refers to {name} number {}, but the file has {count} {name}", m + 1),
                ));
            }
        }
    }
    Ok(s)
}

/// How the fast path sees a line.
enum Fast<'a> {
    Vertex,
    Tex,
    Normal,
    /// A face record; the bytes after `f`.
    Face(&'a [u8]),
    /// Not a record the index pass needs.
    Skip,
    /// Needs the general (Unicode-aware) path.
    Slow,
}

/// Whitespace as `str::split_whitespace` sees it, for ASCII bytes.
#[inline]
fn is_ws(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)
}

#[inline]
fn classify(b: &[u8]) -> Fast<'_> {
    let mut i = 0;
    while i < b.len() && is_ws(b[i]) {
        i += 1;
    }
    // Some(true): the word ends at j; Some(false): it goes on; None: cannot tell in ASCII
    let ends = |j: usize| match b.get(j) {
        None => Some(true),
        Some(&c) if is_ws(c) => Some(true),
        Some(&c) if c >= 0x80 => None,
        _ => Some(false),
    };
    let Some(&c) = b.get(i) else {
        return Fast::Skip;
    };
    let word = |j: usize, f: Fast<'static>| match ends(j) {
        Some(true) => f,
        Some(false) => Fast::Skip,
        None => Fast::Slow,
    };
    match c {
        b'v' => match b.get(i + 1) {
            Some(b't') => word(i + 2, Fast::Tex),
            Some(b'n') => word(i + 2, Fast::Normal),
            _ => word(i + 1, Fast::Vertex),
        },
        b'f' => match ends(i + 1) {
            Some(true) => Fast::Face(&b[i + 1..]),
            Some(false) => Fast::Skip,
            None => Fast::Slow,
        },
        b'l' => word(i + 1, Fast::Slow),
        c if c >= 0x80 => Fast::Slow,
        _ => Fast::Skip,
    }
}

/// Parses `[+-]digits` (at most 18 digits).
#[inline]
fn small_int(b: &[u8]) -> Option<i64> {
    let (neg, digits) = match b.first() {
        Some(b'-') => (true, &b[1..]),
        Some(b'+') => (false, &b[1..]),
        _ => (false, b),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut x = 0i64;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        x = x * 10 + (d - b'0') as i64;
    }
    Some(if neg { -x } else { x })
}

/// The face record's position indices (0-based) into `out`, or `false` when the record needs
/// the general path (anything unusual, including every kind of error).
#[inline]
fn fast_face(
    rest: &[u8],
    vertices_so_far: usize,
    out: &mut Vec<u32>,
    max: [&mut Option<(usize, usize)>; 2],
    line_no: usize,
) -> bool {
    let [max_vt, max_vn] = max;
    for word in rest.split(|&c| is_ws(c)).filter(|w| !w.is_empty()) {
        if word.iter().any(|&c| c >= 0x80) {
            return false;
        }
        let mut parts = word.split(|&c| c == b'/');
        let Some(x) = parts.next().and_then(small_int) else {
            return false;
        };
        let index = if x > 0 { x - 1 } else { vertices_so_far as i64 + x };
        if x == 0 || index < 0 || index >= u32::MAX as i64 {
            return false;
        }
        out.push(index as u32);
        for max in [&mut *max_vt, &mut *max_vn] {
            let Some(part) = parts.next() else { break };
            if part.is_empty() {
                continue;
            }
            match small_int(part) {
                Some(y) if y > 0 => {
                    let i = (y - 1) as usize;
                    if max.is_none_or(|(m, _)| i > m) {
                        *max = Some((i, line_no));
                    }
                }
                _ => return false,
            }
        }
        if parts.next().is_some() {
            return false;
        }
    }
    true
}

/// The line (1-based) of the `v` record of file vertex `i`, for messages.
pub(crate) fn vertex_line(bytes: &[u8], i: usize) -> Option<usize> {
    vertex_records(&String::from_utf8_lossy(bytes)).nth(i).map(|(_, line, _)| line)
}

/// The line (1-based) of the `f` record of face `i` (faces in file order), for messages.
pub(crate) fn face_line(bytes: &[u8], i: usize) -> Option<usize> {
    let text = String::from_utf8_lossy(bytes);
    let mut faces = text.split('\n').enumerate().filter(|(_, line)| line.split_whitespace().next() == Some("f"));
    faces.nth(i).map(|(ln, _)| ln + 1)
}

/// `(vertex index, line, rest of the line after "v")` for every `v` record.
fn vertex_records(text: &str) -> impl Iterator<Item = (usize, usize, &str)> {
    text.split('\n')
        .enumerate()
        .filter_map(|(ln, line)| {
            let t = line.trim_start();
            (t.split_whitespace().next() == Some("v")).then(|| (ln + 1, &t[1..]))
        })
        .enumerate()
        .map(|(i, (ln, rest))| (i, ln, rest))
}

/// `x y z [w]` (w divides, as tobj does) or `x y z r g b`.
fn parse_position(rest: &str) -> Option<DVec3> {
    let vals: Vec<&str> = rest.split_whitespace().collect();
    let num = |s: &str| s.parse::<f64>().ok();
    if vals.len() < 3 {
        return None;
    }
    let p = DVec3::new(num(vals[0])?, num(vals[1])?, num(vals[2])?);
    match vals.len() {
        3 | 6 => Some(p),
        4 => {
            let w = num(vals[3])?;
            (w != 0.0).then(|| p / w)
        }
        _ => None,
    }
}

/// Turns a tobj error into a message with a line where one can be found.
fn diagnose(text: &str, e: tobj::LoadError) -> MeshError {
    use tobj::LoadError as E;
    let first_bad = |word: &str, ok: &dyn Fn(&[&str]) -> bool| {
        text.split('\n').enumerate().find_map(|(ln, line)| {
            let mut w = line.split_whitespace();
            if w.next() == Some(word) {
                let rest: Vec<&str> = w.collect();
                (!ok(&rest)).then(|| (ln + 1, line.trim().to_string()))
            } else {
                None
            }
        })
    };
    let floats = |vals: &[&str], n: usize| vals.len() >= n && vals[..n].iter().all(|v| v.parse::<f64>().is_ok());
    let found = match e {
        E::PositionParseError | E::ScalingByZeroError | E::ColorParseError => {
            first_bad("v", &|vals| parse_position(&vals.join(" ")).is_some()).map(|(l, s)| {
                (
                    l,
                    format!("cannot read the vertex record `{s}` (expected `v x y z`, `v x y z w` with w ≠ 0, or `v x y z r g b`)"),
                )
            })
        }
        E::TexcoordParseError => first_bad("vt", &|vals| floats(vals, 2))
            .map(|(l, s)| (l, format!("cannot read the texture coordinate record `{s}`"))),
        E::NormalParseError => first_bad("vn", &|vals| floats(vals, 3))
            .map(|(l, s)| (l, format!("cannot read the normal record `{s}`"))),
        E::MaterialParseError => first_bad("usemtl", &|vals| !vals.is_empty())
            .map(|(l, s)| (l, format!("cannot read the material record `{s}`"))),
        _ => None,
    };
    match found {
        Some((line, message)) => syntax(line, message),
        None => MeshError::new(
            Location::Mesh,
            MeshErrorKind::Syntax { line: 1, message: format!("the OBJ file cannot be read: {e}") },
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_relative_and_slashed_references_across_groups() {
        let obj = "# two groups\nv 0 0 0\nv 1 0 0\nvt 0 0\nvn 0 0 1\nv 1 1 0\nv 0 1 0\n\
                   g a\nusemtl x\nf 1/1/1 2/1/1 3//1 4\ng b\nv 2 0 0\nv 2 1 0\nf -5 -2 -1 -4\n";
        let m = read_obj(obj.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.positions[4], DVec3::new(2.0, 0.0, 0.0));
        assert_eq!(m.faces, vec![vec![0, 1, 2, 3], vec![1, 4, 5, 2]]);
    }

    #[test]
    fn keeps_file_numbering_when_first_use_differs() {
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 9 9 9\nf 3 4 1 2\n";
        let m = read_obj(obj.as_bytes()).unwrap();
        assert_eq!(m.positions[2], DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(m.positions[4], DVec3::new(9.0, 9.0, 9.0));
        assert_eq!(m.faces, vec![vec![2, 3, 0, 1]]);
    }
}
