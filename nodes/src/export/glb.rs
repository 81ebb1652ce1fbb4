//! Binary glTF 2.0 (`.glb`) for viewing pieces in a browser (three.js, Babylon, the Khronos
//! sample viewer) or Blender.
//!
//! **Per piece** (`<piece>.glb`, the piece in its print frame): node `<piece> wall` with the
//! offset wall as one `TRIANGLES` primitive (each quad split along `a–c`; `POSITION`, smooth
//! `NORMAL`, `indices`), and node `<piece> paths` with one `LINE_STRIP` primitive (mode 3) per
//! path in print order (support first; transitions between paths are not drawn): `POSITION`,
//! `COLOR_0` (layer height on a blue → red ramp over 1–3 mm, linear RGB) and the custom
//! attribute `_LAYER_HEIGHT` (FLOAT, metres; custom attributes start with `_`, glTF §3.7.2.1).
//! Wall paths and support paths have their own materials. **Assembly** (`assembly.glb`): every
//! piece's wall back in model coordinates (a node per piece, a material per side) and the screw
//! points as one `POINTS` primitive.
//!
//! Units are metres and +Y is up (glTF §3.4): a point `(x, y, z)` in mm with +z up becomes
//! `(x, z, −y) / 1000` (a rotation, so handedness and face winding are kept).
//!
//! **Why our own writer.** The layout needed is small: one buffer, one tightly packed buffer
//! view per accessor (4-byte aligned), float32 attributes and uint32 indices, a JSON chunk
//! padded with spaces and a BIN chunk padded with zeros (glTF §4.4). About a hundred lines with
//! `serde_json` do it with no new dependency in the library; the `gltf` crate (a reader, used
//! as a dev-dependency) validates what is written in the tests. This module does not write
//! textures, animations or extensions.

use glam::DVec3;
use serde_json::{json, Value};

use crate::fab::view::ramp;
use crate::fab::{FabricatedPieces, PathKind, Piece};
use crate::mesh::Family;
use crate::render::palette;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
/// Primitive modes.
pub const POINTS: u32 = 0;
pub const LINE_STRIP: u32 = 3;
pub const TRIANGLES: u32 = 4;

/// Print frame (mm, +z up) → glTF (m, +Y up).
pub fn to_gltf(p: DVec3) -> [f32; 3] {
    [(p.x / 1000.0) as f32, (p.z / 1000.0) as f32, (-p.y / 1000.0) as f32]
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f64 / 255.0;
    let l = if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) };
    l as f32
}

fn linear_rgb(c: [u8; 4]) -> [f32; 3] {
    [srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2])]
}

/// Collects buffer views, accessors, meshes, nodes and materials into one GLB.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    nodes: Vec<Value>,
    materials: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}));
        self.views.len() - 1
    }

    fn vec3(&mut self, data: &[[f32; 3]], bounds: bool) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.iter().flat_map(|x| x.to_le_bytes())).collect();
        let view = self.view(&bytes, ARRAY_BUFFER);
        let mut acc = json!({"bufferView": view, "componentType": FLOAT, "count": data.len(), "type": "VEC3"});
        if bounds {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for v in data {
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    fn scalar(&mut self, data: &[f32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, ARRAY_BUFFER);
        let lo = data.iter().cloned().fold(f32::INFINITY, f32::min);
        let hi = data.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
        self.accessors.push(json!({
            "bufferView": view, "componentType": FLOAT, "count": data.len(), "type": "SCALAR",
            "min": [lo], "max": [hi],
        }));
        self.accessors.len() - 1
    }

    fn indices(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, ELEMENT_ARRAY_BUFFER);
        self.accessors.push(json!({
            "bufferView": view, "componentType": UNSIGNED_INT, "count": data.len(), "type": "SCALAR",
        }));
        self.accessors.len() - 1
    }

    fn material(&mut self, name: &str, color: [u8; 4], double_sided: bool) -> usize {
        let [r, g, b] = linear_rgb(color);
        self.materials.push(json!({
            "name": name,
            "pbrMetallicRoughness": {"baseColorFactor": [r, g, b, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8},
            "doubleSided": double_sided,
        }));
        self.materials.len() - 1
    }

    fn node(&mut self, name: &str, primitives: Vec<Value>) -> Option<usize> {
        if primitives.is_empty() {
            return None;
        }
        self.meshes.push(json!({"name": name, "primitives": primitives}));
        self.nodes.push(json!({"name": name, "mesh": self.meshes.len() - 1}));
        Some(self.nodes.len() - 1)
    }

    /// A triangle primitive of quads (positions already in glTF coordinates).
    fn quads(&mut self, positions: &[[f32; 3]], quads: &[[u32; 4]], material: usize) -> Option<Value> {
        if quads.is_empty() {
            return None;
        }
        let tris: Vec<u32> = quads.iter().flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]]).collect();
        // Area-weighted vertex normals.
        let p = |i: u32| DVec3::from_array(positions[i as usize].map(|x| x as f64));
        let mut n = vec![DVec3::ZERO; positions.len()];
        for t in tris.chunks(3) {
            let f = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            for &v in t {
                n[v as usize] += f;
            }
        }
        let normals: Vec<[f32; 3]> =
            n.iter().map(|v| v.try_normalize().unwrap_or(DVec3::Y).to_array().map(|x| x as f32)).collect();
        let pos = self.vec3(positions, true);
        let nor = self.vec3(&normals, false);
        let idx = self.indices(&tris);
        Some(json!({
            "attributes": {"POSITION": pos, "NORMAL": nor},
            "indices": idx,
            "mode": TRIANGLES,
            "material": material,
        }))
    }

    fn finish(self, scene_name: &str) -> Vec<u8> {
        let mut doc = json!({
            "asset": {"version": "2.0", "generator": "shellflow robot export"},
            "scene": 0,
            "scenes": [{"name": scene_name, "nodes": (0..self.nodes.len()).collect::<Vec<_>>()}],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "materials": self.materials,
        });
        let mut bin = self.bin;
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        if !bin.is_empty() {
            doc["accessors"] = Value::Array(self.accessors);
            doc["bufferViews"] = Value::Array(self.views);
            doc["buffers"] = json!([{"byteLength": bin.len()}]);
        }
        let mut text = serde_json::to_vec(&doc).expect("a glTF document serializes");
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let total = 12 + 8 + text.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        if !bin.is_empty() {
            out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&bin);
        }
        out
    }
}

