//! An outside measurement of a shellflow export folder: is every piece printable?
//!
//! It reads only the files a fabricator takes to the robot — `manifest.json`, every piece's
//! compas_slicer print points and URScript programs, its OBJ walls, `assembly.json` — and measures
//! them with geometry of its own. It uses nothing of `shellflow-nodes`: the code that made the
//! files is not the code that judges them. Everything is in the pieces' print frames (mm, build
//! plate at z = 0) unless a measure assembles the model (then `print_to_model` of the manifest).
//!
//! Beads: the move ending at a print point lays a bead whose top runs along the nozzle's path
//! (the print points) and whose centre line lies half its layer height below, `p − h/2·T`.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{DMat3, DVec3};
use serde_json::Value;

// ------------------------------------------------------------------------------------------------
// Reading

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seg {
    Start,
    Wall,
    Rib,
    Transition,
    Platform,
    Scaffold,
    SupportTransition,
    Other,
}

impl Seg {
    fn parse(s: &str) -> Seg {
        match s {
            "start" => Seg::Start,
            "wall" => Seg::Wall,
            "rib" => Seg::Rib,
            "transition" => Seg::Transition,
            "platform" => Seg::Platform,
            "scaffold" => Seg::Scaffold,
            "support_transition" => Seg::SupportTransition,
            _ => Seg::Other,
        }
    }
    pub fn is_wall(self) -> bool {
        matches!(self, Seg::Wall | Seg::Rib)
    }
    pub fn is_support(self) -> bool {
        matches!(self, Seg::Platform | Seg::Scaffold)
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub pos: DVec3,
    pub t: DVec3,
    pub h: f64,
    pub w: f64,
    pub speed: f64,
    pub seg: Seg,
    pub extrudes: bool,
    pub path: u32,
    pub strip: Option<u32>,
    pub layer: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveKind {
    MoveJ,
    MoveL,
    MoveP,
}

/// One programmed move, in the print frame (mm): where the tool centre point goes, its frame,
/// speed (mm/s), blend radius (mm) and the extruder's analog value while it runs.
#[derive(Clone, Copy, Debug)]
pub struct Move {
    pub kind: MoveKind,
    pub pos: DVec3,
    pub rot: DMat3,
    pub speed: f64,
    pub blend: f64,
    pub flow: f64,
}

pub struct Piece {
    pub name: String,
    pub side: String,
    pub points: Vec<Point>,
    pub moves: Vec<Move>,
    pub to_model: (DMat3, DVec3),
    /// The wall surface as triangles, print frame.
    pub wall: Vec<[DVec3; 3]>,
}

impl Piece {
    pub fn model(&self, p: DVec3) -> DVec3 {
        self.to_model.0 * p + self.to_model.1
    }
    pub fn model_vec(&self, v: DVec3) -> DVec3 {
        self.to_model.0 * v
    }
}

pub struct Export {
    pub folder: PathBuf,
    pub manifest: Value,
    pub assembly: Option<Value>,
    pub pieces: Vec<Piece>,
}

fn v3(v: &Value) -> DVec3 {
    DVec3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

pub fn rotation_of(rv: DVec3) -> DMat3 {
    let th = rv.length();
    if th < 1e-300 {
        DMat3::IDENTITY
    } else {
        DMat3::from_axis_angle(rv / th, th)
    }
}

/// The angle of the rotation taking frame `a` to frame `b`, degrees.
pub fn turn_deg(a: &DMat3, b: &DMat3) -> f64 {
    let m = a.transpose() * *b;
    let c = ((m.x_axis.x + m.y_axis.y + m.z_axis.z - 1.0) / 2.0).clamp(-1.0, 1.0);
    c.acos().to_degrees()
}

/// A print point's T: towards it from the point a layer height below it (`closest_support_pt`),
/// or, where that is the point itself, the tool's `up_vector` (which leans away from T where
/// the tool body keeps off the print, by `attributes.lean_deg`).
fn print_direction(p: &Value) -> DVec3 {
    let up = v3(&p["up_vector"]).normalize();
    let below = v3(&p["closest_support_pt"]);
    (v3(&p["pt"]) - below).try_normalize().unwrap_or(up)
}

fn read_printpoints(path: &Path) -> Vec<Point> {
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let map = doc.as_object().unwrap();
    let mut out: Vec<(usize, Point)> = map
        .iter()
        .map(|(k, p)| {
            let a = &p["attributes"];
            (
                k.parse().unwrap(),
                Point {
                    pos: v3(&p["pt"]),
                    t: print_direction(p),
                    h: p["layer_height"].as_f64().unwrap(),
                    w: a["width"].as_f64().unwrap(),
                    speed: p["velocity"].as_f64().unwrap(),
                    seg: Seg::parse(a["segment_type"].as_str().unwrap()),
                    extrudes: a["extrudes"].as_bool().unwrap(),
                    path: a["path"].as_u64().unwrap() as u32,
                    strip: a["strip"].as_u64().map(|s| s as u32),
                    layer: a["layer"].as_u64().unwrap() as u32,
                },
            )
        })
        .collect();
    out.sort_by_key(|x| x.0);
    out.into_iter().map(|x| x.1).collect()
}

fn numbers(text: &str) -> Vec<f64> {
    text.split(',').map(|x| x.trim().parse::<f64>().unwrap()).collect()
}

/// The moves of a URScript program, in the print frame given the plate's placement.
fn read_script(path: &Path, plate: (DMat3, DVec3)) -> Vec<Move> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut flow = 0.0;
    let mut out = Vec::new();
    let inv = plate.0.transpose();
    for line in text.lines() {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("set_standard_analog_out(") {
            let args = numbers(rest.trim_end_matches(')'));
            flow = args[1];
            continue;
        }
        let kind = if line.starts_with("movep(") {
            MoveKind::MoveP
        } else if line.starts_with("movel(") {
            MoveKind::MoveL
        } else if line.starts_with("movej(") {
            MoveKind::MoveJ
        } else {
            continue;
        };
        let open = line.find("p[").unwrap() + 2;
        let close = line[open..].find(']').unwrap() + open;
        let pose = numbers(&line[open..close]);
        let mut speed = 0.0;
        let mut blend = 0.0;
        for kv in line[close + 1..].trim_end_matches(')').split(',') {
            let kv = kv.trim();
            if let Some(v) = kv.strip_prefix("v=") {
                speed = v.parse::<f64>().unwrap() * 1000.0;
            } else if let Some(r) = kv.strip_prefix("r=") {
                blend = r.parse::<f64>().unwrap() * 1000.0;
            }
        }
        let base_pos = DVec3::new(pose[0], pose[1], pose[2]);
        let base_rot = rotation_of(DVec3::new(pose[3], pose[4], pose[5]));
        out.push(Move { kind, pos: inv * (base_pos - plate.1) * 1000.0, rot: inv * base_rot, speed, blend, flow });
    }
    out
}

/// The triangles of the OBJ object `name` (its quads split along a diagonal).
fn read_obj(path: &Path, name: &str) -> Vec<[DVec3; 3]> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut verts = Vec::new();
    let mut current = String::new();
    let mut tris = Vec::new();
    for line in text.lines() {
        if let Some(n) = line.strip_prefix("o ").or_else(|| line.strip_prefix("g ")) {
            current = n.trim().to_string();
        } else if let Some(v) = line.strip_prefix("v ") {
            let x = numbers(&v.split_whitespace().collect::<Vec<_>>().join(","));
            verts.push(DVec3::new(x[0], x[1], x[2]));
        } else if let Some(f) = line.strip_prefix("f ") {
            if current != name {
                continue;
            }
            let idx: Vec<usize> =
                f.split_whitespace().map(|x| x.split('/').next().unwrap().parse::<usize>().unwrap() - 1).collect();
            for k in 1..idx.len() - 1 {
                tris.push([verts[idx[0]], verts[idx[k]], verts[idx[k + 1]]]);
            }
        }
    }
    tris
}

pub fn plate(manifest: &Value) -> (DMat3, DVec3) {
    let robot = &manifest["robot"];
    let rot = robot.get("plate_rotation").map(v3).unwrap_or(DVec3::ZERO);
    (rotation_of(rot), v3(&robot["plate_origin_m"]))
}

pub fn load(folder: &Path) -> Export {
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("manifest.json")).unwrap()).unwrap();
    let plate = plate(&manifest);
    let mut pieces = Vec::new();
    for entry in manifest["pieces"].as_array().unwrap() {
        let name = entry["name"].as_str().unwrap().to_string();
        let files: Vec<PathBuf> =
            entry["files"].as_array().unwrap().iter().map(|f| folder.join(f.as_str().unwrap())).collect();
        let pp = files.iter().find(|f| f.to_string_lossy().ends_with("_printpoints.json")).expect("print points");
        let mut scripts: Vec<&PathBuf> =
            files.iter().filter(|f| f.extension().is_some_and(|e| e == "script")).collect();
        scripts.sort();
        let mut moves = Vec::new();
        for s in scripts {
            moves.extend(read_script(s, plate));
        }
        let wall = files
            .iter()
            .find(|f| f.extension().is_some_and(|e| e == "obj"))
            .map(|f| read_obj(f, "wall"))
            .unwrap_or_default();
        let tm = &entry["print_to_model"];
        let r = &tm["rotation"];
        let rows = [v3(&r[0]), v3(&r[1]), v3(&r[2])];
        let to_model = (DMat3::from_cols(rows[0], rows[1], rows[2]).transpose(), v3(&tm["translation"]));
        pieces.push(Piece {
            name,
            side: entry["side"].as_str().unwrap().to_string(),
            points: read_printpoints(pp),
            moves,
            to_model,
            wall,
        });
    }
    let assembly =
        std::fs::read_to_string(folder.join("assembly.json")).ok().map(|s| serde_json::from_str(&s).unwrap());
    Export { folder: folder.to_path_buf(), manifest, assembly, pieces }
}

