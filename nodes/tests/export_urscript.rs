//! The URScript export read back with a parser written for these specs: every program parses,
//! every pose is within the UR10's reach, every tool axis is −T (or +T when asked), rotation
//! vectors never jump by 2π, the speeds are the paper's, blends never overlap, the flow sent to
//! the analog output integrates to the extruded volume, and long programs are split into
//! self-contained parts. On the Enneper D6 pieces (γ = 120°) and a tube printed in loops.

mod export_util;

use std::f64::consts::PI;

use export_util::{angle_between, enneper, parse_script, pos, rodrigues, rotvec, tcp_pose, tube, MoveKind, Stmt};
use glam::{DMat3, DVec3};
use shellflow_nodes::export::motion::plan_moves;
use shellflow_nodes::export::{
    export, piece_name, ExportError, ExportFile, ExportOptions, Format, RobotOptions, ToolAxis,
};
use shellflow_nodes::fab::{FabricatedPieces, Piece};

/// A piece's program parts, parsed, in order, with the piece as the export prints it: its
/// points with those the motion rules add (split fast turns, lifted travels:
/// `export::motion::plan_moves`).
struct Parsed {
    name: String,
    files: Vec<String>,
    parts: Vec<Vec<Stmt>>,
    piece: Piece,
}

fn scripts(stage: &FabricatedPieces, opts: &ExportOptions) -> Vec<Parsed> {
    let files = export(stage, opts).expect("export").files;
    stage
        .pieces
        .iter()
        .map(|p| {
            let name = piece_name(p);
            let mut mine: Vec<&ExportFile> = files
                .iter()
                .filter(|f| f.path.parent() == Some(name.as_ref()) && f.path.extension().is_some_and(|e| e == "script"))
                .collect();
            mine.sort_by(|a, b| a.path.cmp(&b.path));
            let parts = mine
                .iter()
                .map(|f| {
                    let text = std::str::from_utf8(&f.bytes).unwrap();
                    parse_script(text).unwrap_or_else(|e| panic!("{}: {e}", f.path.display()))
                })
                .collect();
            let files = mine.iter().map(|f| f.path.file_name().unwrap().to_string_lossy().into_owned()).collect();
            let piece = plan_moves(p, &opts.robot.motion).map_or_else(|| p.clone(), |(planned, _)| planned);
            Parsed { name, files, parts, piece }
        })
        .collect()
}

/// The programs only, written whatever the preflight says (some specs move the plate where the
/// arm cannot print): these specs are about the files; the preflight's own specs are in
/// `export_preflight.rs` and `export_node.rs`.
fn urscript_only(robot: RobotOptions) -> ExportOptions {
    ExportOptions { formats: vec![Format::UrScript], robot, strict: false, ..Default::default() }
}

/// The moves of a part (of a UR10 program): a `movej` to joint values as the TCP pose they
/// reach (forward kinematics of `export_util`), its rotation vector the one nearest the next
/// move's.
fn moves(part: &[Stmt]) -> Vec<(MoveKind, [f64; 6], f64, f64, f64)> {
    let tcp = part.iter().find_map(|s| if let Stmt::SetTcp(t) = s { Some(t[2]) } else { None }).unwrap_or(0.0);
    let mut out: Vec<(MoveKind, [f64; 6], f64, f64, f64)> = Vec::new();
    let mut joint_moves = Vec::new();
    for s in part {
        match *s {
            Stmt::Move { kind, pose, a, v, r } => out.push((kind, pose, a, v, r)),
            Stmt::MoveJoints { joints, a, v } => {
                joint_moves.push((out.len(), joints));
                out.push((MoveKind::J, [0.0; 6], a, v, 0.0));
            }
            _ => {}
        }
    }
    for (i, q) in joint_moves {
        let near = out.get(i + 1).map_or(DVec3::ZERO, |m| rotvec(&m.1));
        out[i].1 = tcp_pose("UR10", &q, tcp, near);
    }
    out
}

