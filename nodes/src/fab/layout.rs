//! What the fabrication stages start from: per side, patches whose strips are listed in print
//! order, and the geometry of those strips (their rungs, oriented from the previous strip
//! towards the next).
//!
//! A [`Layout`] is built from a [`Partition`] ([`Layout::from_partition`]) or directly from
//! lists of strips ([`Layout::new`]), so the stages do not depend on how the cuts were made. This
//! module checks that each listed strip is a chain of faces joined through rungs and orients the
//! rungs; it does not decide cuts, print order or feasibility (that is `partition`).

use std::sync::Arc;

use super::model::{Rung, StripGeom};
use super::FabError;
use crate::mesh::{Family, SdqMesh};
use crate::partition::Partition;

/// A strip of a patch: faces in order along it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct StripSpec {
    pub faces: Vec<u32>,
    /// Whether the last face joins the first (printed as closed paths).
    pub closed: bool,
}

/// A patch of one side: its faces and its strips in print order (first printed first).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PatchSpec {
    pub side: Family,
    /// Its index among its side's patches (kept on the piece, to name it).
    pub patch: u32,
    /// Its faces, sorted.
    pub faces: Vec<u32>,
    pub strips: Vec<StripSpec>,
}

/// Patches of both sides of one mesh, the input of [`super::paths()`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layout {
    #[serde(with = "super::arc_mesh")]
    pub mesh: Arc<SdqMesh>,
    /// Side U's patches, then side V's.
    pub patches: Vec<PatchSpec>,
    /// The partition's history (empty for explicit layouts).
    #[serde(default)]
    pub record: crate::partition::CutRecord,
}

impl Layout {
    /// A layout from explicit patches (faces sorted here).
    pub fn new(mesh: Arc<SdqMesh>, mut patches: Vec<PatchSpec>) -> Layout {
        for p in &mut patches {
            p.faces.sort_unstable();
            p.faces.dedup();
        }
        Layout { mesh, patches, record: Default::default() }
    }

    /// Every patch of both sides of a partition (U first), strips in the partition's print
    /// order. The adapter to `partition`: it copies faces and strips and nothing else.
    pub fn from_partition(p: &Partition) -> Layout {
        let mut patches = Vec::new();
        for side in &p.sides {
            for (k, patch) in side.patches.iter().enumerate() {
                patches.push(PatchSpec {
                    side: side.family,
                    patch: k as u32,
                    faces: patch.faces.clone(),
                    strips: patch
                        .strips
                        .iter()
                        .map(|s| StripSpec { faces: s.faces.clone(), closed: s.closed })
                        .collect(),
                });
            }
        }
        let mut layout = Layout::new(p.mesh.clone(), patches);
        layout.record = p.record.clone();
        layout
    }
}

/// Per mesh face, which piece of one side it belongs to and its strip there (`NONE` if none).
pub(crate) struct SideIndex {
    pub piece: Vec<u32>,
    pub strip: Vec<u32>,
}

pub(crate) const NONE: u32 = u32::MAX;

impl SideIndex {
    pub fn new(faces: usize) -> SideIndex {
        SideIndex { piece: vec![NONE; faces], strip: vec![NONE; faces] }
    }

    /// Records the strips of piece `key`.
    pub fn add(&mut self, key: u32, strips: &[StripSpec]) {
        for (k, s) in strips.iter().enumerate() {
            for &f in &s.faces {
                if let Some(slot) = self.piece.get_mut(f as usize) {
                    *slot = key;
                    self.strip[f as usize] = k as u32;
                }
            }
        }
    }

    #[inline]
    fn strip_of(&self, key: u32, f: u32) -> Option<u32> {
        (self.piece[f as usize] == key).then(|| self.strip[f as usize])
    }
}

/// The half-edge of face `f` whose twin lies in face `g` and whose edge has colour `family`.
fn shared_he(mesh: &SdqMesh, family: Family, f: u32, g: u32) -> Option<u32> {
    (4 * f..4 * f + 4)
        .find(|&h| mesh.edge_family[mesh.edge(h) as usize] == family && mesh.twin(h).is_some_and(|t| mesh.face(t) == g))
}

fn broken(side: Family, patch: u32, strip: usize, position: usize, face: u32, why: &str) -> FabError {
    FabError::BrokenStrip { side, patch, strip, position, face, why: why.to_string() }
}

