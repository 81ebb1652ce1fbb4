//! Reading OFF (Object File Format) bytes into a [`RawMesh`]: a small hand-written reader.
//!
//! Accepted: the `OFF` header and its `ST`/`C`/`N` variants (`COFF`, `NOFF`, `CNOFF`, `STOFF`,
//! …), counts on the header line or on the next line, a missing header (the file starts with
//! the counts), `#` comments anywhere, blank lines, extra columns after a vertex's x y z
//! (colours, normals, texture coordinates), colour columns after a face's indices, and vertex
//! or face records split over several lines (a face record ends after its `n` indices; the rest
//! of that line is ignored). Indices are 0-based; a file numbered from 1 is read as such when
//! that is the only reading (no face uses index 0 and the largest index is the vertex count, so
//! as 0-based it would point past the last vertex), and says so ([`Numbering::OneBased`]); any
//! other out-of-range index is an error. Not accepted: binary OFF, `4OFF` (homogeneous
//! coordinates) and `nOFF` (other dimensions), each refused with a message.
//!
//! This module does not validate topology or weld: that is `SdqMesh::build` and
//! `RawMesh::weld`.

use glam::DVec3;

use super::error::{Location, MeshError, MeshErrorKind, Numbering, RangeHint};
use super::RawMesh;

/// The non-empty lines of the file with comments removed, with 1-based line numbers.
struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Split<'a, char>>,
    last: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines { inner: text.split('\n').enumerate(), last: 1 }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a str);
    fn next(&mut self) -> Option<(usize, &'a str)> {
        for (i, line) in self.inner.by_ref() {
            self.last = i + 1;
            let content = match line.find('#') {
                Some(p) => &line[..p],
                None => line,
            };
            if !content.trim().is_empty() {
                return Some((i + 1, content));
            }
        }
        None
    }
}

fn syntax(line: usize, message: String) -> MeshError {
    MeshError::new(Location::Line(line), MeshErrorKind::Syntax { line, message })
}

fn unsupported(what: String) -> MeshError {
    MeshError::new(Location::Line(1), MeshErrorKind::Unsupported { format: "OFF", what })
}

/// Reads an OFF file's bytes. Faces keep file order; indices are 0-based into the vertex list
/// (a 1-based file is renumbered; [`read_off_numbered`] says when).
pub fn read_off(bytes: &[u8]) -> Result<RawMesh, MeshError> {
    read_off_numbered(bytes).map(|(raw, _)| raw)
}

/// [`read_off`], and how the file numbers its vertices.
pub fn read_off_numbered(bytes: &[u8]) -> Result<(RawMesh, Numbering), MeshError> {
    parse(bytes, None)
}

/// The line (1-based) of each vertex record and of each face record (where the record starts),
/// for messages about a file [`read_off`] accepted; `None` for a file it refuses.
pub(crate) fn record_lines(bytes: &[u8]) -> Option<RecordLines> {
    let mut lines = RecordLines::default();
    parse(bytes, Some(&mut lines)).ok()?;
    Some(lines)
}

/// Where each record of an OFF file starts.
#[derive(Default)]
pub(crate) struct RecordLines {
    pub vertices: Vec<u32>,
    pub faces: Vec<u32>,
}