/// The piece's points in robot coordinates, matched in order to the parsed `movep`s: for each
/// movep, the index of the point it goes to.
fn match_points(piece: &Piece, robot: &RobotOptions, parsed: &Parsed) -> Vec<Vec<usize>> {
    let pts: Vec<DVec3> = piece.points().map(|p| robot.to_base(p.position)).collect();
    let mut j = 0usize;
    let mut out = Vec::new();
    for (k, part) in parsed.parts.iter().enumerate() {
        let mut idx = Vec::new();
        for (kind, pose, ..) in moves(part) {
            if kind != MoveKind::P {
                continue;
            }
            while j < pts.len() && pts[j].distance(pos(&pose)) > 3e-7 {
                j += 1;
            }
            assert!(j < pts.len(), "{} part {}: a movep goes to {:?}, no point of the piece", parsed.name, k + 1, pose);
            idx.push(j);
            j += 1;
        }
        out.push(idx);
    }
    out
}

fn check_tool_axes(stage: &FabricatedPieces, robot: &RobotOptions) -> usize {
    let plate = robot.plate_rotation_in_base();
    let sign = match robot.tool_axis {
        ToolAxis::AgainstT => -1.0,
        ToolAxis::AlongT => 1.0,
    };
    let mut checked = 0;
    let mut leaned = 0;
    let opts = urscript_only(robot.clone());
    for parsed in scripts(stage, &opts) {
        let piece = &parsed.piece;
        let pts: Vec<_> = piece.points().collect();
        let matched = match_points(piece, robot, &parsed);
        for (part, idx) in parsed.parts.iter().zip(&matched) {
            let ps: Vec<_> = moves(part).into_iter().filter(|m| m.0 == MoveKind::P).collect();
            for (m, &j) in ps.iter().zip(idx) {
                let axis = rodrigues(rotvec(&m.1)) * DVec3::Z;
                let want = plate * (pts[j].t.normalize() * sign);
                // T itself, or leaned from it where the body would touch the print.
                let lean = axis.angle_between(want).to_degrees();
                assert!(
                    (axis - want).length() < 1e-6 || lean <= robot.motion.max_lean_deg + 1e-6,
                    "{} point {j}: tool axis {axis} but {}T = {want}",
                    parsed.name,
                    if sign < 0.0 { "−" } else { "+" }
                );
                leaned += ((axis - want).length() >= 1e-6) as usize;
                checked += 1;
            }
        }
    }
    assert!(leaned * 20 <= checked, "leaning is the exception: {leaned} of {checked} poses");
    checked
}

#[test]
fn the_enneper_and_tube_pieces_pass_the_preflight_in_the_default_cell() {
    let strict = ExportOptions { strict: true, ..urscript_only(RobotOptions::default()) };
    for stage in [enneper(), tube()] {
        let done = export(stage, &strict).expect("the pieces pass the preflight");
        assert!(done.preflight.iter().all(|(_, p)| p.passed && p.max_step_deg <= 60.0));
    }
}

#[test]
fn every_program_parses_and_every_pose_and_flange_lies_within_the_ur10_reach() {
    for stage in [enneper(), tube()] {
        let robot = RobotOptions::default();
        let parsed = scripts(stage, &urscript_only(robot.clone()));
        let mut poses = 0;
        for p in &parsed {
            assert!(!p.parts.is_empty());
            for part in &p.parts {
                let tcp = match part.iter().find(|s| matches!(s, Stmt::SetTcp(_))) {
                    Some(Stmt::SetTcp(t)) => t[2],
                    _ => panic!("{}: no set_tcp", p.name),
                };
                for (_, pose, ..) in moves(part) {
                    let p_tcp = pos(&pose);
                    let flange = p_tcp - rodrigues(rotvec(&pose)) * DVec3::new(0.0, 0.0, tcp);
                    assert!(p_tcp.length() <= 1.3, "{}: {pose:?} is {} m from the base", p.name, p_tcp.length());
                    assert!(flange.length() <= 1.3, "{}: flange at {} m", p.name, flange.length());
                    poses += 1;
                }
            }
        }
        eprintln!("{} pieces, {poses} poses within 1.3 m", parsed.len());
    }
}

#[test]
fn every_tool_axis_is_minus_t_within_1e_6_and_plus_t_when_asked() {
    let n = check_tool_axes(enneper(), &RobotOptions::default());
    let n_tube = check_tool_axes(tube(), &RobotOptions::default());
    // A plate turned and moved, the tool along +T (pointing up, away from an overhead robot).
    let turned = RobotOptions {
        tool_axis: ToolAxis::AlongT,
        plate_origin_m: [0.45, -0.45, -0.1],
        plate_rotation: [0.0, 0.0, PI / 2.0],
        ..Default::default()
    };
    let m = check_tool_axes(enneper(), &turned);
    eprintln!("{n} + {n_tube} tool axes = −T, {m} = +T on a turned plate");
    assert!(n > 1000 && m == n);
}