// ------------------------------------------------------------------------------------------------
// A uniform grid of points, each with an integer tag

pub struct Grid {
    cell: f64,
    cells: HashMap<(i64, i64, i64), Vec<(DVec3, u32)>>,
}

impl Grid {
    pub fn new(cell: f64) -> Grid {
        Grid { cell, cells: HashMap::new() }
    }
    fn key(&self, p: DVec3) -> (i64, i64, i64) {
        ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64, (p.z / self.cell).floor() as i64)
    }
    pub fn insert(&mut self, p: DVec3, tag: u32) {
        let k = self.key(p);
        self.cells.entry(k).or_default().push((p, tag));
    }
    /// Every point within `r` of `q` (and its tag).
    pub fn near(&self, q: DVec3, r: f64, mut f: impl FnMut(DVec3, u32)) {
        let (lo, hi) = (self.key(q - DVec3::splat(r)), self.key(q + DVec3::splat(r)));
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                for z in lo.2..=hi.2 {
                    if let Some(v) = self.cells.get(&(x, y, z)) {
                        for &(p, t) in v {
                            if p.distance_squared(q) <= r * r {
                                f(p, t);
                            }
                        }
                    }
                }
            }
        }
    }
    /// Every cell whose box meets the box `lo..hi`.
    pub fn in_box(&self, lo: DVec3, hi: DVec3, mut f: impl FnMut(&[(DVec3, u32)])) {
        let (a, b) = (self.key(lo), self.key(hi));
        for x in a.0..=b.0 {
            for y in a.1..=b.1 {
                for z in a.2..=b.2 {
                    if let Some(v) = self.cells.get(&(x, y, z)) {
                        f(v);
                    }
                }
            }
        }
    }
}

