//! Ribs and connections (the paper's Section 4.3, Fig. 7c): rigidifying ribs standing in the
//! hollow between the walls, every `every` strips, transversal to the paths; one side's ribs are
//! interrupted where the other side's cross, so the two sides interlock; screw points at the
//! crossings.
//!
//! **Where.** A rib of a piece lies along one of its rung lines (a chain of rungs across its
//! strips, continued from strip to strip through shared vertices; see
//! [`StripGeom::rung_coord`](super::StripGeom::rung_coord)), so it runs along the print direction
//! T, across the paths. Rib lines are chosen every `every` rung coordinates (`every` strips of
//! the other family), strictly inside the piece's range of coordinates and centred in it. So a
//! U piece's ribs run along V-coloured edge lines and a V piece's along U-coloured ones: the
//! two sides' ribs cross at mesh vertices.
//!
//! **How they are printed.** A rib is printed by the wall paths it crosses, layer by layer: at
//! the rib's rung each wall path leaves the wall at `p − (w/2)τ` (`τ` the path's direction),
//! goes `H` into the hollow, `w` along, and back to the wall at `p + (w/2)τ`, each move tagged
//! [`SegmentType::Rib`]. Stacked along T, these excursions form a rib two beads (`2w`) thick.
//! `H` is the distance between the two walls' bead centres less one bead width, `H = 2o − w`
//! (`t − 2n` = 5 mm by default, from the offsets `±o` of `offset`): the rib's beads fill the
//! hollow from this wall's inner face to the other wall's inner face. No excursion is made at
//! the first or last point of a path (a strip's end at the piece's boundary); a closed path
//! starting on a rib is started one point later.
//!
//! **Interlocking.** The ribs of [`RibOptions::interrupted_side`] (default V) are interrupted
//! where a rib of the other side crosses: at a crossing vertex `x`, a layer whose bead's centre
//! line lies within `1.5w + gap_mm` of `x` along T makes no excursion. The other side's rib
//! (continuous) has its beads within `w/2` of `x`, so between its beads and the interrupted
//! side's nearest ones there is `gap_mm` of play on each side ([`slot_reach`]). Where the two
//! families cross at an angle ψ other than 90°, that distance holds across the other rib, so
//! the slot reaches `(1.5w + gap + (w/2)|cos ψ|) / sin ψ` along T. Wherever else an
//! excursion's beads would come closer than `w + gap_mm` (centre line to centre line) to the
//! continuous side's rib beads on the assembled model (near a piece's edge, where a crossing
//! vertex belongs to a neighbour), it is left out as well ([`RibClearance`]); the continuous
//! side's ribs are made first.
//!
//! **Screws.** A screw point joins the two pieces of a crossing (the mesh vertex, its normal as
//! the screw axis, and the two pieces). It sits at the crossing when its ring (radius
//! `screw_diameter_mm / 2`, plus a quarter millimetre), seen along the axis, lies on faces both
//! pieces print, on each piece's wall (the offset surface, which curvature narrows or widens),
//! so it holds where faces are smaller than the ring too; a
//! crossing near a piece's edge (a cut, a face `Tolerance` removed) moves its screw inward to
//! the nearest vertex within two rings where both do, or has none. The assembly sheet lists overlapping pieces left with
//! fewer than two screws.
//!
//! **Resting on support.** An excursion of a later layer is made only where it stands on the
//! excursion the layer below made on its rib line (its points in the hollow within half a bead
//! of that one's path, a layer height down T), or resumes above a slot ([`stands`]). So a rib
//! starts on the piece's first layer and nowhere else: where a layer crosses a rib line without
//! an excursion (a path ends on it, a strip stops short of it) the rib ends there, rather than
//! hang its next layer in the hollow. The first layer's excursions reach past the platform (one
//! bead under the first path) into the hollow, so each gets a pad: a support column from the
//! plate up under its beads, laid and ordered with the other support (`support::add_pads`).
//!
//! This module does not drill, and does not model rib–rib contact beyond the slots.

use glam::DVec3;
use rayon::prelude::*;

use super::beads::{distance_squared_to_segment, SegmentGrid};
use super::checks::{check_layers, check_seams};
use super::layout::NONE;
use super::model::{PathKind, Piece, PrintPath, PrintPoint, RibLine, ScrewPoint, SegmentType};
use super::offset::OffsetOptions;
pub use super::options::rib_depth;
use super::support::add_pads;
pub use super::verdicts::RibCheck;
use super::{summary, FabError, FabricatedPieces, PieceStage, SupportedPieces};
use crate::mesh::normals::{vertex_normals, VertexNormals};
use crate::mesh::{Family, SdqMesh};