#[test]
fn rotation_vectors_never_jump_by_two_pi_and_follow_the_real_rotation() {
    // The default overhead cell points the tool up (rotations near 0); a table cell (the plate
    // unrotated) points it down (rotations near π, where rotation vectors wrap).
    let table = RobotOptions { plate_rotation: [0.0; 3], ..RobotOptions::default() };
    for (stage, cell) in [
        (enneper(), RobotOptions::default()),
        (tube(), RobotOptions::default()),
        (enneper(), table.clone()),
        (tube(), table.clone()),
    ] {
        for p in scripts(stage, &urscript_only(cell)) {
            for part in &p.parts {
                let ms = moves(part);
                let mut largest = 0.0f64;
                for w in ms.windows(2) {
                    let (a, b) = (rotvec(&w[0].1), rotvec(&w[1].1));
                    let jump = (b - a).abs().max_element();
                    let real = angle_between(&rodrigues(a), &rodrigues(b));
                    assert!(jump < PI, "{}: rotation vector jumps {a} → {b}", p.name);
                    // How far rotation vectors of length θ move for a turn (exp's Jacobian
                    // shrinks turns across the axis by sin(θ/2)/(θ/2)), with 10 % to spare.
                    let stretch = |v: DVec3| {
                        let h = 0.5 * v.length();
                        if h < 1e-9 {
                            1.0
                        } else {
                            h / h.sin()
                        }
                    };
                    let bound = 1.1 * real * stretch(a).max(stretch(b)) + 1e-5;
                    assert!(a.length() < 1.6 * PI && b.length() < 1.6 * PI, "{}: {a} → {b}", p.name);
                    assert!((b - a).length() <= bound, "{}: {a} → {b} for a turn of {real} rad", p.name);
                    largest = largest.max(jump);
                }
            }
        }
    }
    // In the table cell the tube's loops and the Enneper's near-vertical T put rotations at
    // θ ≈ π: make sure the specs above met that case.
    let near_pi = scripts(tube(), &urscript_only(table))
        .iter()
        .flat_map(|p| p.parts.iter().flat_map(|part| moves(part)))
        .filter(|m| (rotvec(&m.1).length() - PI).abs() < 0.2)
        .count();
    assert!(near_pi > 100, "only {near_pi} rotations near π");
}

#[test]
fn speeds_are_15_mm_s_on_the_piece_and_23_mm_s_on_support_or_slowed_for_fast_turns() {
    let robot = RobotOptions::default();
    let stage = enneper();
    for parsed in scripts(stage, &urscript_only(robot.clone())) {
        let piece = &parsed.piece;
        let pts: Vec<_> = piece.points().collect();
        let matched = match_points(piece, &robot, &parsed);
        let (mut on_piece, mut on_support) = (0, 0);
        for (part, idx) in parsed.parts.iter().zip(&matched) {
            let ps: Vec<_> = moves(part).into_iter().filter(|m| m.0 == MoveKind::P).collect();
            for (m, &j) in ps.iter().zip(idx) {
                let want = if pts[j].segment.is_support() { 0.023 } else { 0.015 };
                // Exactly that, or slower where a move turning the tool too fast is slowed (to
                // at most a quarter of it).
                assert!(
                    m.3 <= want && m.3 >= 0.25 * want - 1e-9,
                    "{} point {j} ({:?}): {}",
                    parsed.name,
                    pts[j].segment,
                    m.3
                );
                if want == 0.023 {
                    on_support += 1;
                } else {
                    on_piece += 1;
                }
            }
        }
        assert!(on_piece > 0 && on_support > 0, "{}: {on_piece} piece and {on_support} support moves", parsed.name);
    }
}