/// Samples along the segment `a..b` at most `step` apart (both ends included).
fn samples(a: DVec3, b: DVec3, step: f64) -> impl Iterator<Item = DVec3> {
    let n = ((b - a).length() / step).ceil().max(1.0) as usize;
    (0..=n).map(move |k| a.lerp(b, k as f64 / n as f64))
}

// ------------------------------------------------------------------------------------------------
// Measures: tilt, tool, orientation

/// The largest angle between a wall or rib point's T and +z, and the piece.
pub fn max_tilt(e: &Export) -> (f64, String) {
    let mut worst = (0.0f64, String::new());
    for p in &e.pieces {
        for q in p.points.iter().filter(|q| q.seg.is_wall()) {
            let a = q.t.angle_between(DVec3::Z).to_degrees();
            if a > worst.0 {
                worst = (a, p.name.clone());
            }
        }
    }
    worst
}

/// The tool: a nozzle cone from its tip (radius `tip`) widening at `half_angle` over `nozzle`
/// mm, then a cylinder of radius `radius` up to the flange at `tcp` mm from the tip; `clearance`
/// kept from printed material.
#[derive(Clone, Copy, Debug)]
pub struct Tool {
    pub tcp: f64,
    pub nozzle: f64,
    pub half_angle_deg: f64,
    pub tip: f64,
    pub radius: f64,
    pub clearance: f64,
}