/// Parameters of [`ribs()`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct RibOptions {
    /// Ribs every this many strips (rung lines) (default 4, the paper's).
    pub every: u32,
    /// The side whose ribs are interrupted at the crossings (default V).
    pub interrupted_side: Family,
    /// Play between a rib and the slot in the other side's rib, each side (default 1 mm).
    pub gap_mm: f64,
    /// The screws' diameter: a screw point has a ring of it inside both pieces' walls (default
    /// 3 mm, an M3).
    pub screw_diameter_mm: f64,
}

/// Two beads of one side closer than this (centre line to centre line, mm) print the same seam
/// twice ([`check_seams`]).
pub const SEAM_WITHIN_MM: f64 = 0.5;

/// How far beyond its radius a screw's ring keeps from a piece's edge, mm.
const SCREW_EDGE_MARGIN_MM: f64 = 0.25;

impl Default for RibOptions {
    fn default() -> Self {
        RibOptions { every: 4, interrupted_side: Family::V, gap_mm: 1.0, screw_diameter_mm: 3.0 }
    }
}

impl RibOptions {
    pub fn validate(&self) -> Result<(), FabError> {
        if self.every == 0 {
            return Err(FabError::invalid("ribs", "every", "at least 1", 0));
        }
        if !(self.gap_mm.is_finite() && self.gap_mm >= 0.0) {
            return Err(FabError::invalid("ribs", "gap_mm", "a finite number ≥ 0", self.gap_mm));
        }
        if !(self.screw_diameter_mm.is_finite() && (0.5..=20.0).contains(&self.screw_diameter_mm)) {
            return Err(FabError::invalid(
                "ribs",
                "screw_diameter_mm",
                "a number in [0.5, 20]",
                self.screw_diameter_mm,
            ));
        }
        Ok(())
    }
}

/// The rib coordinates of a piece (module docs).
pub(crate) fn rib_coords(piece: &Piece, every: u32) -> Vec<i64> {
    let (mut lo, mut hi) = (i64::MAX, i64::MIN);
    for s in &piece.strips {
        for &c in &s.rung_coord {
            lo = lo.min(c);
            hi = hi.max(c);
        }
    }
    if lo > hi {
        return Vec::new();
    }
    let e = every as i64;
    let span = hi - lo;
    let off = (span.rem_euclid(e) + e) / 2;
    let mut out = Vec::new();
    let mut c = lo + off;
    while c < hi {
        if c > lo {
            out.push(c);
        }
        c += e;
    }
    out
}

fn is_rib(coords: &[i64], c: i64) -> bool {
    coords.binary_search(&c).is_ok()
}

/// Per mesh vertex, the piece of a side whose rib line passes through it (`NONE` if none).
fn rib_vertices(pieces: &[Piece], coords: &[Vec<i64>], side: Family, n_v: usize) -> Vec<u32> {
    let mut at = vec![NONE; n_v];
    for (i, p) in pieces.iter().enumerate() {
        if p.side != side {
            continue;
        }
        for s in &p.strips {
            for (r, &c) in s.rungs.iter().zip(&s.rung_coord) {
                if is_rib(&coords[i], c) {
                    for v in [r.a, r.b] {
                        if at[v as usize] == NONE {
                            at[v as usize] = i as u32;
                        }
                    }
                }
            }
        }
    }
    at
}

/// Whether the bead of a wall layer ending at `p` (height `h` along `t`, its centre line `h/2`
/// below `p`) has its centre within `reach` of the crossing `x` along `t`, on the rib line
/// through it (`lateral`: how far off the line, across `t`, still counts as on it).
pub(crate) fn in_slot(p: DVec3, t: DVec3, h: f64, x: DVec3, reach: f64, lateral: f64) -> bool {
    let d = p - x;
    let along = d.dot(t);
    (d - t * along).length() < lateral && (along - 0.5 * h).abs() < reach
}

/// How far from a crossing, centre line to centre line, the interrupted side's nearest rib bead
/// stays across the other side's rib: the other side's rib beads lie within `w/2` of the
/// crossing, so `1.5w + gap` leaves `gap` of play between the beads' faces. Along the
/// interrupted side's T, a slot reaches further where the families cross obliquely
/// ([`crossing_reach`]).
pub fn slot_reach(offset: &OffsetOptions, opts: &RibOptions) -> f64 {
    1.5 * offset.nozzle_mm + opts.gap_mm
}

