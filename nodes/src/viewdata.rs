//! The browser viewer's data: one node's output as a layered scene the page draws
//! (`shellflow.scene/1`, JSON), so the page never has to understand the stages' own types.
//!
//! A scene has up to three layers, each present when the output has it:
//! - `mesh`: the SDQ mesh (quads), its U and V edges (the strips' sides each side's paths run
//!   along) and its singular vertices;
//! - `partition`: per side, each face's patch, the cut edges and the edges cut on both sides
//!   (D2 overlaps), the unsupported faces;
//! - `pieces`: per piece its wall (quads), its print paths with each point's layer height, flow
//!   and move type (wall, rib, support, …), its screw points, its summary row and what its checks
//!   found, in the piece's print frame, with the matrix that puts it back on the mesh.
//!
//! Coordinates are millimetres in the frame they are stored in (z up), as flat `f32` arrays
//! rounded to a micrometre; indices are `u32`. A scene is encoded either as plain JSON
//! ([`encode_json`], for tools and tests) or packed ([`encode_packed`], what the page loads): the
//! same JSON with every numeric array replaced by `{"$buffer": "f32" | "u32" | "u8", "offset",
//! "count"}` into a binary block of little-endian values after it — about half
//! the size, and read by the browser as typed arrays without parsing a number. Colours come from [`crate::render::palette`], so
//! the page and the PNG snapshots agree. A scene whose paths exceed [`MAX_PATH_POINTS`] keeps
//! every k-th wall path and says so in `decimated`.
//!
//! It does not render and does not serve anything: that is the page's and the server's job.

use glam::DVec3;
use serde::Serialize;
use shellflow_engine::Value;

use crate::export::piece_name;
use crate::fab::summary::{fab_summary, PieceRow};
use crate::fab::{
    FabricatedPieces, OrientedPieces, PathKind, PathSet, Piece, PieceStage, PrintPath, SegmentType, Shells,
    SupportedPieces,
};
use crate::mesh::{Family, SdqMesh};
use crate::partition::Partition;
use crate::render::palette;

pub const SCENE_FORMAT: &str = "shellflow.scene/1";

/// More path points than this in one scene and only every k-th wall path is kept.
pub const MAX_PATH_POINTS: usize = 1_500_000;

/// A node output as the page's scene.
#[derive(Clone, Debug, Serialize)]
pub struct SceneData {
    pub format: &'static str,
    /// The output's data type (`Mesh`, `Partition`, `Paths`, …, `Pieces`).
    pub data_type: &'static str,
    /// The stage's bounding box in mesh coordinates, `[min, max]`.
    pub bbox: [[f32; 3]; 2],
    pub palette: Palette,
    pub mesh: MeshLayer,
    pub partition: Option<PartitionLayer>,
    pub pieces: Vec<PieceLayer>,
    /// Screw points of the whole assembly, mesh coordinates (after `Ribs`).
    #[serde(serialize_with = "packed::f32s")]
    pub screws: Vec<f32>,
    /// Ranges of the path attributes over every wall and rib point, for the colour ramps.
    pub ranges: Ranges,
    pub decimated: Option<Decimation>,
}

/// The colours the PNG renderer uses, as CSS hex strings.
#[derive(Clone, Debug, Serialize)]
pub struct Palette {
    pub u: String,
    pub v: String,
    pub cut: String,
    pub surface: String,
    pub edge: String,
    /// Patch `i` takes `patches[i % patches.len()]`.
    pub patches: Vec<String>,
    /// By valence: "2", "6", "8", "other".
    pub singularities: [(String, String); 4],
}

