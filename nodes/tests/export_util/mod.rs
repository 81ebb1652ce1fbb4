//! Helpers of the robot export specs: the pieces they export (the Enneper D6 chain and a tube,
//! computed once per test binary), a small URScript parser, and rotation checks written apart
//! from the library's (Rodrigues' formula on the parsed vectors).
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::OnceLock;

use glam::{DMat3, DVec3};
use shellflow_nodes::fab::FabricatedPieces;

#[path = "../fab_util/mod.rs"]
pub mod fab_util;

/// The Enneper D6 pieces: `enneper_d6.obj` fitted to 300 mm, topological, size and angle cuts
/// (γ = 120°), every fabrication stage with its defaults.
pub fn enneper() -> &'static FabricatedPieces {
    static P: OnceLock<FabricatedPieces> = OnceLock::new();
    P.get_or_init(|| {
        let (_, mesh) = fab_util::enneper_d6();
        fab_util::run_cut(mesh, 120.0, &fab_util::Options::default()).fab
    })
}

/// A tube (closed strips printed as loops, like a vase): the tool x axis has to follow loops.
pub fn tube() -> &'static FabricatedPieces {
    static P: OnceLock<FabricatedPieces> = OnceLock::new();
    P.get_or_init(|| {
        let mesh = fab_util::build(shellflow_nodes::generate::cylinder(60.0, 200.0, 360.0, 32, 16).unwrap());
        fab_util::run_cut(mesh, 90.0, &fab_util::Options::default()).fab
    })
}

/// Where export specs put files to look at: `$SHELLFLOW_RENDER_DIR/export` or
/// `shellflow-renders/export` in the system temp folder.
pub fn render_dir() -> PathBuf {
    let base = std::env::var_os("SHELLFLOW_RENDER_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shellflow-renders"));
    let dir = base.join("export");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A move statement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveKind {
    J,
    L,
    P,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Stmt {
    Def(String),
    End,
    Call(String),
    SetTcp([f64; 6]),
    AnalogOut(u8, f64),
    /// A move to a pose `p[...]`.
    Move {
        kind: MoveKind,
        pose: [f64; 6],
        a: f64,
        v: f64,
        r: f64,
    },
    /// A `movej` to joint values `[...]` (radians).
    MoveJoints {
        joints: [f64; 6],
        a: f64,
        v: f64,
    },
}

fn parse_pose(s: &str) -> Result<([f64; 6], &str), String> {
    let s = s.strip_prefix("p[").ok_or_else(|| format!("expected p[ in {s:?}"))?;
    let close = s.find(']').ok_or("no ] after p[")?;
    let nums: Vec<f64> = s[..close]
        .split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|e| format!("{x:?}: {e}")))
        .collect::<Result<_, _>>()?;
    let pose: [f64; 6] = nums.try_into().map_err(|v: Vec<f64>| format!("a pose has 6 numbers, got {}", v.len()))?;
    if pose.iter().any(|x| !x.is_finite()) {
        return Err("non-finite pose".into());
    }
    Ok((pose, &s[close + 1..]))
}

/// `[q1, …, q6]` and what follows it.
fn parse_joints(s: &str) -> Result<([f64; 6], &str), String> {
    let s = s.strip_prefix('[').ok_or_else(|| format!("expected [ in {s:?}"))?;
    let close = s.find(']').ok_or("no ] after [")?;
    let nums: Vec<f64> = s[..close]
        .split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|e| format!("{x:?}: {e}")))
        .collect::<Result<_, _>>()?;
    let q: [f64; 6] = nums.try_into().map_err(|v: Vec<f64>| format!("six joint values, got {}", v.len()))?;
    if q.iter().any(|x| !x.is_finite()) {
        return Err("non-finite joint value".into());
    }
    Ok((q, &s[close + 1..]))
}

/// `name(args)` → (name, args).
fn call(line: &str) -> Option<(&str, &str)> {
    let open = line.find('(')?;
    let inner = line.strip_suffix(')')?;
    Some((&line[..open], &inner[open + 1..]))
}