/// Layer heights (mm) drawn from blue to red.
pub const H_RAMP_MM: (f64, f64) = (1.0, 3.0);

fn side_material(b: &mut Builder, side: Family, what: &str) -> usize {
    b.material(&format!("{what} {}", side.name()), palette::family_color(side), true)
}

/// `<piece>.glb` (module docs).
pub fn piece_glb(piece: &Piece, name: &str) -> Vec<u8> {
    let mut b = Builder::default();
    let wall_mat = side_material(&mut b, piece.side, "wall");
    let wall_path_mat = b.material("wall paths", [0xFF, 0xFF, 0xFF, 255], false);
    let support_mat = b.material("support paths", [0x90, 0x90, 0x90, 255], false);
    if let Some(w) = &piece.wall {
        let pos: Vec<[f32; 3]> = w.positions.iter().map(|&p| to_gltf(p)).collect();
        let prims: Vec<Value> = b.quads(&pos, &w.faces, wall_mat).into_iter().collect();
        b.node(&format!("{name} wall"), prims);
    }
    let mut prims = Vec::new();
    for path in &piece.paths {
        if path.points.len() < 2 {
            continue;
        }
        let pos: Vec<[f32; 3]> = path.points.iter().map(|p| to_gltf(p.position)).collect();
        let (lo, hi) = H_RAMP_MM;
        let colors: Vec<[f32; 3]> = path.points.iter().map(|p| linear_rgb(ramp((p.h - lo) / (hi - lo)))).collect();
        let h: Vec<f32> = path.points.iter().map(|p| (p.h / 1000.0) as f32).collect();
        let pa = b.vec3(&pos, true);
        let ca = b.vec3(&colors, false);
        let ha = b.scalar(&h);
        let material = if path.kind == PathKind::Wall { wall_path_mat } else { support_mat };
        prims.push(json!({
            "attributes": {"POSITION": pa, "COLOR_0": ca, "_LAYER_HEIGHT": ha},
            "mode": LINE_STRIP,
            "material": material,
        }));
    }
    b.node(&format!("{name} paths"), prims);
    b.finish(name)
}

/// `assembly.glb` (module docs).
pub fn assembly_glb(stage: &FabricatedPieces, names: &[String]) -> Vec<u8> {
    let mut b = Builder::default();
    let mats = [side_material(&mut b, Family::U, "wall"), side_material(&mut b, Family::V, "wall")];
    let screw_mat = b.material("screws", [0x10, 0x10, 0x10, 255], false);
    for (piece, name) in stage.pieces.iter().zip(names) {
        let Some(w) = &piece.wall else { continue };
        let inv = piece.transform.inverse();
        let pos: Vec<[f32; 3]> = w.positions.iter().map(|&p| to_gltf(inv.apply(p))).collect();
        let prims: Vec<Value> = b.quads(&pos, &w.faces, mats[piece.side.index()]).into_iter().collect();
        b.node(name, prims);
    }
    if !stage.screws.is_empty() {
        let pos: Vec<[f32; 3]> = stage.screws.iter().map(|s| to_gltf(s.position)).collect();
        let pa = b.vec3(&pos, true);
        b.node("screws", vec![json!({"attributes": {"POSITION": pa}, "mode": POINTS, "material": screw_mat})]);
    }
    b.finish("assembly")
}