/// A crossing on a rib line of the interrupted side: where it lies on the piece's wall (in the
/// piece's frame), and how far along T from it the interrupted side's beads stay.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Slot {
    at: DVec3,
    reach: f64,
}

/// Least sine of the angle between the two families at a crossing that [`crossing_reach`]
/// divides by (nearly parallel families would ask for an unbounded slot).
const MIN_CROSSING_SINE: f64 = 0.25;

/// The reach along T of a slot at the mesh vertex `v` (module docs, "Interlocking"): the other
/// side's rib runs along the other family's edges, at the angle ψ to this side's T, and this
/// side's beads (half a bead either side of the rib line) must keep `reach` from it measured
/// across it, so they stay `(reach + (w/2)·|cos ψ|) / sin ψ` from the crossing along T.
fn crossing_reach(mesh: &SdqMesh, v: u32, reach: f64, w: f64) -> f64 {
    let at = mesh.positions[v as usize];
    let direction = |family: Family| {
        mesh.outgoing(v)
            .find(|&he| mesh.edge_family[mesh.edge(he) as usize] == family)
            .and_then(|he| (mesh.positions[mesh.target(he) as usize] - at).try_normalize())
    };
    let (Some(a), Some(b)) = (direction(Family::U), direction(Family::V)) else { return reach };
    let sin = a.cross(b).length().max(MIN_CROSSING_SINE);
    (reach + 0.5 * w * a.dot(b).abs()) / sin
}

/// Per rib line (index into `coords`), the crossings on it (`is_crossing` vertices at its
/// rungs' ends), on the piece's wall and in its frame, each with its reach (`reach` across the
/// other side's rib, [`crossing_reach`]).
#[allow(clippy::too_many_arguments)]
fn rib_slots(
    piece: &Piece,
    coords: &[i64],
    is_crossing: impl Fn(u32) -> bool,
    mesh: &crate::mesh::SdqMesh,
    normals: &VertexNormals,
    offset: &OffsetOptions,
    reach: f64,
) -> Vec<Vec<Slot>> {
    let o = offset.signed_offset(piece.side);
    let mut slots: Vec<Vec<Slot>> = vec![Vec::new(); coords.len()];
    for s in &piece.strips {
        for (r, &c) in s.rungs.iter().zip(&s.rung_coord) {
            if let Ok(j) = coords.binary_search(&c) {
                for v in [r.a, r.b] {
                    if is_crossing(v) {
                        let at = piece.transform.apply(mesh.positions[v as usize] + normals.offset[v as usize] * o);
                        if !slots[j].iter().any(|x| x.at == at) {
                            slots[j].push(Slot { at, reach: crossing_reach(mesh, v, reach, offset.nozzle_mm) });
                        }
                    }
                }
            }
        }
    }
    slots
}

/// The four points of the excursion a wall path makes at its point `idx` (module docs): from
/// the wall half a bead back along the path, `depth` along the inward normal, a bead along, and
/// back to the wall half a bead on. `idx` is neither end of the path.
fn excursion(points: &[PrintPoint], idx: usize, depth: f64, inward_sign: f64) -> [DVec3; 4] {
    let p = points[idx];
    let tau = (points[idx + 1].position - points[idx - 1].position).normalize_or_zero();
    let inward = p.normal * inward_sign;
    let half = 0.5 * p.w;
    let (pa, pb) = (p.position - tau * half, p.position + tau * half);
    [pa, pa + inward * depth, pb + inward * depth, pb]
}

/// What the last layer to cross a rib line left there: what the next layer's excursion on the
/// line would stand on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Below {
    /// No rib: the line has not started, or a layer crossed it without an excursion.
    Nothing,
    /// An excursion, its four points (see [`excursion`]) on the nozzle's path.
    Excursion([DVec3; 4]),
    /// A slot (or a stretch kept clear of the other side's rib): the interrupted side resumes
    /// above it, as the paper's interlock does.
    Slot,
}

/// Whether the excursion `beads` (layer height `h` along `t`, bead width `w`) stands (module
/// docs, "Resting on support"): on the piece's first layer (a pad carries it), above a slot, or
/// on the excursion the layer below made on its line, both its points in the hollow within half
/// a bead of that excursion's path a layer height below them. So a rib starts only on the first
/// layer; where a layer crosses a rib line without an excursion (a path's end there, a strip
/// that stops short of the line) the rib ends rather than hang its next layer in the hollow.
pub(crate) fn stands(below: Below, beads: &[DVec3; 4], t: DVec3, h: f64, w: f64, first_layer: bool) -> bool {
    first_layer
        || match below {
            Below::Nothing => false,
            Below::Slot => true,
            Below::Excursion(under) => [beads[1], beads[2]].iter().all(|&q| {
                let q = q - t * h;
                under.windows(2).any(|s| distance_squared_to_segment(q, s[0], s[1]) <= 0.25 * w * w)
            }),
        }
}