impl Tool {
    pub fn of(manifest: &Value) -> Tool {
        let robot = &manifest["robot"];
        let tool = &robot["tool"];
        let f = |v: &Value, d: f64| v.as_f64().unwrap_or(d);
        Tool {
            tcp: f(&robot["tool_length_mm"], 150.0),
            nozzle: f(&tool["nozzle_length_mm"], 25.0),
            half_angle_deg: f(&tool["nozzle_half_angle_deg"], 30.0),
            tip: f(&tool["tip_radius_mm"], 2.5),
            radius: f(&tool["body_radius_mm"], 40.0),
            clearance: f(&tool["clearance_mm"], 1.0),
        }
    }

    /// The radius of the tool `s` mm from its tip along its body.
    pub fn radius_at(&self, s: f64) -> f64 {
        if s < self.nozzle {
            self.tip + s * self.half_angle_deg.to_radians().tan()
        } else {
            self.radius
        }
    }

    /// The lowest z any part of the tool reaches with its tip at `tip` and its body along `axis`.
    pub fn lowest_z(&self, tip: DVec3, axis: DVec3) -> f64 {
        let across = (1.0 - axis.z * axis.z).max(0.0).sqrt();
        let cone_top = tip + axis * self.nozzle;
        let flange = tip + axis * self.tcp;
        [
            tip.z - self.tip * across,
            cone_top.z - self.radius_at(self.nozzle - 1e-9) * across,
            cone_top.z - self.radius * across,
            flange.z - self.radius * across,
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min)
    }
}

/// Rotation a fraction `f` of the way from `a` to `b`.
pub fn slerp(a: &DMat3, b: &DMat3, f: f64) -> DMat3 {
    let qa = glam::DQuat::from_mat3(a);
    let qb = glam::DQuat::from_mat3(b);
    let qb = if qa.dot(qb) < 0.0 { -qb } else { qb };
    DMat3::from_quat(qa.slerp(qb, f))
}

/// Poses sampled along every move of a piece's program, at most `max_mm` and `max_deg` apart:
/// (tip, body axis, index of the move). The tool's z axis points out of the flange towards the
/// tip (the TCP is `L` along it), so the body runs from the tip along −z.
pub fn sampled_poses(piece: &Piece, max_mm: f64, max_deg: f64) -> Vec<(DVec3, DVec3, usize)> {
    let mut out = Vec::new();
    for (k, mv) in piece.moves.iter().enumerate() {
        if k == 0 {
            out.push((mv.pos, -mv.rot.z_axis, k));
            continue;
        }
        let prev = &piece.moves[k - 1];
        let d = prev.pos.distance(mv.pos);
        let a = turn_deg(&prev.rot, &mv.rot);
        let n = (d / max_mm).max(a / max_deg).ceil().max(1.0) as usize;
        for j in 1..=n {
            let f = j as f64 / n as f64;
            out.push((prev.pos.lerp(mv.pos, f), -slerp(&prev.rot, &mv.rot, f).z_axis, k));
        }
    }
    out
}

/// What the tool does on a piece.
#[derive(Clone, Debug, Default)]
pub struct ToolReport {
    pub samples: usize,
    pub lowest_z_mm: f64,
    pub poses_in_material: usize,
    /// Of those, the poses on moves that extrude.
    pub extruding_in_material: usize,
    pub first_hit: Option<String>,
}

/// The print point each program move ends at (moves in print order). A `movep` ends at the
/// first print point at or after the last one reached; the approach `movel` ends on its part's
/// first point, which is the last one reached or the next; a retract and the `movej` between
/// parts end above the print (a lifted point later in the sequence may lie just there), so they
/// count as the last point reached.
fn move_points(piece: &Piece) -> Vec<usize> {
    let mut grid = Grid::new(5.0);
    for (i, p) in piece.points.iter().enumerate() {
        grid.insert(p.pos, i as u32);
    }
    let mut done = 0usize;
    piece
        .moves
        .iter()
        .map(|mv| {
            // The nearest print point at or after the last one reached.
            let mut best: Option<(f64, usize)> = None;
            grid.near(mv.pos, 1e-3, |_, t| {
                let t = t as usize;
                let reachable = mv.kind == MoveKind::MoveP || t <= done + 1;
                if t >= done && reachable && best.is_none_or(|b| t < b.1) {
                    best = Some((0.0, t));
                }
            });
            if let Some((_, t)) = best {
                if mv.kind == MoveKind::MoveP {
                    done = t;
                }
                t
            } else {
                done
            }
        })
        .collect()
}

