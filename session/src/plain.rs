//! A node's output as plain data: numeric arrays (row-major, with their shape), numbers, text,
//! lists and maps, for programs that are not Rust (the Python package turns arrays into numpy
//! arrays, maps into dicts).
//!
//! | output | plain data |
//! |---|---|
//! | `Mesh` | `(vertices (n, 3), faces (m, 4))` |
//! | `Partition` | the mesh, its `edges` (e, 2), and per side `U`, `V`: `face_patch` (m,), `cut_edges`, `patches` (faces, strips, unsupported faces) |
//! | `Paths` … `Pieces` | `pieces`: per piece its per-point arrays (position, `t`, normal, layer height, width, speed, flow, move type, extrudes, path), its paths, wall, frame; `screws`; for `Pieces` the `stats` |
//! | `Export` | `files` (paths in the export folder) and `stats` |
//! | `Number` | a number |
//!
//! Points are in the frame of the stage's pieces (the print frame, plate at z = 0, from
//! `Orient` on; mesh coordinates before), in millimetres; each piece's `to_model` maps them back.
//! Nothing here computes geometry: every number is read off the output.

use shellflow_engine::Value;
use shellflow_nodes::debug::Number;
use shellflow_nodes::fab::{
    FabricatedPieces, OrientedPieces, PathSet, Piece, PieceStage, Shells, SupportedPieces, WallMesh,
};
use shellflow_nodes::kinds::ExportBundle;
use shellflow_nodes::mesh::SdqMesh;
use shellflow_nodes::partition::{Partition, SidePartition};

/// Plain data.
#[derive(Clone, Debug, PartialEq)]
pub enum Plain {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Text(String),
    List(Vec<Plain>),
    Tuple(Vec<Plain>),
    /// Keys in a fixed order.
    Map(Vec<(String, Plain)>),
    /// Row-major numbers of the given shape.
    Floats {
        shape: Vec<usize>,
        data: Vec<f64>,
    },
    Ints {
        shape: Vec<usize>,
        data: Vec<i64>,
    },
    Bools(Vec<bool>),
    Texts(Vec<String>),
}

/// An output without a plain-data form.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "an output of type {type_name} has no plain-data form (Mesh, Partition, Paths … Pieces, Export and Number have)"
)]
pub struct PlainError {
    pub type_name: String,
}