#[test]
fn blend_radii_never_overlap_are_zero_where_extrusion_starts_and_span_speed_changes_and_the_ends_of_extruding_runs() {
    let robot = RobotOptions::default();
    let max_r = robot.max_blend_mm / 1000.0;
    for stage in [enneper(), tube()] {
        let mut blended = 0;
        for p in scripts(stage, &urscript_only(robot.clone())) {
            for part in &p.parts {
                // Per movep: pose, v, r, extruding (the last analog value > 0).
                let mut seq: Vec<(DVec3, f64, f64, bool)> = Vec::new();
                let mut start: Option<DVec3> = None;
                let mut flow = 0.0;
                for s in part {
                    match *s {
                        Stmt::AnalogOut(_, f) => flow = f,
                        Stmt::Move { kind: MoveKind::L, pose, .. } if seq.is_empty() => start = Some(pos(&pose)),
                        Stmt::Move { kind: MoveKind::P, pose, v, r, .. } => seq.push((pos(&pose), v, r, flow > 0.0)),
                        _ => {}
                    }
                }
                let start = start.expect("a movel to the start pose before the print moves");
                for k in 0..seq.len() {
                    let (pk, v, r, e) = seq[k];
                    let prev = if k == 0 { start } else { seq[k - 1].0 };
                    let l_in = prev.distance(pk);
                    assert!(r <= max_r + 1e-12, "{}: r = {r} above the maximum", p.name);
                    assert!(r <= 0.3 * l_in + 1e-9, "{}: r = {r} for a move in of {l_in}", p.name);
                    if k + 1 == seq.len() {
                        // The last move of a part blends into the retract when it extrudes (the
                        // flow goes off in the blend), and stops when it does not.
                        if !e {
                            assert_eq!(r, 0.0, "{}: the last move of a part without flow is not blended", p.name);
                        }
                        continue;
                    }
                    let (pn, vn, rn, en) = seq[k + 1];
                    let l_out = pk.distance(pn);
                    assert!(r <= 0.3 * l_out + 1e-9, "{}: r = {r} for a move out of {l_out}", p.name);
                    assert!(r + rn <= l_out + 1e-12, "{}: blends {r} and {rn} overlap on {l_out}", p.name);
                    if !e && en {
                        assert_eq!(r, 0.0, "{}: blend where extrusion starts", p.name);
                    } else if e && !en {
                        // The end of an extruding run blends into the move without flow: the
                        // robot does not stop with the flow on.
                        assert!(r > 0.0 || l_in.min(l_out) < 1e-5, "{}: a stop with the flow on", p.name);
                    } else if v != vn && e {
                        // A speed change while extruding (a slowed move) blends: the robot does
                        // not stop with the flow on.
                        assert!(
                            r > 0.0 || l_in.min(l_out) < 1e-5,
                            "{}: a stop at a speed change {v}→{vn} while extruding",
                            p.name
                        );
                    }
                    if r > 0.0 {
                        blended += 1;
                    }
                }
            }
        }
        assert!(blended > 1000, "only {blended} blended waypoints");
    }
}

/// Σ f·Q_max·Δt over a piece's parts, Δt = length / v, f the analog value in force.
fn integrated_flow_mm3(parsed: &Parsed, q_max: f64) -> f64 {
    let mut volume = 0.0;
    for part in &parsed.parts {
        let mut f = 0.0;
        let mut at: Option<DVec3> = None;
        for s in part {
            match *s {
                Stmt::AnalogOut(_, v) => f = v,
                Stmt::Move { kind, pose, v, .. } => {
                    let p = pos(&pose);
                    if let (MoveKind::P, Some(a)) = (kind, at) {
                        let l_mm = a.distance(p) * 1000.0;
                        volume += f * q_max * l_mm / (v * 1000.0);
                    } else {
                        assert_eq!(f, 0.0, "{}: extruding during an approach or retract move", parsed.name);
                    }
                    at = Some(p);
                }
                _ => {}
            }
        }
    }
    volume
}

#[test]
fn flow_on_the_analog_output_integrates_to_the_extruded_volume_within_one_percent() {
    let robot = RobotOptions::default();
    for stage in [enneper(), tube()] {
        for parsed in scripts(stage, &urscript_only(robot.clone())) {
            let piece = &parsed.piece;
            let sent = integrated_flow_mm3(&parsed, robot.flow_full_scale_mm3_s);
            let extruded = piece.summary.total().volume_mm3;
            let err = (sent - extruded).abs() / extruded;
            eprintln!(
                "{}: Σ f·Q_max·Δt = {sent:.0} mm³, Σ h·w·L = {extruded:.0} mm³ ({:.3} %)",
                parsed.name,
                100.0 * err
            );
            assert!(err < 0.01);
            for part in &parsed.parts {
                for s in part {
                    if let Stmt::AnalogOut(n, f) = *s {
                        assert_eq!(n, 0);
                        assert!((0.0..=1.0).contains(&f));
                    }
                }
            }
        }
    }
}