/// The tool at poses sampled along every move (at most 5 mm and 5° apart): how low it reaches
/// and whether printed material (the bead centres of every extruding move up to the start of
/// the one being made, support included) lies within the tool plus its clearance, more than a layer height
/// above the tip (the nozzle tip itself touches the layer being laid).
pub fn tool_check(e: &Export) -> ToolReport {
    let tool = Tool::of(&e.manifest);
    let mut rep = ToolReport { lowest_z_mm: f64::INFINITY, ..Default::default() };
    for piece in &e.pieces {
        let mut grid = Grid::new(10.0);
        for (i, p) in piece.points.iter().enumerate().skip(1) {
            if !p.extrudes {
                continue;
            }
            let a = piece.points[i - 1].pos - p.t * (0.5 * p.h);
            let b = p.pos - p.t * (0.5 * p.h);
            for q in samples(a, b, 1.0) {
                grid.insert(q, i as u32);
            }
        }
        let h_layer = piece.points.iter().map(|p| p.h).fold(0.0, f64::max);
        let reached = move_points(piece);
        for (tip, axis, k) in sampled_poses(piece, 5.0, 5.0) {
            rep.samples += 1;
            rep.lowest_z_mm = rep.lowest_z_mm.min(tool.lowest_z(tip, axis));
            // The beads laid up to the move's start (those of the points it skips are its own).
            let printed_before = if k == 0 { reached[0] } else { reached[k - 1] + 1 } as u32;
            let far = tip + axis * tool.tcp;
            let r = tool.radius + tool.clearance;
            let lo = tip.min(far) - DVec3::splat(r);
            let hi = tip.max(far) + DVec3::splat(r);
            let mut hit = None;
            grid.in_box(lo, hi, |cell| {
                if hit.is_some() {
                    return;
                }
                for &(q, owner) in cell {
                    if owner >= printed_before {
                        continue;
                    }
                    let d = q - tip;
                    let s = d.dot(axis);
                    if s <= h_layer || s > tool.tcp {
                        continue;
                    }
                    if (d - axis * s).length() < tool.radius_at(s) + tool.clearance {
                        hit = Some((owner, s));
                        return;
                    }
                }
            });
            if let Some((owner, s)) = hit {
                rep.poses_in_material += 1;
                if piece.points[reached[k]].extrudes {
                    rep.extruding_in_material += 1;
                }
                if rep.first_hit.is_none() {
                    rep.first_hit = Some(format!(
                        "{} move {k}: material of point {owner} ({:?}) {s:.1} mm up the tool",
                        piece.name, piece.points[owner as usize].seg
                    ));
                }
            }
        }
    }
    rep
}

/// The largest turn of the tool frame between consecutive extruding poses (degrees), the
/// largest turn rate while extruding (degrees per second at the programmed speed), and the moves
/// that stop (`r = 0`) with the extruder on.
#[derive(Clone, Debug, Default)]
pub struct MotionReport {
    pub max_extruding_step_deg: f64,
    pub max_rate_deg_s: f64,
    pub stops_with_flow: usize,
    pub worst: String,
}

pub fn motion(e: &Export) -> MotionReport {
    let mut rep = MotionReport::default();
    for piece in &e.pieces {
        for (k, mv) in piece.moves.iter().enumerate() {
            if mv.kind != MoveKind::MoveJ && mv.blend == 0.0 && mv.flow > 0.0 {
                rep.stops_with_flow += 1;
            }
            if k == 0 || mv.kind != MoveKind::MoveP || mv.flow <= 0.0 {
                continue;
            }
            let prev = &piece.moves[k - 1];
            let a = turn_deg(&prev.rot, &mv.rot);
            let len = prev.pos.distance(mv.pos);
            let rate = if a <= 1e-9 {
                0.0
            } else if len > 0.0 {
                a * mv.speed / len
            } else {
                f64::INFINITY
            };
            if a > rep.max_extruding_step_deg {
                rep.max_extruding_step_deg = a;
                rep.worst = format!("{} move {k}", piece.name);
            }
            rep.max_rate_deg_s = rep.max_rate_deg_s.max(rate);
        }
    }
    rep
}