/// The continuous side's rib beads in the model's frame, to keep the interrupted side's beads
/// `limit` (centre line to centre line: a bead width plus `gap_mm`) from them wherever the two
/// sides' ribs meet, also where no crossing vertex says so (near a piece's edge, where the
/// nets are oblique).
pub(crate) struct RibClearance {
    limit: f64,
    beads: SegmentGrid,
}

impl RibClearance {
    /// The rib beads (moves ending at a [`SegmentType::Rib`] point; their centre lines, half a
    /// layer height down T from the nozzle's path) of `pieces`, each taken to the model's frame
    /// by the inverse of its transform.
    pub(crate) fn of<'a>(pieces: impl Iterator<Item = &'a Piece>, limit: f64) -> Self {
        // Cells a little wider than the limit: the check asks with a little slack beyond it.
        let mut beads = SegmentGrid::new(limit + 0.1);
        for piece in pieces {
            let to_model = piece.transform.inverse();
            for path in piece.wall_paths() {
                for w in path.points.windows(2) {
                    if w[1].segment == SegmentType::Rib {
                        let down = w[1].t * (0.5 * w[1].h);
                        beads.insert(to_model.apply(w[0].position - down), to_model.apply(w[1].position - down));
                    }
                }
            }
        }
        RibClearance { limit, beads }
    }

    /// Whether the bead centre line `beads` (model frame) comes closer than the limit, less
    /// `slack`, to a rib bead of the other side (sampled every quarter millimetre).
    pub(crate) fn too_close(&self, beads: &[DVec3], slack: f64) -> bool {
        self.beads.polyline_near(beads, self.limit - slack, CLEARANCE_SAMPLE_MM)
    }
}

/// Sampling of a bead against [`RibClearance`], mm.
const CLEARANCE_SAMPLE_MM: f64 = 0.25;

/// Adds the excursions to one path; `below` (per rib line) says what the layers before left on
/// each line and is updated.
#[allow(clippy::too_many_arguments)]
fn rib_path(
    path: &mut PrintPath,
    piece_strips: &[super::StripGeom],
    coords: &[i64],
    slots: Option<&[Vec<Slot>]>,
    clear: Option<(&RibClearance, &super::Transform)>,
    below: &mut [Below],
    depth: f64,
    inward_sign: f64,
) {
    let Some(k) = path.strip else { return };
    let strip = &piece_strips[k as usize];
    let on_rib = |p: &PrintPoint| p.rung.is_some_and(|r| is_rib(coords, strip.rung_coord[r as usize]));
    // A closed path starting on a rib starts one point later (or the next off a rib).
    let mut turns = 0;
    while path.closed && path.points.len() > 2 && on_rib(&path.points[0]) && turns + 2 < path.points.len() {
        let first = path.points[0];
        let mut pts: Vec<PrintPoint> = path.points[1..].to_vec();
        pts.push(path.points[1]);
        pts[0].segment = first.segment;
        pts[0].flow = first.flow;
        pts[0].speed = first.speed;
        path.points = pts;
        turns += 1;
    }
    let len = path.points.len();
    let first_layer = path.strip == Some(0) && path.layer == 1;
    let mut out: Vec<PrintPoint> = Vec::with_capacity(len + 8);
    for idx in 0..len {
        let p = path.points[idx];
        if !on_rib(&p) {
            out.push(p);
            continue;
        }
        let r = p.rung.expect("a rib point is on a rung") as usize;
        let j = coords.binary_search(&strip.rung_coord[r]).expect("a rib coordinate");
        out.push(p);
        if idx == 0 || idx + 1 == len {
            below[j] = Below::Nothing;
            continue;
        }
        if slots.is_some_and(|slots| slots[j].iter().any(|x| in_slot(p.position, p.t, p.h, x.at, x.reach, p.w))) {
            below[j] = Below::Slot;
            continue;
        }
        let beads = excursion(&path.points, idx, depth, inward_sign);
        if let Some((clearance, to_model)) = clear {
            if clearance.too_close(&beads.map(|q| to_model.apply(q - p.t * (0.5 * p.h))), 0.0) {
                below[j] = Below::Slot;
                continue;
            }
        }
        if !stands(below[j], &beads, p.t, p.h, p.w, first_layer) {
            below[j] = Below::Nothing;
            continue;
        }
        below[j] = Below::Excursion(beads);
        out.pop();
        let [pa, ra, rb, pb] = beads;
        let rib = |q: DVec3| PrintPoint { position: q, segment: SegmentType::Rib, ..p };
        out.push(PrintPoint { position: pa, rung: None, ..p });
        out.push(rib(ra));
        out.push(rib(rb));
        out.push(rib(pb));
    }
    path.points = out;
}