/// The strips' geometry for a piece: rungs oriented from the previous strip towards the next,
/// support flags and rib coordinates. `key` is the piece's number in `index`.
pub(crate) fn strip_geoms(
    mesh: &SdqMesh,
    side: Family,
    patch: u32,
    specs: &[StripSpec],
    index: &SideIndex,
    key: u32,
) -> Result<Vec<StripGeom>, FabError> {
    let rung_family = side.other();
    let n_f = mesh.num_faces() as u32;
    let mut out: Vec<StripGeom> = Vec::with_capacity(specs.len());
    for (k, spec) in specs.iter().enumerate() {
        let m = spec.faces.len();
        if m == 0 {
            return Err(FabError::EmptyStrip { side, patch, strip: k });
        }
        if let Some(&f) = spec.faces.iter().find(|&&f| f >= n_f) {
            return Err(FabError::FaceOutOfRange { face: f, faces: n_f as usize });
        }
        // Entering rung half-edge per face.
        let f0 = spec.faces[0];
        let h0 = if m >= 2 {
            let out_he = shared_he(mesh, rung_family, f0, spec.faces[1]).ok_or_else(|| {
                broken(side, patch, k, 1, spec.faces[1], "not joined to the face before it by a rung")
            })?;
            mesh.opposite(out_he)
        } else {
            (4 * f0..4 * f0 + 4)
                .find(|&h| mesh.edge_family[mesh.edge(h) as usize] == rung_family)
                .expect("a quad has two rungs")
        };
        if spec.closed {
            let last = spec.faces[m - 1];
            if m < 2 || mesh.twin(h0).map(|t| mesh.face(t)) != Some(last) {
                return Err(broken(
                    side,
                    patch,
                    k,
                    0,
                    f0,
                    "listed as closed, but its last face does not join its first",
                ));
            }
        }
        let mut h_in = Vec::with_capacity(m);
        h_in.push(h0);
        for i in 1..m {
            let prev = h_in[i - 1];
            let t = mesh.twin(mesh.opposite(prev)).filter(|&t| mesh.face(t) == spec.faces[i]).ok_or_else(|| {
                broken(side, patch, k, i, spec.faces[i], "not joined to the face before it by a rung")
            })?;
            h_in.push(t);
        }
        // Which side (A = next(h_in), B = prev(h_in)) rests on the previous strip.
        let mut votes_a_prev = 0i64;
        let mut votes_b_prev = 0i64;
        let neighbour_strip = |h: u32| mesh.twin(h).and_then(|t| index.strip_of(key, mesh.face(t)));
        for &h in &h_in {
            for (side_he, is_a) in [(mesh.next(h), true), (mesh.prev(h), false)] {
                if let Some(s) = neighbour_strip(side_he) {
                    let s = s as i64;
                    let vote = if s == k as i64 - 1 {
                        1
                    } else if s == k as i64 + 1 {
                        -1
                    } else {
                        0
                    };
                    if is_a {
                        votes_a_prev += vote;
                    } else {
                        votes_b_prev += vote;
                    }
                }
            }
        }
        let guessed = votes_a_prev == 0 && votes_b_prev == 0;
        let prev_is_a = votes_a_prev > votes_b_prev;
        // Supported faces: the previous side's edge has its twin in strip k − 1.
        let supported_face: Vec<bool> = h_in
            .iter()
            .map(|&h| {
                if k == 0 {
                    return true;
                }
                let side_he = if prev_is_a { mesh.next(h) } else { mesh.prev(h) };
                neighbour_strip(side_he) == Some(k as u32 - 1)
            })
            .collect();
        let n_r = if spec.closed { m } else { m + 1 };
        let mut rungs = Vec::with_capacity(n_r);
        for i in 0..n_r {
            let (edge, va, vb) = if i < m {
                let h = h_in[i];
                (mesh.edge(h), mesh.target(h), mesh.origin(h))
            } else {
                let o = mesh.opposite(h_in[m - 1]);
                (mesh.edge(o), mesh.origin(o), mesh.target(o))
            };
            let (a, b) = if prev_is_a { (va, vb) } else { (vb, va) };
            let before = if i > 0 {
                Some(i - 1)
            } else if spec.closed {
                Some(m - 1)
            } else {
                None
            };
            let here = (i < m).then_some(i);
            let supported = before.is_some_and(|j| supported_face[j]) || here.is_some_and(|j| supported_face[j]);
            let singular = mesh.is_singular(a) || mesh.is_singular(b);
            rungs.push(Rung { edge, a, b, supported, singular });
        }
        out.push(StripGeom {
            faces: spec.faces.clone(),
            closed: spec.closed,
            rungs,
            n_paths: 0,
            layers: Vec::new(),
            out_of_bounds_rungs: 0,
            faces_not_crossed: 0,
            orientation_guessed: guessed,
            rung_coord: Vec::new(),
        });
    }
    assign_rung_coords(&mut out);
    Ok(out)
}

/// Rib coordinates: the first strip's rungs are numbered 0, 1, …; each later strip continues
/// the numbering of the rungs of the previous strip it stands on (its rung's `a` is their
/// rung's `b`), so a rung line of the patch keeps one number. A strip that stands on nothing
/// restarts at 0. Closed strips on closed strips of the same length count modulo that length.
fn assign_rung_coords(strips: &mut [StripGeom]) {
    let mut prev_b: Vec<(u32, i64)> = Vec::new();
    let mut prev_closed_len: Option<usize> = None;
    for s in strips.iter_mut() {
        let n = s.rungs.len();
        let mut matches: Vec<(usize, i64)> = Vec::new();
        for (i, r) in s.rungs.iter().enumerate() {
            if let Ok(j) = prev_b.binary_search_by_key(&r.a, |&(v, _)| v) {
                matches.push((i, prev_b[j].1));
                if matches.len() >= 2 {
                    break;
                }
            }
        }
        let coord: Vec<i64> = match matches.as_slice() {
            [] => (0..n as i64).collect(),
            [(i0, c0)] => (0..n).map(|i| c0 + i as i64 - *i0 as i64).collect(),
            [(i0, c0), (i1, c1), ..] => {
                let dir = if (c1 - c0).signum() == (*i1 as i64 - *i0 as i64).signum() { 1 } else { -1 };
                (0..n).map(|i| c0 + dir * (i as i64 - *i0 as i64)).collect()
            }
        };
        let coord = match (s.closed, prev_closed_len) {
            (true, Some(len)) if len == n && !matches.is_empty() => {
                coord.into_iter().map(|c| c.rem_euclid(n as i64)).collect()
            }
            _ => coord,
        };
        prev_b = s.rungs.iter().zip(&coord).map(|(r, &c)| (r.b, c)).collect();
        prev_b.sort_unstable();
        prev_closed_len = s.closed.then_some(n);
        s.rung_coord = coord;
    }
}