fn identifier(s: &str) -> bool {
    !s.is_empty()
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !s.starts_with(|c: char| c.is_ascii_digit())
}

/// Parses the URScript subset the export writes: `def NAME():`, `end`, `NAME()`,
/// `set_tcp(p[...])`, `set_standard_analog_out(n, f)`, `movej(p[...] or get_inverse_kin(p[...], [q1..q6]), a=, v=)` and
/// `movel`/`movep(p[...], a=, v=, r=)`; `#` comments and blank lines. Anything else is an error.
pub fn parse_script(text: &str) -> Result<Vec<Stmt>, String> {
    let mut out = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        let err = |e: String| format!("line {}: {e}: {raw:?}", n + 1);
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if line == "end" {
            out.push(Stmt::End);
            continue;
        }
        if let Some(rest) = line.strip_prefix("def ") {
            let name = rest.strip_suffix("():").ok_or_else(|| err("def without ():".into()))?;
            if !identifier(name) {
                return Err(err("bad program name".into()));
            }
            out.push(Stmt::Def(name.to_string()));
            continue;
        }
        let (name, args) = call(line).ok_or_else(|| err("not a call".into()))?;
        match name {
            "set_tcp" => {
                let (pose, rest) = parse_pose(args.trim()).map_err(err)?;
                if !rest.trim().is_empty() {
                    return Err(err("extra arguments".into()));
                }
                out.push(Stmt::SetTcp(pose));
            }
            "set_standard_analog_out" => {
                let parts: Vec<&str> = args.split(',').map(str::trim).collect();
                if parts.len() != 2 {
                    return Err(err("two arguments expected".into()));
                }
                let n: u8 = parts[0].parse().map_err(|e| err(format!("{e}")))?;
                let f: f64 = parts[1].parse().map_err(|e| err(format!("{e}")))?;
                out.push(Stmt::AnalogOut(n, f));
            }
            "movej" | "movel" | "movep" => {
                let kind = match name {
                    "movej" => MoveKind::J,
                    "movel" => MoveKind::L,
                    _ => MoveKind::P,
                };
                let args = args.trim();
                // `movej(get_inverse_kin(p[...], [q...]), …)`: the solution of the pose nearest q.
                let near = match args.strip_prefix("get_inverse_kin(") {
                    Some(inner) => {
                        let (pose, rest) = parse_pose(inner).map_err(err)?;
                        let rest = rest.trim_start().strip_prefix(',').ok_or_else(|| err("no qnear".into()))?;
                        let (q, rest) = parse_joints(rest.trim_start()).map_err(err)?;
                        let rest = rest.trim_start().strip_prefix(')').ok_or_else(|| err("no ) after qnear".into()))?;
                        Some((pose, q, rest))
                    }
                    None => None,
                };
                let joint_target = kind == MoveKind::J && near.is_some();
                let (pose, rest) = match near {
                    Some((_, q, rest)) => (q, rest),
                    None => parse_pose(args).map_err(err)?,
                };
                let (mut a, mut v, mut r) = (None, None, None);
                for kv in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    let (k, val) = kv.split_once('=').ok_or_else(|| err(format!("{kv:?} is not key=value")))?;
                    let val: f64 = val.trim().parse().map_err(|e| err(format!("{e}")))?;
                    match k.trim() {
                        "a" => a = Some(val),
                        "v" => v = Some(val),
                        "r" => r = Some(val),
                        other => return Err(err(format!("unknown argument {other}"))),
                    }
                }
                let (a, v) = (a.ok_or_else(|| err("no a=".into()))?, v.ok_or_else(|| err("no v=".into()))?);
                if kind != MoveKind::J && r.is_none() {
                    return Err(err("no r=".into()));
                }
                if joint_target {
                    out.push(Stmt::MoveJoints { joints: pose, a, v });
                } else {
                    out.push(Stmt::Move { kind, pose, a, v, r: r.unwrap_or(0.0) });
                }
            }
            other if identifier(other) && args.is_empty() => out.push(Stmt::Call(other.to_string())),
            other => return Err(err(format!("unknown statement {other}"))),
        }
    }
    Ok(out)
}