/// The bottoms of the first layer's rib excursions (module docs, "Resting on support"): for each
/// excursion of a path of the piece's first strip's first layer, the polyline under its beads
/// from where they leave the platform's bead (half a bead in from the wall) to the far end and
/// back, each point moved down its layer height along its T.
fn first_layer_excursions(piece: &Piece, depth: f64) -> Vec<Vec<DVec3>> {
    let mut out = Vec::new();
    for path in piece.wall_paths().filter(|p| p.strip == Some(0) && p.layer == 1) {
        let pts = &path.points;
        for i in 1..pts.len().saturating_sub(2) {
            let starts = pts[i].segment == SegmentType::Rib && pts[i - 1].segment != SegmentType::Rib;
            if !(starts && pts[i + 1].segment == SegmentType::Rib && pts[i + 2].segment == SegmentType::Rib) {
                continue;
            }
            let bottom = |p: &PrintPoint| p.position - p.t * p.h;
            let [a, ra, rb, b] = [&pts[i - 1], &pts[i], &pts[i + 1], &pts[i + 2]].map(bottom);
            let f = if depth > 0.0 { (0.5 * pts[i].w / depth).min(1.0) } else { 1.0 };
            out.push(vec![a.lerp(ra, f), ra, rb, b.lerp(rb, f)]);
        }
    }
    out
}

/// Per mesh vertex, the U and the V piece whose ribs cross there (`None` where no ribs of both
/// sides meet); `coords` are each piece's rib coordinates.
fn crossings(pieces: &[Piece], coords: &[Vec<i64>], opts: &RibOptions, n_v: usize) -> Vec<Option<[u32; 2]>> {
    let continuous = opts.interrupted_side.other();
    let cont_at = rib_vertices(pieces, coords, continuous, n_v);
    let intr_at = rib_vertices(pieces, coords, opts.interrupted_side, n_v);
    (0..n_v)
        .map(|v| {
            (cont_at[v] != NONE && intr_at[v] != NONE).then(|| {
                if continuous == Family::U {
                    [cont_at[v], intr_at[v]]
                } else {
                    [intr_at[v], cont_at[v]]
                }
            })
        })
        .collect()
}