impl Plain {
    fn map(entries: Vec<(&str, Plain)>) -> Plain {
        Plain::Map(entries.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
    }

    fn points(points: impl IntoIterator<Item = [f64; 3]>) -> Plain {
        let data: Vec<f64> = points.into_iter().flatten().collect();
        Plain::Floats { shape: vec![data.len() / 3, 3], data }
    }

    fn floats(values: impl IntoIterator<Item = f64>) -> Plain {
        let data: Vec<f64> = values.into_iter().collect();
        Plain::Floats { shape: vec![data.len()], data }
    }

    fn ints(values: impl IntoIterator<Item = i64>) -> Plain {
        let data: Vec<i64> = values.into_iter().collect();
        Plain::Ints { shape: vec![data.len()], data }
    }

    fn rows<const N: usize>(rows: impl IntoIterator<Item = [u32; N]>) -> Plain {
        let data: Vec<i64> = rows.into_iter().flatten().map(i64::from).collect();
        Plain::Ints { shape: vec![data.len() / N, N], data }
    }

    /// A JSON document as plain data (objects keep their key order).
    pub fn from_json(json: &serde_json::Value) -> Plain {
        match json {
            serde_json::Value::Null => Plain::None,
            serde_json::Value::Bool(b) => Plain::Bool(*b),
            serde_json::Value::Number(n) => match n.as_i64() {
                Some(i) => Plain::Int(i),
                None => Plain::Float(n.as_f64().unwrap_or(f64::NAN)),
            },
            serde_json::Value::String(s) => Plain::Text(s.clone()),
            serde_json::Value::Array(items) => Plain::List(items.iter().map(Plain::from_json).collect()),
            serde_json::Value::Object(entries) => {
                Plain::Map(entries.iter().map(|(k, v)| (k.clone(), Plain::from_json(v))).collect())
            }
        }
    }

    /// A serializable value (stats, reports) as plain data.
    pub fn of_serde(value: &impl serde::Serialize) -> Plain {
        serde_json::to_value(value).map(|json| Plain::from_json(&json)).unwrap_or(Plain::None)
    }

    /// The entry `key` of a map.
    pub fn get(&self, key: &str) -> Option<&Plain> {
        match self {
            Plain::Map(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }
}

/// A node's output as plain data (module docs).
pub fn of_value(value: &Value) -> Result<Plain, PlainError> {
    if let Some(mesh) = value.get::<SdqMesh>() {
        return Ok(mesh_arrays(&mesh.positions, &mesh.faces));
    }
    if let Some(partition) = value.get::<Partition>() {
        return Ok(partition_data(partition));
    }
    if let Some(stage) = value.get::<FabricatedPieces>() {
        let mut data = stage_data(stage);
        if let Plain::Map(entries) = &mut data {
            entries.push(("stats".into(), Plain::of_serde(&shellflow_nodes::stats::stats(stage, "model"))));
        }
        return Ok(data);
    }
    if let Some(stage) = value.get::<SupportedPieces>() {
        return Ok(stage_data(stage));
    }
    if let Some(stage) = value.get::<OrientedPieces>() {
        return Ok(stage_data(stage));
    }
    if let Some(stage) = value.get::<Shells>() {
        return Ok(stage_data(stage));
    }
    if let Some(stage) = value.get::<PathSet>() {
        return Ok(stage_data(stage));
    }
    if let Some(bundle) = value.get::<ExportBundle>() {
        let files = bundle.files.iter().map(|file| Plain::Text(file.path.to_string_lossy().replace('\\', "/")));
        return Ok(Plain::map(vec![
            ("files", Plain::List(files.collect())),
            ("stats", Plain::of_serde(&bundle.stats)),
        ]));
    }
    if let Some(number) = value.get::<Number>() {
        return Ok(Plain::Float(number.0));
    }
    Err(PlainError { type_name: value.type_name().to_string() })
}

fn mesh_arrays(positions: &[glam::DVec3], faces: &[[u32; 4]]) -> Plain {
    Plain::Tuple(vec![Plain::points(positions.iter().map(|p| p.to_array())), Plain::rows(faces.iter().copied())])
}

fn partition_data(partition: &Partition) -> Plain {
    let mesh = &partition.mesh;
    let side = |s: &SidePartition| {
        let patches = s.patches.iter().map(|patch| {
            Plain::map(vec![
                ("faces", Plain::ints(patch.faces.iter().map(|&f| f.into()))),
                (
                    "strips",
                    Plain::List(
                        patch.strips.iter().map(|strip| Plain::ints(strip.faces.iter().map(|&f| f.into()))).collect(),
                    ),
                ),
                ("closed", Plain::Bools(patch.strips.iter().map(|strip| strip.closed).collect())),
                ("unsupported", Plain::ints(patch.unsupported.iter().map(|&f| f.into()))),
            ])
        });
        Plain::map(vec![
            ("face_patch", Plain::ints(s.face_patch.iter().map(|&p| p.into()))),
            ("cut_edges", Plain::ints(s.cut.iter().map(|&e| e.into()))),
            ("patches", Plain::List(patches.collect())),
        ])
    };
    Plain::map(vec![
        ("mesh", mesh_arrays(&mesh.positions, &mesh.faces)),
        ("edges", Plain::rows(mesh.edges.iter().copied())),
        ("U", side(&partition.sides[0])),
        ("V", side(&partition.sides[1])),
        ("shared_edges", Plain::ints(partition.shared_edges.iter().map(|&e| e.into()))),
    ])
}

fn stage_data(stage: &impl PieceStage) -> Plain {
    let screws = stage.screws();
    Plain::map(vec![
        ("pieces", Plain::List(stage.pieces().iter().map(piece_data).collect())),
        (
            "screws",
            Plain::map(vec![
                ("position", Plain::points(screws.iter().map(|s| s.position.to_array()))),
                ("axis", Plain::points(screws.iter().map(|s| s.axis.to_array()))),
                ("pieces", Plain::rows(screws.iter().map(|s| s.pieces))),
            ]),
        ),
    ])
}

fn wall_data(wall: &Option<WallMesh>) -> Plain {
    match wall {
        Some(w) => mesh_arrays(&w.positions, &w.faces),
        None => Plain::None,
    }
}

/// One piece: per-point arrays in print order, its paths (each a run of points), its wall and
/// the motion back to model coordinates.
fn piece_data(piece: &Piece) -> Plain {
    let points: Vec<_> = piece.points().collect();
    let path_of_point = piece.paths.iter().enumerate().flat_map(|(k, p)| std::iter::repeat_n(k as i64, p.points.len()));
    let mut starts = Vec::with_capacity(piece.paths.len());
    let mut start = 0i64;
    for path in &piece.paths {
        starts.push(start);
        start += path.points.len() as i64;
    }
    let kind = |k: shellflow_nodes::fab::PathKind| {
        match k {
            shellflow_nodes::fab::PathKind::Wall => "wall",
            shellflow_nodes::fab::PathKind::Platform => "platform",
            shellflow_nodes::fab::PathKind::Scaffold => "scaffold",
        }
        .to_string()
    };
    let to_model = piece.transform.inverse();
    let r = to_model.rotation.transpose();
    let failed: Vec<Plain> = piece
        .checks
        .problems()
        .into_iter()
        .map(|(check, problem)| Plain::Text(format!("{check}: {problem}")))
        .collect();
    Plain::map(vec![
        ("name", Plain::Text(piece.name())),
        ("side", Plain::Text(piece.side.name().to_string())),
        ("patch", Plain::Int(piece.patch.into())),
        ("position", Plain::points(points.iter().map(|p| p.position.to_array()))),
        ("t", Plain::points(points.iter().map(|p| p.t.to_array()))),
        ("normal", Plain::points(points.iter().map(|p| p.normal.to_array()))),
        ("layer_height", Plain::floats(points.iter().map(|p| p.h))),
        ("width", Plain::floats(points.iter().map(|p| p.w))),
        ("speed", Plain::floats(points.iter().map(|p| p.speed))),
        ("flow", Plain::floats(points.iter().map(|p| p.flow))),
        ("move_type", Plain::Texts(points.iter().map(|p| p.segment.name().to_string()).collect())),
        ("extrudes", Plain::Bools(points.iter().map(|p| p.segment.extrudes()).collect())),
        ("path", Plain::ints(path_of_point)),
        (
            "paths",
            Plain::map(vec![
                ("start", Plain::ints(starts)),
                ("kind", Plain::Texts(piece.paths.iter().map(|p| kind(p.kind)).collect())),
                ("strip", Plain::ints(piece.paths.iter().map(|p| p.strip.map_or(-1, i64::from)))),
                ("layer", Plain::ints(piece.paths.iter().map(|p| p.layer.into()))),
                ("closed", Plain::Bools(piece.paths.iter().map(|p| p.closed).collect())),
            ]),
        ),
        ("wall", wall_data(&piece.wall)),
        (
            "to_model",
            Plain::map(vec![
                (
                    "rotation",
                    Plain::Floats {
                        shape: vec![3, 3],
                        data: [r.x_axis, r.y_axis, r.z_axis].iter().flat_map(|row| row.to_array()).collect(),
                    },
                ),
                ("translation", Plain::floats(to_model.translation.to_array())),
            ]),
        ),
        ("up", Plain::floats(piece.up.to_array())),
        ("print_time_s", Plain::Float(piece.summary.total().time_s)),
        ("support_share", Plain::Float(piece.summary.support_share())),
        ("failed_checks", Plain::List(failed)),
    ])
}