// ------------------------------------------------------------------------------------------------
// Measures: seams

/// Bead length (mm) of wall and rib beads that lie within `within` mm (centre line to centre
/// line, on the model assembled with each piece's `print_to_model`) of a bead of another piece
/// of the same side, and the worst pair of pieces.
pub fn same_side_overlap(e: &Export, within: f64) -> (f64, String) {
    let step = 0.25 * within;
    // Per piece, the bead centre line samples in model coordinates with the bead length each
    // stands for.
    let beads: Vec<Vec<(DVec3, f64)>> = e
        .pieces
        .iter()
        .map(|piece| {
            let mut out = Vec::new();
            for (i, p) in piece.points.iter().enumerate().skip(1) {
                if !(p.extrudes && p.seg.is_wall()) {
                    continue;
                }
                // The nozzle's height above the layer below goes from the previous point's
                // layer height to this one's along the move: so does the bead's centre.
                let q = &piece.points[i - 1];
                let a = piece.model(q.pos - q.t * (0.5 * q.h));
                let b = piece.model(p.pos - p.t * (0.5 * p.h));
                let n = ((b - a).length() / step).ceil().max(1.0) as usize;
                let each = (b - a).length() / n as f64;
                for k in 0..n {
                    out.push((a.lerp(b, (k as f64 + 0.5) / n as f64), each));
                }
            }
            out
        })
        .collect();
    let mut grid = Grid::new(within.max(1.0));
    for (k, samples) in beads.iter().enumerate() {
        for &(q, _) in samples {
            grid.insert(q, k as u32);
        }
    }
    let mut total = 0.0;
    let mut pairs: HashMap<(usize, usize), f64> = HashMap::new();
    for (k, samples) in beads.iter().enumerate() {
        for &(q, len) in samples {
            let mut other = None;
            grid.near(q, within, |_, owner| {
                let o = owner as usize;
                if o != k && e.pieces[o].side == e.pieces[k].side {
                    other = Some(o);
                }
            });
            if let Some(o) = other {
                total += len;
                *pairs.entry((k.min(o), k.max(o))).or_default() += len;
            }
        }
    }
    let worst = pairs
        .iter()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|((a, b), l)| format!("{} and {}: {l:.0} mm", e.pieces[*a].name, e.pieces[*b].name))
        .unwrap_or_default();
    (total, worst)
}

// ------------------------------------------------------------------------------------------------
// Measures: ribs

/// The centre line samples (at most `step` apart) of the beads laid by moves ending at points
/// `keep` accepts, each with its piece's index, in the model's frame.
fn bead_samples(e: &Export, step: f64, keep: impl Fn(&Piece, &Point) -> bool) -> Vec<(DVec3, usize)> {
    let mut out = Vec::new();
    for (k, piece) in e.pieces.iter().enumerate() {
        for (i, p) in piece.points.iter().enumerate().skip(1) {
            if !(p.extrudes && keep(piece, p)) {
                continue;
            }
            let down = p.t * (0.5 * p.h);
            let (a, b) = (piece.model(piece.points[i - 1].pos - down), piece.model(p.pos - down));
            out.extend(samples(a, b, step).map(|q| (q, k)));
        }
    }
    out
}

/// The least clearance (mm) between a U piece's and a V piece's rib beads on the assembled
/// model: centre line to centre line, less the bead width (the wider of the two), at most one
/// bead width (pairs farther apart are not looked at); `None` when one side has no ribs.
pub fn rib_clearance(e: &Export) -> Option<f64> {
    let rib = |side: &'static str| move |piece: &Piece, p: &Point| piece.side == side && p.seg == Seg::Rib;
    let (u, v) = (bead_samples(e, 0.25, rib("U")), bead_samples(e, 0.25, rib("V")));
    if u.is_empty() || v.is_empty() {
        return None;
    }
    let width = e.pieces.iter().flat_map(|p| &p.points).filter(|p| p.seg == Seg::Rib).map(|p| p.w).fold(0.0, f64::max);
    let mut grid = Grid::new(2.0 * width);
    for &(q, _) in &u {
        grid.insert(q, 0);
    }
    let mut least = f64::INFINITY;
    for &(q, _) in &v {
        grid.near(q, 2.0 * width, |p, _| least = least.min(p.distance(q) - width));
    }
    Some(least.min(width))
}