/// Whether a screw at the mesh vertex `v`, along `axis`, has its ring of `radius` inside
/// `piece`'s wall (the mesh moved `offset` along the vertex normals): a walk over faces from
/// those around `v`, through every edge whose wall image, seen along the axis, comes within
/// `radius` of the axis, meets only faces the piece prints and no mesh boundary. Measured on
/// the wall rather than the surface: a curved surface's offset narrows or widens the faces.
fn ring_on_wall(
    mesh: &SdqMesh,
    normals: &VertexNormals,
    piece: &Piece,
    v: u32,
    axis: DVec3,
    offset: f64,
    radius: f64,
) -> bool {
    if mesh.is_boundary_vertex(v) {
        return false;
    }
    let flat = |x: DVec3| x - axis * x.dot(axis);
    let centre = flat(normals.offset_position(mesh, v, offset));
    let wall = |x: u32| flat(normals.offset_position(mesh, x, offset));
    let near = |he: u32| {
        let (a, b) = (wall(mesh.origin(he)), wall(mesh.target(he)));
        let ab = b - a;
        let s =
            if ab.length_squared() > 0.0 { ((centre - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
        (a + ab * s).distance(centre) < radius
    };
    let mut stack: Vec<u32> = mesh.outgoing(v).map(|he| mesh.face(he)).collect();
    let mut seen: Vec<u32> = stack.clone();
    while let Some(f) = stack.pop() {
        if !piece.prints_face(f) {
            return false;
        }
        for he in 4 * f..4 * f + 4 {
            if !near(he) {
                continue;
            }
            let Some(twin) = mesh.twin(he) else { return false };
            let g = mesh.face(twin);
            if !seen.contains(&g) {
                if seen.len() >= MAX_RING_FACES {
                    return false;
                }
                seen.push(g);
                stack.push(g);
            }
        }
    }
    true
}

/// Most faces a screw's ring may cover (a ring over more is on faces far smaller than a bead,
/// where no wall is printed as modelled).
const MAX_RING_FACES: usize = 256;

/// Where the screw of a crossing at `v` goes (module docs): `v` itself when its ring lies on
/// both pieces' walls ([`ring_on_wall`]), else the nearest vertex within two rings of `v` where
/// it does; `None` when there is none.
fn screw_vertex(
    mesh: &SdqMesh,
    normals: &VertexNormals,
    v: u32,
    pair: [&Piece; 2],
    offset: &OffsetOptions,
    radius: f64,
) -> Option<u32> {
    let inside = |x: u32| {
        let axis = normals.unit[x as usize];
        pair.iter().all(|p| ring_on_wall(mesh, normals, p, x, axis, offset.signed_offset(p.side), radius))
    };
    if inside(v) {
        return Some(v);
    }
    let ring = |x: u32| mesh.outgoing(x).map(|he| mesh.target(he)).collect::<Vec<u32>>();
    let mut near: Vec<u32> = ring(v);
    near.extend(near.clone().into_iter().flat_map(ring));
    near.sort_unstable();
    near.dedup();
    let at = mesh.positions[v as usize];
    near.into_iter().filter(|&x| x != v && inside(x)).min_by(|&a, &b| {
        at.distance_squared(mesh.positions[a as usize]).total_cmp(&at.distance_squared(mesh.positions[b as usize]))
    })
}

/// The Ribs stage (module docs).
pub fn ribs(supported: &SupportedPieces, opts: &RibOptions) -> Result<FabricatedPieces, FabError> {
    opts.validate()?;
    let offset = supported.params.offset.ok_or_else(|| {
        FabError::invalid("ribs", "pieces", "pieces with walls (after Offset)", "no offset parameters")
    })?;
    let mesh = &*supported.mesh;
    let n_v = mesh.num_vertices();
    let coords: Vec<Vec<i64>> = supported.pieces.iter().map(|p| rib_coords(p, opts.every)).collect();
    let crossings = crossings(&supported.pieces, &coords, opts, n_v);
    let normals = vertex_normals(mesh);
    let mut screws: Vec<ScrewPoint> = Vec::new();
    let mut crossing = vec![false; n_v];
    // The ring clears the walls' edges by a little more than the screw's radius.
    let screw_radius = 0.5 * opts.screw_diameter_mm + SCREW_EDGE_MARGIN_MM;
    for (v, pieces) in crossings.iter().enumerate() {
        if let Some([u, w]) = *pieces {
            crossing[v] = true;
            let pair = [&supported.pieces[u as usize], &supported.pieces[w as usize]];
            let Some(at) = screw_vertex(mesh, &normals, v as u32, pair, &offset, screw_radius) else { continue };
            if screws.iter().any(|s| s.vertex == at && s.pieces == [u, w]) {
                continue;
            }
            screws.push(ScrewPoint {
                vertex: at,
                position: mesh.positions[at as usize],
                axis: normals.unit[at as usize],
                pieces: [u, w],
            });
        }
    }
    let depth = rib_depth(&offset);
    let reach = slot_reach(&offset, opts);
    let mut pieces = supported.pieces.clone();
    let pad_errors = std::sync::Mutex::new(Vec::new());
    let limit = offset.nozzle_mm + opts.gap_mm;
    let interrupted = opts.interrupted_side;
    // The continuous side first; then the interrupted side, kept clear of its ribs.
    let mut clearance: Option<RibClearance> = None;
    for side in [interrupted.other(), interrupted] {
        if side == interrupted {
            clearance = Some(RibClearance::of(pieces.iter().filter(|p| p.side != interrupted), limit));
        }
        let clearance = clearance.as_ref();
        pieces.par_iter_mut().enumerate().filter(|(_, p)| p.side == side).for_each(|(i, piece)| {
            let inward_sign = -offset.signed_offset(piece.side).signum();
            // Per rib line of an interrupted piece, its crossings on this piece's wall.
            let slots = (piece.side == interrupted)
                .then(|| rib_slots(piece, &coords[i], |v| crossing[v as usize], mesh, &normals, &offset, reach));
            let to_model = piece.transform.inverse();
            let clear = clearance.map(|c| (c, &to_model));
            let mut lines: Vec<RibLine> = coords[i]
                .iter()
                .map(|&c| RibLine { coord: c, rungs: Vec::new(), interrupted_points: 0, excursions: 0 })
                .collect();
            for (k, s) in piece.strips.iter().enumerate() {
                for (r, &c) in s.rung_coord.iter().enumerate() {
                    if let Ok(j) = coords[i].binary_search(&c) {
                        lines[j].rungs.push((k as u32, r as u32));
                    }
                }
            }
            let strips = piece.strips.clone();
            let mut below = vec![Below::Nothing; coords[i].len()];
            for path in piece.paths.iter_mut().filter(|p| p.kind == PathKind::Wall) {
                rib_path(path, &strips, &coords[i], slots.as_deref(), clear, &mut below, depth, inward_sign);
            }
            let pads = first_layer_excursions(piece, depth);
            if let Some(support) = supported.params.support {
                let box_mm = supported.params.orient.unwrap_or_default().box_mm;
                if let Err(e) = add_pads(piece, i, &pads, &support, box_mm, supported.params.paths.speed_mm_s) {
                    pad_errors.lock().expect("no panic holds the lock").push(e);
                }
            }
            // Count per line from the result.
            for path in &piece.paths {
                let Some(k) = path.strip else { continue };
                let s = &strips[k as usize];
                for (idx, p) in path.points.iter().enumerate() {
                    let Some(r) = p.rung else { continue };
                    let c = s.rung_coord[r as usize];
                    let Ok(j) = coords[i].binary_search(&c) else { continue };
                    if p.segment == SegmentType::Rib {
                        // the tip's last point: one per excursion
                        if path.points.get(idx + 1).is_none_or(|q| q.segment != SegmentType::Rib) {
                            lines[j].excursions += 1;
                        }
                    } else if idx != 0 && idx + 1 != path.points.len() {
                        lines[j].interrupted_points += 1;
                    }
                }
            }
            piece.ribs = lines;
            piece.screws = screws
                .iter()
                .enumerate()
                .filter(|(_, s)| s.pieces.contains(&(i as u32)))
                .map(|(k, _)| k as u32)
                .collect();
            piece.summary = summary::summarize(piece);
        });
    }
    if let Some(e) = pad_errors.into_inner().expect("no panic holds the lock").into_iter().next() {
        return Err(e);
    }
    let mut params = supported.params.clone();
    params.ribs = Some(*opts);
    let mut out = FabricatedPieces {
        mesh: supported.mesh.clone(),
        params,
        pieces,
        screws,
        tolerance: supported.tolerance.clone(),
    };
    let checks = check_ribs(&out);
    let seams = check_seams(&out.pieces, SEAM_WITHIN_MM);
    let path_opts = out.params.paths;
    out.pieces.par_iter_mut().zip(checks).zip(seams).for_each(|((piece, c), seam)| {
        piece.checks.ribs = Some(c);
        piece.checks.seams = Some(seam);
        piece.checks.layers = Some(check_layers(piece, &path_opts));
    });
    Ok(out)
}

/// Checks every piece's ribs (see [`RibCheck`]); one result per piece, in order. Works from the
/// pieces' paths and strips, the screw points and the stored parameters.
pub fn check_ribs(stage: &impl PieceStage) -> Vec<RibCheck> {
    let params = stage.params();
    let opts = params.ribs.unwrap_or_default();
    let offset = params.offset.unwrap_or_default();
    let mesh = stage.mesh();
    let normals = vertex_normals(mesh);
    let reach = slot_reach(&offset, &opts);
    let all_coords: Vec<Vec<i64>> = stage.pieces().iter().map(|p| rib_coords(p, opts.every)).collect();
    let crossing = crossings(stage.pieces(), &all_coords, &opts, mesh.num_vertices());
    let clearance = RibClearance::of(
        stage.pieces().iter().filter(|p| p.side != opts.interrupted_side),
        offset.nozzle_mm + opts.gap_mm,
    );
    let depth = rib_depth(&offset);
    stage
        .pieces()
        .par_iter()
        .enumerate()
        .map(|(i, piece)| {
            let coords = rib_coords(piece, opts.every);
            let mut c = RibCheck {
                every: opts.every,
                ribs: coords.len() as u32,
                rib_height_mm: rib_depth(&offset),
                ..Default::default()
            };
            // Spacing along every strip.
            for s in &piece.strips {
                let idx: Vec<usize> = (0..s.rungs.len()).filter(|&r| is_rib(&coords, s.rung_coord[r])).collect();
                for w in idx.windows(2) {
                    let wraps =
                        s.closed && (s.rung_coord[w[1]] - s.rung_coord[w[0]]).unsigned_abs() as usize != w[1] - w[0];
                    if w[1] - w[0] != opts.every as usize && !wraps {
                        c.spacing_violations += 1;
                    }
                }
            }
            c.crossings = crossing.iter().filter(|c| c.is_some_and(|p| p.contains(&(i as u32)))).count() as u32;
            let slots = rib_slots(piece, &coords, |v| crossing[v as usize].is_some(), mesh, &normals, &offset, reach);
            let slots_at = |s: &super::StripGeom, r: u32| -> &[Slot] {
                coords.binary_search(&s.rung_coord[r as usize]).map(|j| &slots[j][..]).unwrap_or(&[])
            };
            let o = offset.signed_offset(piece.side);
            let interrupted_side = piece.side == opts.interrupted_side;
            let to_model = piece.transform.inverse();
            // An excursion's bead centre lines in the model's frame (its points share T and h).
            let in_model = |beads: [DVec3; 4], p: &PrintPoint| beads.map(|q| to_model.apply(q - p.t * (0.5 * p.h)));
            let mut below = vec![Below::Nothing; coords.len()];
            let line = |s: &super::StripGeom, p: &PrintPoint| {
                p.rung.and_then(|r| coords.binary_search(&s.rung_coord[r as usize]).ok())
            };
            for path in piece.wall_paths() {
                let Some(k) = path.strip else { continue };
                let s = &piece.strips[k as usize];
                let len = path.points.len();
                let first_layer = k == 0 && path.layer == 1;
                for (idx, p) in path.points.iter().enumerate() {
                    if p.segment == SegmentType::Rib {
                        if path.points.get(idx + 1).is_none_or(|q| q.segment != SegmentType::Rib) {
                            c.excursions += 1;
                            if let (Some(j), true) = (line(s, p), idx >= 3) {
                                let beads = [idx - 3, idx - 2, idx - 1, idx].map(|k| path.points[k].position);
                                if !stands(below[j], &beads, p.t, p.h, p.w, first_layer) {
                                    c.hanging += 1;
                                }
                                below[j] = Below::Excursion(beads);
                            }
                            // Back on the wall here; the tip is the point before.
                            let tip = path.points[idx - 1].position - p.position;
                            let depth = -tip.dot(p.normal) * o.signum();
                            if idx < 3 || (depth - c.rib_height_mm).abs() > 1e-6 * (1.0 + c.rib_height_mm) {
                                c.misdirected += 1;
                            }
                            if interrupted_side && idx >= 3 {
                                // The excursion's centre on the wall is halfway between where it
                                // left (three points back) and where it returns (here); the layer
                                // spans [s − h, s] along T from a crossing.
                                let centre = 0.5 * (p.position + path.points[idx - 3].position);
                                let on_line = p.rung.map(|r| slots_at(s, r)).unwrap_or(&[]);
                                let beads = [idx - 3, idx - 2, idx - 1, idx].map(|k| path.points[k].position);
                                if on_line.iter().any(|x| in_slot(centre, p.t, p.h, x.at, x.reach - 1e-6, p.w))
                                    || clearance.too_close(&in_model(beads, p), 1e-6)
                                {
                                    c.excursions_in_slots += 1;
                                }
                            }
                        }
                        continue;
                    }
                    let (Some(r), Some(j)) = (p.rung, line(s, p)) else { continue };
                    if idx == 0 || idx + 1 == len {
                        below[j] = Below::Nothing;
                        continue;
                    }
                    // A rib-line point without an excursion: excused only in a slot.
                    // (The path's neighbours of `p` may be the ends of excursions now, which
                    // turns the would-be excursion by a little: hence the slack.)
                    let excused = interrupted_side
                        && (slots_at(s, r).iter().any(|x| in_slot(p.position, p.t, p.h, x.at, x.reach + 1e-6, p.w))
                            || clearance
                                .too_close(&in_model(excursion(&path.points, idx, depth, -o.signum()), p), -0.05));
                    let would = excursion(&path.points, idx, depth, -o.signum());
                    if excused {
                        c.interrupted += 1;
                        below[j] = Below::Slot;
                    } else if !stands(below[j], &would, p.t, p.h, p.w, first_layer) {
                        c.not_started += 1;
                        below[j] = Below::Nothing;
                    } else {
                        c.missing_excursions += 1;
                        below[j] = Below::Nothing;
                    }
                }
            }
            c
        })
        .collect()
}