fn parse(bytes: &[u8], mut record_lines: Option<&mut RecordLines>) -> Result<(RawMesh, Numbering), MeshError> {
    let text = String::from_utf8_lossy(bytes);
    if text.trim().is_empty() {
        return Err(MeshError::new(Location::Mesh, MeshErrorKind::Empty));
    }
    let mut lines = Lines::new(&text);
    let Some((first_line, first)) = lines.next() else {
        return Err(MeshError::new(Location::Mesh, MeshErrorKind::Empty));
    };

    // Header and counts.
    let mut words = first.split_whitespace();
    let head = words.next().unwrap_or("");
    let mut count_words: Vec<&str> = Vec::new();
    let mut count_line = first_line;
    if let Some(prefix) = head.strip_suffix("OFF") {
        if prefix.contains('4') {
            return Err(unsupported(format!("`{head}` has homogeneous (4D) coordinates")));
        }
        if prefix.contains('n') {
            return Err(unsupported(format!("`{head}` has vertices of another dimension")));
        }
        if !prefix.chars().all(|c| matches!(c, 'S' | 'T' | 'C' | 'N')) {
            return Err(syntax(
                first_line,
                format!("expected an OFF header (`OFF`, `COFF`, `NOFF`, …), found `{head}`"),
            ));
        }
        let rest: Vec<&str> = words.collect();
        if rest.first().is_some_and(|w| w.eq_ignore_ascii_case("BINARY")) {
            return Err(unsupported("binary OFF".to_string()));
        }
        count_words.extend(rest);
    } else if head.parse::<u64>().is_ok() {
        count_words.push(head);
        count_words.extend(words);
    } else {
        return Err(syntax(
            first_line,
            format!(
                "expected an OFF header (`OFF`, `COFF`, `NOFF`, …) or the vertex and face \
                 counts, found `{head}`"
            ),
        ));
    }
    if count_words.is_empty() {
        match lines.next() {
            Some((l, s)) => {
                count_line = l;
                count_words.extend(s.split_whitespace());
            }
            None => {
                return Err(syntax(
                    lines.last,
                    "the file ends after the header, without vertex and face counts".to_string(),
                ))
            }
        }
    }
    if count_words.len() < 2 {
        return Err(syntax(
            count_line,
            format!("expected the vertex, face (and edge) counts, found `{}`", count_words.join(" ")),
        ));
    }
    let count = |w: &str, what: &str| -> Result<usize, MeshError> {
        w.parse::<usize>().map_err(|_| syntax(count_line, format!("cannot read `{w}` as the number of {what}")))
    };
    let nv = count(count_words[0], "vertices")?;
    let nf = count(count_words[1], "faces")?;
    if nv >= u32::MAX as usize || nf >= u32::MAX as usize {
        return Err(MeshError::new(
            Location::Line(count_line),
            MeshErrorKind::TooLarge { what: format!("the header announces {nv} vertices and {nf} faces") },
        ));
    }
    // never trust the counts for allocation beyond what the file could hold
    let cap = |n: usize| n.min(text.len() / 4 + 1);

    // Vertices: the first three numbers of each record.
    let mut positions = Vec::with_capacity(cap(nv));
    let mut xyz = [0.0f64; 3];
    for vi in 0..nv {
        let mut got = 0;
        let mut line_of_vertex = 0;
        while got < 3 {
            let Some((l, s)) = lines.next() else {
                return Err(MeshError::new(
                    Location::Line(lines.last),
                    MeshErrorKind::Truncated { what: "vertices", expected: nv, found: vi, line: lines.last },
                ));
            };
            if got == 0 {
                line_of_vertex = l;
            }
            for w in s.split_whitespace() {
                if got == 3 {
                    break;
                }
                xyz[got] = w
                    .parse::<f64>()
                    .map_err(|_| syntax(l, format!("vertex {vi}: cannot read `{w}` as a coordinate")))?;
                got += 1;
            }
        }
        if let Some(r) = record_lines.as_deref_mut() {
            r.vertices.push(line_of_vertex as u32);
        }
        let p = DVec3::from_array(xyz);
        if !p.is_finite() {
            return Err(MeshError::new(
                Location::Vertex(vi as u32),
                MeshErrorKind::NonFinite { vertex: vi as u32, line: Some(line_of_vertex), x: p.x, y: p.y, z: p.z },
            ));
        }
        positions.push(p);
    }

    // Faces: `n i0 … i(n-1) [colour…]`, possibly over several lines.
    let mut faces: Vec<Vec<u32>> = Vec::with_capacity(cap(nf));
    let mut out_of_range: Option<(u32, i64, usize)> = None;
    let (mut min_used, mut max_used) = (i64::MAX, i64::MIN);
    for fi in 0..nf {
        let truncated = |line: usize| {
            MeshError::new(
                Location::Line(line),
                MeshErrorKind::Truncated { what: "faces", expected: nf, found: fi, line },
            )
        };
        let Some((l, s)) = lines.next() else {
            return Err(truncated(lines.last));
        };
        if let Some(r) = record_lines.as_deref_mut() {
            r.faces.push(l as u32);
        }
        let mut words = s.split_whitespace();
        let nw = words.next().unwrap_or("");
        let n: usize = nw
            .parse()
            .map_err(|_| syntax(l, format!("face {fi}: cannot read `{nw}` as the number of the face's vertices")))?;
        if n < 3 {
            return Err(MeshError::new(
                Location::Face(fi as u32),
                MeshErrorKind::TooFewSides { face: fi as u32, sides: n, line: Some(l) },
            ));
        }
        let mut face = Vec::with_capacity(n.min(16));
        let mut line = l;
        loop {
            for w in words.by_ref() {
                let i: i64 =
                    w.parse().map_err(|_| syntax(line, format!("face {fi}: cannot read `{w}` as a vertex index")))?;
                if i < 0 {
                    return Err(MeshError::new(
                        Location::Face(fi as u32),
                        MeshErrorKind::IndexOutOfRange {
                            face: fi as u32,
                            index: i,
                            vertices: nv,
                            line: Some(line),
                            hint: RangeHint::None,
                        },
                    ));
                }
                min_used = min_used.min(i);
                max_used = max_used.max(i);
                if i >= nv as i64 {
                    out_of_range.get_or_insert((fi as u32, i, line));
                }
                // `nv` itself is kept: it is the last vertex of a 1-based file
                face.push(if i <= nv as i64 { i as u32 } else { u32::MAX });
                if face.len() == n {
                    break;
                }
            }
            if face.len() == n {
                break;
            }
            // the record goes on on the next line
            let Some((l2, s2)) = lines.next() else {
                return Err(truncated(lines.last));
            };
            line = l2;
            words = s2.split_whitespace();
        }
        faces.push(face);
    }
    let mut numbering = Numbering::ZeroBased;
    if let Some((face, index, line)) = out_of_range {
        // Only a 1-based reading fits: no face uses 0, and the largest index is the last vertex.
        if min_used >= 1 && max_used == nv as i64 {
            numbering = Numbering::OneBased;
            faces.iter_mut().flatten().for_each(|i| *i -= 1);
        } else {
            return Err(MeshError::new(
                Location::Face(face),
                MeshErrorKind::IndexOutOfRange { face, index, vertices: nv, line: Some(line), hint: RangeHint::None },
            ));
        }
    }
    if faces.is_empty() {
        return Err(MeshError::new(Location::Mesh, MeshErrorKind::NoFaces { vertices: nv }));
    }
    Ok((RawMesh { positions, faces }, numbering))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_header_variants_comments_and_split_records() {
        let off = "# a comment\nCOFF 4 1 0\n\n0 0 0 255 0 0\n1 0 0 # x\n1 1 0\n0 1\n 0\n\
                   4 0 1\n 2 3 255 255 255\n";
        let m = read_off(off.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.positions[3], DVec3::new(0.0, 1.0, 0.0));
        assert_eq!(m.faces, vec![vec![0, 1, 2, 3]]);
    }

    #[test]
    fn a_file_numbered_from_one_is_read_as_such_and_says_so() {
        let off = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 1 2 3 4\n";
        let (m, numbering) = read_off_numbered(off.as_bytes()).unwrap();
        assert_eq!(numbering, Numbering::OneBased);
        assert_eq!(m.faces, vec![vec![0, 1, 2, 3]]);
    }

    #[test]
    fn a_file_using_both_index_0_and_the_vertex_count_is_refused() {
        let off = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 2 3 4\n";
        let e = read_off(off.as_bytes()).unwrap_err();
        assert_eq!(e.location, Location::Face(0));
        assert_eq!(e.to_string(), "face 0 (line 7) refers to vertex 4, but the file has 4 vertices (indices 0..3)");
    }

    #[test]
    fn record_lines_name_where_each_record_starts() {
        let off = "OFF\n# c\n3 1 0\n0 0 0\n1\n 0 0\n0 1 0\n\n3 0\n1 2\n";
        let lines = record_lines(off.as_bytes()).unwrap();
        assert_eq!(lines.vertices, [4, 5, 7]);
        assert_eq!(lines.faces, [9]);
    }
}