/// Rodrigues: the rotation matrix of a rotation vector.
pub fn rodrigues(rv: DVec3) -> DMat3 {
    let th = rv.length();
    if th < 1e-15 {
        return DMat3::IDENTITY;
    }
    let k = rv / th;
    let kx = DMat3::from_cols(DVec3::new(0.0, k.z, -k.y), DVec3::new(-k.z, 0.0, k.x), DVec3::new(k.y, -k.x, 0.0));
    DMat3::IDENTITY + kx * th.sin() + kx * kx * (1.0 - th.cos())
}

/// The angle of the rotation between two rotation matrices.
pub fn angle_between(a: &DMat3, b: &DMat3) -> f64 {
    let r = a.transpose() * *b;
    let c = ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0).clamp(-1.0, 1.0);
    c.acos()
}

pub fn pos(p: &[f64; 6]) -> DVec3 {
    DVec3::new(p[0], p[1], p[2])
}

pub fn rotvec(p: &[f64; 6]) -> DVec3 {
    DVec3::new(p[3], p[4], p[5])
}

/// UR's published DH parameters `(d1, a2, a3, d4, d5, d6)` in metres, written down here apart
/// from the library's table.
pub fn ur_dh(model: &str) -> [f64; 6] {
    match model {
        "UR10" => [0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922],
        "UR10e" => [0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655],
        other => panic!("no DH parameters for {other}"),
    }
}

/// Forward kinematics of a UR arm as a product of 4×4 DH matrices: the tool flange's rotation
/// and position in the base frame.
pub fn ur_flange(model: &str, q: &[f64; 6]) -> (DMat3, DVec3) {
    use glam::{DMat4, DVec4};
    let [d1, a2, a3, d4, d5, d6] = ur_dh(model);
    let half = std::f64::consts::FRAC_PI_2;
    let rows = [(d1, 0.0, half), (0.0, a2, 0.0), (0.0, a3, 0.0), (d4, 0.0, half), (d5, 0.0, -half), (d6, 0.0, 0.0)];
    let mut m = DMat4::IDENTITY;
    for (i, &(d, a, alpha)) in rows.iter().enumerate() {
        let (st, ct) = q[i].sin_cos();
        let (sa, ca) = f64::sin_cos(alpha);
        // Row-major [[ct, -st ca, st sa, a ct], [st, ct ca, -ct sa, a st], [0, sa, ca, d], [0, 0, 0, 1]].
        let link = DMat4::from_cols(
            DVec4::new(ct, st, 0.0, 0.0),
            DVec4::new(-st * ca, ct * ca, sa, 0.0),
            DVec4::new(st * sa, -ct * sa, ca, 0.0),
            DVec4::new(a * ct, a * st, d, 1.0),
        );
        m *= link;
    }
    (DMat3::from_mat4(m), m.w_axis.truncate())
}

/// The TCP pose `p[x, y, z, rx, ry, rz]` a `movej` to joint values reaches with
/// `set_tcp(p[0, 0, tcp, 0, 0, 0])`, the rotation vector the one nearest `near`.
pub fn tcp_pose(model: &str, q: &[f64; 6], tcp: f64, near: DVec3) -> [f64; 6] {
    let (r, p) = ur_flange(model, q);
    let p = p + r.z_axis * tcp;
    let quat = glam::DQuat::from_mat3(&r);
    let (axis, angle) = quat.to_axis_angle();
    let rv = axis * angle;
    let best = [rv, rv - axis * std::f64::consts::TAU, rv + axis * std::f64::consts::TAU]
        .into_iter()
        .min_by(|a, b| a.distance(near).total_cmp(&b.distance(near)))
        .unwrap();
    [p.x, p.y, p.z, best.x, best.y, best.z]
}