/// The checks every part has to pass on its own.
fn check_part_layout(name: &str, file: &str, part: &[Stmt], tool_length_m: f64) {
    let Stmt::Def(def) = &part[0] else { panic!("{file}: does not start with def") };
    assert_eq!(format!("{def}.script"), file, "the program is named after its file");
    assert!(def.starts_with(name));
    let end = part.iter().position(|s| *s == Stmt::End).expect("an end");
    assert_eq!(part[end + 1..], [Stmt::Call(def.clone())], "{file}: the program is called after its end");
    assert_eq!(part.iter().filter(|s| matches!(s, Stmt::Def(_))).count(), 1);
    assert_eq!(part[1], Stmt::SetTcp([0.0, 0.0, tool_length_m, 0.0, 0.0, 0.0]), "{file}: set_tcp first");
    let ms = moves(part);
    assert_eq!(ms[0].0, MoveKind::J, "{file}: a movej to the approach pose");
    assert_eq!(ms[1].0, MoveKind::L, "{file}: a movel down to the start");
    assert_eq!(ms.last().unwrap().0, MoveKind::L, "{file}: a movel to retract");
    assert!(ms[2..ms.len() - 1].iter().all(|m| m.0 == MoveKind::P));
    // The extruder is off before the first move and after the last print move.
    let first_move = part.iter().position(|s| matches!(s, Stmt::Move { .. } | Stmt::MoveJoints { .. })).unwrap();
    assert!(part[..first_move].contains(&Stmt::AnalogOut(0, 0.0)));
    let last_p = part.iter().rposition(|s| matches!(s, Stmt::Move { kind: MoveKind::P, .. })).unwrap();
    assert!(part[last_p..end].contains(&Stmt::AnalogOut(0, 0.0)));
}

#[test]
fn programs_split_within_the_move_limit_at_travels_or_layer_changes_into_self_contained_parts_that_start_where_the_last_ended(
) {
    for limit in [2000usize, 300] {
        let robot = RobotOptions { max_moves_per_part: limit, ..Default::default() };
        let stage = tube();
        let mut split = 0;
        for parsed in scripts(stage, &urscript_only(robot.clone())) {
            let piece = &parsed.piece;
            let total: usize =
                parsed.parts.iter().map(|p| moves(p).iter().filter(|m| m.0 == MoveKind::P).count()).sum();
            let points = piece.points().count();
            assert!(
                total < points && total + 1 >= points - points / 100,
                "{}: {total} moves for {points} points",
                parsed.name
            );
            let n_parts = parsed.parts.len();
            assert!(n_parts >= total.div_ceil(limit), "{n_parts} parts");
            // Every split is before a travel (the flow already off) or at a layer change (the
            // part ends with the flow set to 0): the tube's strips always offer one.
            let program = shellflow_nodes::export::urscript::robot_program(piece, &parsed.name, &robot).unwrap();
            assert_eq!(program.splits.len() + 1, n_parts);
            for s in &program.splits {
                assert_ne!(s.kind, shellflow_nodes::export::urscript::PartEnd::InsideLayer, "{}: {s:?}", parsed.name);
            }
            for (k, (part, file)) in parsed.parts.iter().zip(&parsed.files).enumerate() {
                assert_eq!(file, &format!("{}_part{:02}.script", parsed.name, k + 1));
                check_part_layout(&parsed.name, file, part, robot.tool_length_mm / 1000.0);
                let ms = moves(part);
                let n_p = ms.iter().filter(|m| m.0 == MoveKind::P).count();
                assert!(n_p <= limit, "{file}: {n_p} moves");
                if k > 0 {
                    let prev = moves(&parsed.parts[k - 1]);
                    let last_print = prev[prev.len() - 2].1;
                    assert_eq!(ms[1].1, last_print, "{file} starts at the previous part's last pose");
                }
            }
            split += (parsed.parts.len() > 1) as usize;
        }
        assert!(split > 0, "no piece was split at {limit} moves");
    }
}