#[derive(Clone, Debug, Serialize)]
pub struct MeshLayer {
    #[serde(serialize_with = "packed::f32s")]
    pub positions: Vec<f32>,
    #[serde(serialize_with = "packed::u32s")]
    pub quads: Vec<u32>,
    /// Vertex pairs of the edges of each family.
    #[serde(serialize_with = "packed::u32s")]
    pub edges_u: Vec<u32>,
    #[serde(serialize_with = "packed::u32s")]
    pub edges_v: Vec<u32>,
    pub singularities: Vec<SingularityMark>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SingularityMark {
    pub vertex: u32,
    pub valence: u32,
    pub position: [f32; 3],
}

#[derive(Clone, Debug, Serialize)]
pub struct PartitionLayer {
    /// Side U, then side V.
    pub sides: Vec<SideLayer>,
    pub d2_overlaps: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct SideLayer {
    pub family: &'static str,
    pub patches: usize,
    /// Per face of the mesh, its patch.
    #[serde(serialize_with = "packed::u32s")]
    pub face_patch: Vec<u32>,
    /// Vertex pairs of the edges cut on this side only.
    #[serde(serialize_with = "packed::u32s")]
    pub cut: Vec<u32>,
    /// Vertex pairs of the edges cut on this side that the other side cuts too.
    #[serde(serialize_with = "packed::u32s")]
    pub shared: Vec<u32>,
    #[serde(serialize_with = "packed::u32s")]
    pub unsupported_faces: Vec<u32>,
}

#[derive(Clone, Debug, Serialize)]
pub struct PieceLayer {
    /// `U00`, `V01`, …: the names of the export.
    pub name: String,
    pub side: &'static str,
    pub patch: u32,
    /// Column-major 4×4 matrix from the piece's frame back to mesh coordinates.
    pub to_mesh: [f32; 16],
    /// Whether the piece stands in a print frame (after `Orient`), with the plate at z = 0.
    pub on_plate: bool,
    pub wall: Option<WallLayer>,
    pub paths: Vec<PathLayer>,
    /// Its screw points, in its frame.
    #[serde(serialize_with = "packed::f32s")]
    pub screws: Vec<f32>,
    pub row: PieceRow,
    /// Each failed check, `stage: what`; empty when every check stored on it holds.
    pub failures: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct WallLayer {
    #[serde(serialize_with = "packed::f32s")]
    pub positions: Vec<f32>,
    #[serde(serialize_with = "packed::u32s")]
    pub quads: Vec<u32>,
}

#[derive(Clone, Debug, Serialize)]
pub struct PathLayer {
    /// `wall`, `platform` or `scaffold`.
    pub kind: &'static str,
    /// For wall paths, the index of the piece's strip in print order.
    pub strip: Option<u32>,
    /// The layer within its strip (walls) or within the platform or scaffolding (1 = lowest).
    pub layer: u32,
    pub closed: bool,
    #[serde(serialize_with = "packed::f32s")]
    pub points: Vec<f32>,
    /// Per point, the layer height (mm) and the flow (mm³/s) of the move ending there.
    #[serde(serialize_with = "packed::f32s")]
    pub h: Vec<f32>,
    #[serde(serialize_with = "packed::f32s")]
    pub flow: Vec<f32>,
    /// Per point, the move ending there: the index of its [`SegmentType`] in
    /// [`SegmentType::ALL`] (`segment_names` lists them).
    #[serde(serialize_with = "packed::u8s")]
    pub segment: Vec<u8>,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Ranges {
    pub h: [f32; 2],
    pub flow: [f32; 2],
    pub segment_names: Vec<&'static str>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Decimation {
    /// Every `wall_path_stride`-th wall path is in the scene.
    pub wall_path_stride: usize,
    pub path_points: usize,
}

/// The scene of `value`, or `None` when its type is not one the viewer draws.
pub fn scene_of(value: &Value) -> Option<SceneData> {
    scene_within(value, MAX_PATH_POINTS)
}

/// [`scene_of`] keeping at most about `max_path_points` path points (every k-th wall path).
pub fn scene_within(value: &Value, max_path_points: usize) -> Option<SceneData> {
    if let Some(mesh) = value.get::<SdqMesh>() {
        return Some(scene(value.type_name(), mesh, None, None, max_path_points));
    }
    if let Some(p) = value.get::<Partition>() {
        return Some(scene(value.type_name(), &p.mesh, Some(p), None, max_path_points));
    }
    let stage = |s: &dyn StageView, mesh: &SdqMesh| scene(value.type_name(), mesh, None, Some(s), max_path_points);
    value
        .get::<FabricatedPieces>()
        .map(|s| stage(s, s.mesh()))
        .or_else(|| value.get::<SupportedPieces>().map(|s| stage(s, s.mesh())))
        .or_else(|| value.get::<OrientedPieces>().map(|s| stage(s, s.mesh())))
        .or_else(|| value.get::<Shells>().map(|s| stage(s, s.mesh())))
        .or_else(|| value.get::<PathSet>().map(|s| stage(s, s.mesh())))
}

/// Whether the viewer draws values of the data type named `type_name`.
pub fn is_viewable(type_name: &str) -> bool {
    matches!(type_name, "Mesh" | "Partition" | "Paths" | "Shells" | "OrientedPieces" | "SupportedPieces" | "Pieces")
}

/// The piece stages, object-safe, for building one scene function.
trait StageView {
    fn stage_pieces(&self) -> &[Piece];
    fn stage_screws(&self) -> Vec<DVec3>;
    fn rows(&self) -> Vec<PieceRow>;
    fn failures(&self) -> Vec<(usize, String)>;
}

impl<S: PieceStage> StageView for S {
    fn stage_pieces(&self) -> &[Piece] {
        self.pieces()
    }
    fn stage_screws(&self) -> Vec<DVec3> {
        self.screws().iter().map(|s| s.position).collect()
    }
    fn rows(&self) -> Vec<PieceRow> {
        fab_summary(self).rows
    }
    fn failures(&self) -> Vec<(usize, String)> {
        crate::fab::checks::failures(self)
    }
}

fn hex([r, g, b, _]: [u8; 4]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

fn palette() -> Palette {
    Palette {
        u: hex(palette::family_color(Family::U)),
        v: hex(palette::family_color(Family::V)),
        cut: hex(palette::CUT),
        surface: hex(palette::SURFACE),
        edge: hex(palette::EDGE),
        patches: (0..palette::PATCH_COLORS * 3).map(|i| hex(palette::patch_color(i))).collect(),
        singularities: [
            ("2".into(), hex(palette::singularity_color(2))),
            ("6".into(), hex(palette::singularity_color(6))),
            ("8".into(), hex(palette::singularity_color(8))),
            ("other".into(), hex(palette::singularity_color(0))),
        ],
    }
}

/// A coordinate rounded to a micrometre, as `f32` (short in JSON, exact enough to look at).
fn coord(x: f64) -> f32 {
    if x.is_finite() {
        ((x * 1000.0).round() / 1000.0) as f32
    } else {
        0.0
    }
}

fn push_point(out: &mut Vec<f32>, p: DVec3) {
    out.extend([coord(p.x), coord(p.y), coord(p.z)]);
}

fn flat(points: impl IntoIterator<Item = DVec3>) -> Vec<f32> {
    let mut out = Vec::new();
    for p in points {
        push_point(&mut out, p);
    }
    out
}

fn mesh_layer(mesh: &SdqMesh) -> MeshLayer {
    let mut edges = [Vec::new(), Vec::new()];
    for (e, pair) in mesh.edges.iter().enumerate() {
        edges[mesh.edge_family[e].index()].extend_from_slice(pair);
    }
    let [edges_u, edges_v] = edges;
    MeshLayer {
        positions: flat(mesh.positions.iter().copied()),
        quads: mesh.faces.iter().flatten().copied().collect(),
        edges_u,
        edges_v,
        singularities: mesh
            .singularities
            .iter()
            .map(|s| {
                let p = mesh.positions[s.vertex as usize];
                SingularityMark { vertex: s.vertex, valence: s.valence, position: [coord(p.x), coord(p.y), coord(p.z)] }
            })
            .collect(),
    }
}

/// Splits each side's cut edges (sorted ids) into those cut on that side only and those cut on
/// both sides, as vertex pairs.
fn cut_pairs(mesh: &SdqMesh, cuts: [&[u32]; 2]) -> [(Vec<u32>, Vec<u32>); 2] {
    [0, 1].map(|s| {
        let (mut only, mut both) = (Vec::new(), Vec::new());
        for &e in cuts[s] {
            let pair = mesh.edges[e as usize];
            if cuts[1 - s].binary_search(&e).is_ok() {
                both.extend_from_slice(&pair);
            } else {
                only.extend_from_slice(&pair);
            }
        }
        (only, both)
    })
}

fn partition_layer(p: &Partition) -> PartitionLayer {
    let mesh = &*p.mesh;
    let pairs = cut_pairs(mesh, [&p.sides[0].cut, &p.sides[1].cut]);
    let sides = Family::BOTH
        .iter()
        .zip(pairs)
        .map(|(&family, (cut, shared))| {
            let side = p.side(family);
            SideLayer {
                family: family.name(),
                patches: side.patches.len(),
                face_patch: side.face_patch.clone(),
                cut,
                shared,
                unsupported_faces: side.patches.iter().flat_map(|patch| patch.unsupported.iter().copied()).collect(),
            }
        })
        .collect();
    PartitionLayer { sides, d2_overlaps: p.d2_overlaps.len() }
}

/// The partition the pieces of a fabrication stage came from, read back from the pieces: a
/// face's patch is the patch of the piece of that side holding it, an interior edge is cut on a
/// side when its two faces lie in different pieces of that side (or one of them in none).
fn derived_partition_layer(mesh: &SdqMesh, pieces: &[Piece]) -> PartitionLayer {
    const NONE: u32 = u32::MAX;
    let mut face_patch = [vec![NONE; mesh.num_faces()], vec![NONE; mesh.num_faces()]];
    let mut patches = [0usize; 2];
    for piece in pieces {
        let s = piece.side.index();
        patches[s] = patches[s].max(piece.patch as usize + 1);
        for &f in &piece.faces {
            face_patch[s][f as usize] = piece.patch;
        }
    }
    let cuts: [Vec<u32>; 2] = [0, 1].map(|s| {
        (0..mesh.num_edges() as u32)
            .filter(|&e| match mesh.edge_half_edges(e) {
                (a, Some(b)) => face_patch[s][mesh.face(a) as usize] != face_patch[s][mesh.face(b) as usize],
                _ => false,
            })
            .collect()
    });
    let pairs = cut_pairs(mesh, [&cuts[0], &cuts[1]]);
    let sides = Family::BOTH
        .iter()
        .zip(pairs)
        .zip(face_patch)
        .map(|((&family, (cut, shared)), face_patch)| SideLayer {
            family: family.name(),
            patches: patches[family.index()],
            face_patch,
            cut,
            shared,
            unsupported_faces: Vec::new(),
        })
        .collect();
    PartitionLayer { sides, d2_overlaps: 0 }
}

fn matrix(piece: &Piece) -> [f32; 16] {
    let inv = piece.transform.inverse();
    let (c, t) = (inv.rotation, inv.translation);
    let m = |x: f64| x as f32;
    [
        m(c.x_axis.x),
        m(c.x_axis.y),
        m(c.x_axis.z),
        0.0,
        m(c.y_axis.x),
        m(c.y_axis.y),
        m(c.y_axis.z),
        0.0,
        m(c.z_axis.x),
        m(c.z_axis.y),
        m(c.z_axis.z),
        0.0,
        m(t.x),
        m(t.y),
        m(t.z),
        1.0,
    ]
}

fn path_layer(path: &PrintPath, ranges: &mut Extremes) -> PathLayer {
    let points = &path.points;
    let mut layer = PathLayer {
        kind: match path.kind {
            PathKind::Wall => "wall",
            PathKind::Platform => "platform",
            PathKind::Scaffold => "scaffold",
        },
        strip: path.strip,
        layer: path.layer,
        closed: path.closed,
        points: Vec::with_capacity(points.len() * 3),
        h: Vec::with_capacity(points.len()),
        flow: Vec::with_capacity(points.len()),
        segment: Vec::with_capacity(points.len()),
    };
    for q in points {
        push_point(&mut layer.points, q.position);
        layer.h.push(q.h as f32);
        layer.flow.push(q.flow as f32);
        layer.segment.push(q.segment.index() as u8);
        if matches!(q.segment, SegmentType::Wall | SegmentType::Rib) {
            ranges.add(q.h, q.flow);
        }
    }
    layer
}

/// Running minima and maxima of layer height and flow.
struct Extremes {
    h: [f64; 2],
    flow: [f64; 2],
}

impl Extremes {
    fn new() -> Self {
        Extremes { h: [f64::INFINITY, f64::NEG_INFINITY], flow: [f64::INFINITY, f64::NEG_INFINITY] }
    }
    fn add(&mut self, h: f64, flow: f64) {
        if h.is_finite() {
            self.h = [self.h[0].min(h), self.h[1].max(h)];
        }
        if flow.is_finite() {
            self.flow = [self.flow[0].min(flow), self.flow[1].max(flow)];
        }
    }
    fn ranges(&self) -> Ranges {
        let r = |[lo, hi]: [f64; 2]| if lo <= hi { [lo as f32, hi as f32] } else { [0.0, 0.0] };
        Ranges { h: r(self.h), flow: r(self.flow), segment_names: SegmentType::ALL.iter().map(|s| s.name()).collect() }
    }
}

fn piece_layers(
    stage: &dyn StageView,
    ranges: &mut Extremes,
    max_path_points: usize,
) -> (Vec<PieceLayer>, Option<Decimation>) {
    let pieces = stage.stage_pieces();
    let total: usize = pieces.iter().flat_map(|p| &p.paths).map(|p| p.points.len()).sum();
    let stride = total.div_ceil(max_path_points.max(1)).max(1);
    let rows = stage.rows();
    let mut failures: Vec<Vec<String>> = vec![Vec::new(); pieces.len()];
    for (i, what) in stage.failures() {
        failures[i].push(what);
    }
    let screws = stage.stage_screws();
    let layers = pieces
        .iter()
        .enumerate()
        .map(|(i, piece)| {
            let mut wall_index = 0usize;
            let paths = piece
                .paths
                .iter()
                .filter(|path| {
                    if path.kind != PathKind::Wall {
                        return true;
                    }
                    wall_index += 1;
                    (wall_index - 1).is_multiple_of(stride)
                })
                .map(|path| path_layer(path, ranges))
                .collect();
            PieceLayer {
                name: piece_name(piece),
                side: piece.side.name(),
                patch: piece.patch,
                to_mesh: matrix(piece),
                on_plate: piece.checks.orient.is_some(),
                wall: piece.wall.as_ref().map(|w| WallLayer {
                    positions: flat(w.positions.iter().copied()),
                    quads: w.faces.iter().flatten().copied().collect(),
                }),
                paths,
                screws: flat(
                    piece.screws.iter().filter_map(|&s| screws.get(s as usize)).map(|&p| piece.transform.apply(p)),
                ),
                row: rows[i].clone(),
                failures: std::mem::take(&mut failures[i]),
            }
        })
        .collect();
    let decimated = (stride > 1).then_some(Decimation { wall_path_stride: stride, path_points: total });
    (layers, decimated)
}

fn scene(
    data_type: &'static str,
    mesh: &SdqMesh,
    partition: Option<&Partition>,
    stage: Option<&dyn StageView>,
    max_path_points: usize,
) -> SceneData {
    let (lo, hi) = mesh.bbox();
    let mut ranges = Extremes::new();
    let (pieces, decimated) = match stage {
        Some(stage) => piece_layers(stage, &mut ranges, max_path_points),
        None => (Vec::new(), None),
    };
    SceneData {
        format: SCENE_FORMAT,
        data_type,
        bbox: [[coord(lo.x), coord(lo.y), coord(lo.z)], [coord(hi.x), coord(hi.y), coord(hi.z)]],
        palette: palette(),
        mesh: mesh_layer(mesh),
        partition: match (partition, stage) {
            (Some(p), _) => Some(partition_layer(p)),
            (None, Some(stage)) => Some(derived_partition_layer(mesh, stage.stage_pieces())),
            (None, None) => None,
        },
        pieces,
        screws: stage.map(|s| flat(s.stage_screws())).unwrap_or_default(),
        ranges: ranges.ranges(),
        decimated,
    }
}

/// The scene as JSON.
pub fn encode_json(scene: &SceneData) -> Vec<u8> {
    serde_json::to_vec(scene).expect("a scene always encodes")
}

/// The scene packed: a little-endian `u32` with the header's length, the JSON header (numeric
/// arrays replaced by references), zero padding to a multiple of 4 bytes, then the arrays'
/// values, each starting at a multiple of 4 bytes from there.
pub fn encode_packed(scene: &SceneData) -> Vec<u8> {
    let (header, binary) = packed::with_buffer(|| serde_json::to_vec(scene).expect("a scene always encodes"));
    let mut out = Vec::with_capacity(8 + header.len() + binary.len());
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(&header);
    out.resize(out.len().next_multiple_of(4), 0);
    out.extend_from_slice(&binary);
    out
}

/// The `serialize_with` functions of the numeric arrays: a plain sequence, or while
/// [`packed::with_buffer`] runs, a reference into its binary block.
mod packed {
    use std::cell::RefCell;

    use serde::{Serialize, Serializer};

    thread_local! {
        static BUFFER: RefCell<Option<Vec<u8>>> = const { RefCell::new(None) };
    }

    /// Runs `encode` with arrays going to a binary block; its result and the block.
    pub fn with_buffer<T>(encode: impl FnOnce() -> T) -> (T, Vec<u8>) {
        BUFFER.with(|b| *b.borrow_mut() = Some(Vec::new()));
        let out = encode();
        let binary = BUFFER.with(|b| b.borrow_mut().take()).unwrap_or_default();
        (out, binary)
    }

    #[derive(Serialize)]
    struct Reference {
        #[serde(rename = "$buffer")]
        kind: &'static str,
        offset: usize,
        count: usize,
    }

    fn array<T: Serialize, S: Serializer, const N: usize>(
        values: &[T],
        kind: &'static str,
        bytes: impl Fn(&T) -> [u8; N],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        let offset = BUFFER.with(|b| {
            b.borrow_mut().as_mut().map(|buffer| {
                buffer.resize(buffer.len().next_multiple_of(4), 0);
                let offset = buffer.len();
                buffer.reserve(values.len() * N);
                for v in values {
                    buffer.extend_from_slice(&bytes(v));
                }
                offset
            })
        });
        match offset {
            Some(offset) => Reference { kind, offset, count: values.len() }.serialize(s),
            None => values.serialize(s),
        }
    }

    pub fn f32s<S: Serializer>(values: &[f32], s: S) -> Result<S::Ok, S::Error> {
        array(values, "f32", |v| v.to_le_bytes(), s)
    }

    /// In the narrowest of `u8`, `u16`, `u32` that holds every value (patch numbers and small
    /// meshes' indices are short).
    pub fn u32s<S: Serializer>(values: &[u32], s: S) -> Result<S::Ok, S::Error> {
        match values.iter().max().copied().unwrap_or(0) {
            0..=0xFF => array(values, "u8", |&v| [v as u8], s),
            0x100..=0xFFFF => array(values, "u16", |&v| (v as u16).to_le_bytes(), s),
            _ => array(values, "u32", |v| v.to_le_bytes(), s),
        }
    }

    pub fn u8s<S: Serializer>(values: &[u8], s: S) -> Result<S::Ok, S::Error> {
        array(values, "u8", |v| [*v], s)
    }
}