/// Samples (every 0.5 mm) of the rib beads of the points `keep` accepts that rest on nothing: no
/// bead the piece laid on an earlier path (support included; sampled every 0.5 mm, hence 0.3 mm
/// of slack) passes within half a bead width of the point a layer height below along T.
/// Returns (hanging, samples).
pub fn ribs_on_air(e: &Export, keep: impl Fn(&Piece, &Point) -> bool) -> (usize, usize) {
    let (mut hanging, mut total) = (0, 0);
    for piece in &e.pieces {
        let mut earlier = Grid::new(2.0);
        let mut this_path: Vec<DVec3> = Vec::new();
        for (i, p) in piece.points.iter().enumerate().skip(1) {
            if p.path != piece.points[i - 1].path {
                for q in this_path.drain(..) {
                    earlier.insert(q, 0);
                }
            }
            if !p.extrudes {
                continue;
            }
            let bead: Vec<DVec3> = samples(piece.points[i - 1].pos, p.pos, 0.5).collect();
            if p.seg == Seg::Rib && keep(piece, p) {
                for &q in &bead {
                    total += 1;
                    let mut under = false;
                    earlier.near(q - p.t * p.h, 0.5 * p.w + 0.3, |_, _| under = true);
                    hanging += !under as usize;
                }
            }
            this_path.extend(bead);
        }
    }
    (hanging, total)
}

/// [`ribs_on_air`] for the rib beads of each piece's first strip's first layer, the layer that
/// rests on the support.
pub fn first_layer_ribs_on_air(e: &Export) -> (usize, usize) {
    ribs_on_air(e, |_, p| p.strip == Some(0) && p.layer == 1)
}

/// How far rib layers drift across each other: for every rib bead sample (every 0.25 mm), the
/// distance from the point a layer height below it along T to the nearest rib bead of an
/// earlier path of its piece, where one lies within `2w` (farther, the rib does not continue a
/// rib below: its first layer, or above a slot). Returns the largest such distance (mm) and the
/// number of samples measured.
pub fn rib_drift(e: &Export) -> (f64, usize) {
    let (mut most, mut measured) = (0.0f64, 0);
    for piece in &e.pieces {
        let mut earlier = Grid::new(5.0);
        let mut this_path: Vec<DVec3> = Vec::new();
        for (i, p) in piece.points.iter().enumerate().skip(1) {
            if p.path != piece.points[i - 1].path {
                for q in this_path.drain(..) {
                    earlier.insert(q, 0);
                }
            }
            if !(p.extrudes && p.seg == Seg::Rib) {
                continue;
            }
            let bead: Vec<DVec3> = samples(piece.points[i - 1].pos, p.pos, 0.25).collect();
            for &q in &bead {
                let below = q - p.t * p.h;
                let mut nearest = f64::INFINITY;
                earlier.near(below, 2.0 * p.w, |r, _| nearest = nearest.min(r.distance(below)));
                if nearest.is_finite() {
                    measured += 1;
                    most = most.max(nearest);
                }
            }
            this_path.extend(bead);
        }
    }
    (most, measured)
}

/// Where the line `o + s·d` meets the triangle (Möller–Trumbore), as `s`.
fn ray_triangle(o: DVec3, d: DVec3, tri: &[DVec3; 3]) -> Option<f64> {
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let t = o - tri[0];
    let u = t.dot(p) / det;
    let q = t.cross(e1);
    let v = d.dot(q) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0).then(|| e2.dot(q) / det)
}