#[test]
fn approach_and_retract_move_along_t() {
    let robot = RobotOptions { plate_rotation: [0.3, -0.2, 1.0], ..Default::default() };
    let plate = robot.plate_rotation_in_base();
    let stage = enneper();
    for parsed in scripts(stage, &urscript_only(robot.clone())) {
        let piece = &parsed.piece;
        let pts: Vec<_> = piece.points().collect();
        let matched = match_points(piece, &robot, &parsed);
        for (k, part) in parsed.parts.iter().enumerate() {
            let ms = moves(part);
            let (approach, start) = (ms[0].1, ms[1].1);
            let (last, retract) = (ms[ms.len() - 2].1, ms[ms.len() - 1].1);
            let t_start = if k == 0 { pts[0].t } else { pts[*matched[k - 1].last().unwrap()].t };
            let t_end = pts[*matched[k].last().unwrap()].t;
            let d = pos(&approach) - pos(&start);
            assert!(
                (d - plate * t_start * 0.020).length() < 1e-6,
                "{}: approach {d} is not 20 mm along T",
                parsed.name
            );
            let d = pos(&retract) - pos(&last);
            assert!((d - plate * t_end * 0.020).length() < 1e-6, "{}: retract {d} is not 20 mm along T", parsed.name);
            let turn = angle_between(&rodrigues(rotvec(&approach)), &rodrigues(rotvec(&start)));
            assert!(
                turn < 1e-6,
                "{}: the joint move to the approach turns the tool {turn} rad from the start",
                parsed.name
            );
            assert_eq!(rotvec(&retract), rotvec(&last));
        }
    }
}

#[test]
fn a_build_plate_out_of_reach_fails_the_preflight_naming_piece_point_and_reason_and_a_flow_above_full_scale_is_an_error(
) {
    let far = ExportOptions {
        strict: true,
        ..urscript_only(RobotOptions { plate_origin_m: [1.3, 0.0, 0.0], ..Default::default() })
    };
    match export(tube(), &far) {
        Err(e @ ExportError::PreflightFailed { .. }) => {
            let text = e.to_string();
            eprintln!("{text}");
            let ExportError::PreflightFailed { pieces, total } = &e else { unreachable!() };
            assert_eq!(*total, tube().pieces.len());
            for (name, p) in pieces {
                assert!(!p.passed && !p.reachable, "{name}");
                assert!(text.contains(&format!("piece {name} (")), "the message names {name}");
            }
            assert!(text.contains("unreachable: wrist 1 would be"), "the reason in words: {text}");
            assert!(text.contains("point 0 at ("), "the pose by point and position: {text}");
            assert!(!text.contains("Preflight {"), "no debug text: {text}");
        }
        other => panic!("expected PreflightFailed, got {other:?}"),
    }
    let low = urscript_only(RobotOptions { flow_full_scale_mm3_s: 50.0, ..Default::default() });
    match export(tube(), &low) {
        Err(e @ ExportError::FlowAboveFullScale { .. }) => eprintln!("{e}"),
        other => panic!("expected FlowAboveFullScale, got {other:?}"),
    }
    for bad in [
        RobotOptions { max_blend_mm: -1.0, ..Default::default() },
        RobotOptions { analog_output: 2, ..Default::default() },
        RobotOptions { flow_threshold: 0.7, ..Default::default() },
        RobotOptions { plate_origin_m: [f64::NAN, 0.0, 0.0], ..Default::default() },
        RobotOptions { plate_rotation: [0.0, f64::INFINITY, 0.0], ..Default::default() },
    ] {
        assert!(matches!(export(tube(), &urscript_only(bad)), Err(ExportError::InvalidParameter { .. })));
    }
}

#[test]
fn the_first_tool_x_axis_follows_the_path_and_stays_perpendicular_to_the_tool_axis() {
    let robot = RobotOptions::default();
    let stage = enneper();
    for parsed in scripts(stage, &urscript_only(robot.clone())) {
        let piece = &parsed.piece;
        let pts: Vec<_> = piece.points().collect();
        let ms = moves(&parsed.parts[0]);
        let r: DMat3 = rodrigues(rotvec(&ms[1].1));
        let next = pts.iter().map(|p| p.position).find(|&p| p.distance(pts[0].position) > 1e-3).unwrap();
        let tangent = robot.plate_rotation_in_base() * (next - pts[0].position).normalize();
        let z = r.z_axis;
        let want = (tangent - z * tangent.dot(z)).normalize();
        assert!((r.x_axis - want).length() < 1e-6, "{}: first x {} but tangent {want}", parsed.name, r.x_axis);
    }
}