/// Screws (of `assembly.json`) whose ring of `diameter` mm around their axis does not lie
/// wholly on the walls of both pieces they join: every one of 16 points of the ring, moved
/// along the axis, must meet each piece's wall (its OBJ `wall`, assembled with
/// `print_to_model`) within `reach` mm. Returns (screws outside, screws measured): screws of
/// pieces not in `e` are not measured.
pub fn screws_outside(e: &Export, diameter: f64, reach: f64) -> (usize, usize) {
    let Some(assembly) = &e.assembly else { return (0, 0) };
    let walls: HashMap<&str, Vec<[DVec3; 3]>> =
        e.pieces.iter().map(|p| (p.name.as_str(), p.wall.iter().map(|t| t.map(|v| p.model(v))).collect())).collect();
    let screws = assembly["screws"].as_array().cloned().unwrap_or_default();
    let (mut outside, mut counted) = (0, 0);
    for s in &screws {
        let c = v3(&s["position_mm"]);
        let axis = v3(&s["axis"]).normalize();
        let a = axis.any_orthonormal_vector();
        let b = axis.cross(a);
        let ring: Vec<DVec3> = (0..16)
            .map(|k| {
                let phi = std::f64::consts::TAU * k as f64 / 16.0;
                c + (a * phi.cos() + b * phi.sin()) * (0.5 * diameter)
            })
            .collect();
        let on_wall = |name: &str| {
            let Some(tris) = walls.get(name) else { return false };
            ring.iter().all(|&q| tris.iter().any(|t| ray_triangle(q, axis, t).is_some_and(|s| s.abs() <= reach)))
        };
        let pieces: Vec<&str> = s["pieces"].as_array().unwrap().iter().map(|p| p.as_str().unwrap()).collect();
        if !pieces.iter().all(|p| walls.contains_key(p)) {
            continue;
        }
        counted += 1;
        if !pieces.iter().all(|p| on_wall(p)) {
            outside += 1;
        }
    }
    (outside, counted)
}

// ------------------------------------------------------------------------------------------------
// Measures: walls

/// The distance between the two sides' walls on the assembled model, measured where a U piece
/// lays a wall bead: from each sample (every 1 mm) of a U wall move's path, along the wall's
/// normal there (T × the move's direction), to the nearest V wall sample within `lateral` mm of
/// that line and `reach` mm along it. Samples with no V wall across (an edge, a tolerance gap)
/// are not counted.
#[derive(Debug, Default)]
pub struct WallThickness {
    pub samples: usize,
    /// Samples farther than the tolerance from the expected distance.
    pub outside: usize,
    pub least_mm: f64,
    pub most_mm: f64,
}

pub fn wall_thickness(e: &Export, expected: f64, tolerance: f64) -> WallThickness {
    const ACROSS_DEG: f64 = 20.0;
    let reach = expected + 4.0;
    let wall_moves = |piece: &Piece| -> Vec<(DVec3, DVec3, DVec3)> {
        let mut out = Vec::new();
        for (i, p) in piece.points.iter().enumerate().skip(1) {
            if p.extrudes && p.seg == Seg::Wall {
                let (a, b) = (piece.model(piece.points[i - 1].pos), piece.model(p.pos));
                out.push((a, b, piece.model_vec(p.t)));
            }
        }
        out
    };
    let mut v_wall = Grid::new(reach);
    for piece in e.pieces.iter().filter(|p| p.side == "V") {
        for (a, b, _) in wall_moves(piece) {
            for q in samples(a, b, 0.5) {
                v_wall.insert(q, 0);
            }
        }
    }
    let mut m = WallThickness { least_mm: f64::INFINITY, most_mm: 0.0, ..Default::default() };
    for piece in e.pieces.iter().filter(|p| p.side == "U") {
        for (a, b, t) in wall_moves(piece) {
            let n = t.cross(b - a).normalize_or_zero();
            if n == DVec3::ZERO {
                continue;
            }
            for q in samples(a, b, 1.0) {
                // The nearest V wall sample, when it lies across (within `ACROSS_DEG` of the
                // normal): elsewhere the V wall across is missing (an edge, a gap).
                let mut nearest = (f64::INFINITY, false);
                v_wall.near(q, reach, |p, _| {
                    let d = p - q;
                    if d.length() < nearest.0 {
                        nearest = (d.length(), d.dot(n).abs() >= d.length() * ACROSS_DEG.to_radians().cos());
                    }
                });
                let nearest = if nearest.1 { nearest.0 } else { f64::INFINITY };
                if nearest.is_finite() {
                    m.samples += 1;
                    m.outside += ((nearest - expected).abs() > tolerance) as usize;
                    m.least_mm = m.least_mm.min(nearest);
                    m.most_mm = m.most_mm.max(nearest);
                }
            }
        }
    }
    m
}
