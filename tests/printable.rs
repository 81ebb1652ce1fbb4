//! Printable by construction: the pieces the export accepts, measured from the exported files by
//! an outside oracle (`tests/oracle`), meet the physical bounds (tilt, plate, tool body clear of
//! the printed material, turns); the ones that do not are refused by name, and no mesh refuses
//! more pieces than its known count below.

mod oracle;

use std::path::{Path, PathBuf};
use std::process::Command;

fn run_graph(dir: &Path, graph: &str) -> std::process::Output {
    std::fs::write(dir.join("g.ron"), graph).unwrap();
    Command::new(env!("CARGO_BIN_EXE_shellflow"))
        .current_dir(dir)
        .args(["run", "g.ron", "--no-cache"])
        .output()
        .unwrap()
}

/// Measures an export folder: `SHELLFLOW_MEASURE=folder cargo test --test printable -- --ignored`.
#[test]
#[ignore]
fn measure_folder() {
    let Some(folder) = std::env::var_os("SHELLFLOW_MEASURE").map(PathBuf::from) else {
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "printable: measure_folder measures SHELLFLOW_MEASURE=folder; none given, nothing measured"
        );
        return;
    };
    let e = oracle::load(&folder);
    eprintln!("tilt {:?}", oracle::max_tilt(&e));
    eprintln!("tool {:?}", oracle::tool_check(&e));
    eprintln!("motion {:?}", oracle::motion(&e));
    eprintln!("same-side beads within 0.5 mm {:?}", oracle::same_side_overlap(&e, 0.5));
    eprintln!("screws whose 3 mm ring is not on both walls {:?}", oracle::screws_outside(&e, 3.0, 10.0));
    eprintln!("wall distance (7.5 ± 0.5 mm expected) {:?}", oracle::wall_thickness(&e, 7.5, 0.5));
    eprintln!("U (continuous side) rib samples on air {:?}", oracle::ribs_on_air(&e, |piece, _| piece.side == "U"));
    eprintln!("rib drift (mm, samples) {:?}", oracle::rib_drift(&e));
}

/// The distance between the two sides' walls the default chain builds: `thickness_mm − nozzle_mm`
/// (10 − 2.5 mm), within ±0.5 mm.
const WALL_DISTANCE_MM: f64 = 7.5;
/// The share of wall samples allowed off that distance (thicker, never thinner): where a coarse
/// face's interpolated normals fan out the walls part by up to 1.4 mm (costa: 2.4 % of the samples).
const WALLS_OUTSIDE_SHARE: f64 = 0.03;

/// The default chain after `mesh_node` (strict off, so every piece is exported and measured).
fn chain(mesh_node: &str) -> String {
    format!(
        r#"Graph(
    version: 1,
    nodes: {{
        "m":       {mesh_node},
        "topo":    TopologicalCut(mesh: "m"),
        "size":    SizeCut(partition: "topo"),
        "angle":   AngleCut(partition: "size", gamma_deg: 90.0),
        "paths":   Paths(partition: "angle"),
        "offset":  Offset(paths: "paths"),
        "gaps":    Tolerance(shells: "offset", side: V),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "out", model: "m", strict: false),
    }},
)"#
    )
}

/// The pieces the export wrote without listing a failed check (with `strict: false` every
/// piece is written and the failures are listed in the manifest).
fn accepted(mut e: oracle::Export) -> (oracle::Export, Vec<String>) {
    let failing: Vec<String> = e.manifest["check_failures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["piece"].as_str().unwrap().to_string())
        .collect();
    e.pieces.retain(|p| !failing.contains(&p.name));
    (e, failing)
}

struct Measured {
    accepted: usize,
    refused: usize,
    overlap_mm: f64,
    screws_outside: usize,
}

/// Runs the chain on `mesh_node` and measures, with the oracle, the pieces the export accepted:
/// the print direction within 60° of vertical, no part of the tool below the plate nor any
/// printed bead inside it at poses sampled along every move, and while extruding no turn of the tool over 45° between poses nor
/// faster than 90°/s; the two sides' ribs at least `gap_mm` (1 mm) apart, the first layer's
/// rib beads on support, the continuous side's rib beads each on the layer below, no rib layer
/// more than half a bead off the one under it, and the walls `WALL_DISTANCE_MM` apart (thinner
/// nowhere, thicker on at most `WALLS_OUTSIDE_SHARE` of the samples). Returns the counts, the same-side bead overlap (the length of beads
/// within 0.5 mm of another same-side piece's bead on the assembled model) and the screws whose
/// ring is not on both walls.
fn accepted_pieces_are_printable(mesh_node: &str) -> Measured {
    accepted_pieces_in(tempfile::tempdir().unwrap().path(), mesh_node)
}

/// [`accepted_pieces_are_printable`] with the graph in `dir`.
fn accepted_pieces_in(dir: &Path, mesh_node: &str) -> Measured {
    let out = run_graph(dir, &chain(mesh_node));
    assert!(out.status.success(), "{mesh_node}: {}", String::from_utf8_lossy(&out.stderr));
    let (e, failing) = accepted(oracle::load(&dir.join("out")));
    let (tilt, worst) = oracle::max_tilt(&e);
    assert!(tilt <= 60.0 + 1e-3, "{mesh_node}: piece {worst} tilts {tilt:.2}° from vertical");
    let tool = oracle::tool_check(&e);
    assert!(tool.lowest_z_mm >= -1e-6, "{mesh_node}: the tool reaches {:.2} mm below the plate", -tool.lowest_z_mm);
    assert_eq!(tool.poses_in_material, 0, "{mesh_node}: the tool body inside printed material: {tool:?}");
    let motion = oracle::motion(&e);
    assert!(motion.max_extruding_step_deg <= 45.0 + 1e-3, "{mesh_node}: {motion:?}");
    assert!(motion.max_rate_deg_s <= 90.0 * 1.001, "{mesh_node}: {motion:?}");
    assert_eq!(motion.stops_with_flow, 0, "{mesh_node}: no move stops (r = 0) with the flow on: {motion:?}");
    let (overlap_mm, pair) = oracle::same_side_overlap(&e, 0.5);
    let (screws_outside, screws) = oracle::screws_outside(&e, 3.0, 10.0);
    let rib_clearance = oracle::rib_clearance(&e).unwrap_or(f64::INFINITY);
    assert!(
        rib_clearance >= 1.0 - 0.05,
        "{mesh_node}: the two sides' ribs keep {rib_clearance:.2} mm apart (gap_mm 1)"
    );
    let (ribs_on_air, rib_samples) = oracle::first_layer_ribs_on_air(&e);
    assert_eq!(ribs_on_air, 0, "{mesh_node}: {ribs_on_air} of {rib_samples} first-layer rib samples over air");
    // The continuous side's ribs (U in the default chain) stand on the layer below on every
    // layer; the interrupted side's resume above its slots, which is the interlock.
    let (continuous_on_air, continuous_samples) = oracle::ribs_on_air(&e, |piece, _| piece.side == "U");
    assert_eq!(continuous_on_air, 0, "{mesh_node}: {continuous_on_air} of {continuous_samples} U rib samples over air");
    let (drift, _) = oracle::rib_drift(&e);
    assert!(drift <= 0.5 * 2.5 + 1e-3, "{mesh_node}: a rib layer lies {drift:.2} mm off the one under it");
    let walls = oracle::wall_thickness(&e, WALL_DISTANCE_MM, 0.5);
    assert!(
        walls.least_mm >= WALL_DISTANCE_MM - 0.5,
        "{mesh_node}: the walls come within {:.2} mm: {walls:?}",
        walls.least_mm
    );
    let walls_outside = walls.outside as f64 / walls.samples.max(1) as f64;
    assert!(
        walls_outside <= WALLS_OUTSIDE_SHARE,
        "{mesh_node}: {:.1} % of the wall samples are off 7.5 ± 0.5 mm: {walls:?}",
        100.0 * walls_outside
    );
    let mut refused = failing;
    refused.sort();
    refused.dedup();
    eprintln!(
        "{mesh_node}: {} pieces accepted (max tilt {tilt:.1}°, tool ≥ {:.1} mm above the plate, {} of {} sampled poses with printed material inside the tool ({} of them extruding), turns ≤ {:.1}° and {:.1}°/s, {overlap_mm:.1} mm of same-side beads within 0.5 mm {pair}, {screws_outside} of {screws} screws without a 3 mm ring on both walls, ribs ≥ {rib_clearance:.2} mm apart, {ribs_on_air} of {rib_samples} first-layer rib samples and {continuous_on_air} of {continuous_samples} U rib samples over air, rib layers ≤ {drift:.2} mm off the one under, walls {:.2}–{:.2} mm apart ({:.2} % off 7.5 ± 0.5)), {} refused",
        e.pieces.len(),
        tool.lowest_z_mm,
        tool.poses_in_material,
        tool.samples,
        tool.extruding_in_material,
        motion.max_extruding_step_deg,
        motion.max_rate_deg_s,
        walls.least_mm,
        walls.most_mm,
        100.0 * walls_outside,
        refused.len()
    );
    Measured { accepted: e.pieces.len(), refused: refused.len(), overlap_mm, screws_outside }
}

#[test]
fn every_piece_of_the_default_enneper_is_accepted_and_measures_printable() {
    let m = accepted_pieces_are_printable("Enneper(order: 2, size_mm: 300.0, resolution: 8)");
    assert_eq!((m.accepted, m.refused), (6, 0));
    assert_eq!(m.overlap_mm, 0.0, "no two same-side pieces print the same seam");
    assert_eq!(m.screws_outside, 0, "every screw's ring lies on both walls");
}

#[test]
fn the_pieces_the_export_accepts_on_the_d2_ellipsoid_and_a_real_mesh_measure_printable() {
    let node = "EllipsoidUmbilic(resolution: 12)";
    let m = accepted_pieces_are_printable(node);
    assert!(m.refused <= known_refusals(node), "the D2 ellipsoid: {} pieces refused", m.refused);
    assert_eq!(m.overlap_mm, 0.0);
    match shared("sdq/six_2xd6.off") {
        Some(path) => {
            let m = accepted_pieces_are_printable(&format!("Import(path: \"{path}\", fit_mm: 300.0)"));
            assert!(m.refused <= known_refusals("six_2xd6.off"), "six: {} pieces refused", m.refused);
            assert_eq!((m.overlap_mm, m.screws_outside), (0.0, 0));
        }
        None => skipped("sdq/six_2xd6.off"),
    }
}

/// The pieces the default chain refuses at fit 300 mm, at most, per generator or shared mesh
/// (measured; none listed is none): costa, one piece (V24) whose layer runs down into a valley
/// and back up, so the tool body (40 mm radius, 25 mm up) meets the layer's far arm at one
/// sampled pose where leaning by up to 45° does not clear it; wave_cablenet, one (V00) where the
/// layer folds sharply and its own bead lies just above the nozzle cone.
fn known_refusals(mesh: &str) -> usize {
    known_in(mesh, &[("costa_genus1.obj", 1), ("wave_cablenet.obj", 1)])
}

/// The rest of the meshes (a few minutes more): `SHELLFLOW_FULL_MATRIX=1`.
#[test]
fn with_the_full_matrix_the_accepted_pieces_of_every_other_generator_and_shared_mesh_measure_printable_and_no_more_are_refused_than_known(
) {
    use std::io::Write;
    if std::env::var_os("SHELLFLOW_FULL_MATRIX").is_none_or(|v| v != "1") {
        let _ = writeln!(
            std::io::stderr(),
            "printable: the other generators and shared meshes run with SHELLFLOW_FULL_MATRIX=1"
        );
        return;
    }
    for node in
        ["Torus()", "Catenoid()", "EllipsoidUmbilic(resolution: 8)", "Enneper(order: 3, size_mm: 300.0, resolution: 8)"]
    {
        let m = accepted_pieces_are_printable(node);
        assert!(m.refused <= known_refusals(node), "{node}: {} pieces refused", m.refused);
        assert_eq!((m.overlap_mm, m.screws_outside), (0.0, 0), "{node}");
    }
    // Every other shared SDQ mesh at fit 300 mm.
    for name in SHARED_MESHES.iter().filter(|n| !["six_2xd6.off", "costa_genus1.obj"].contains(n)) {
        match shared(&format!("sdq/{name}")) {
            Some(path) => {
                let m = accepted_pieces_are_printable(&format!("Import(path: \"{path}\", fit_mm: 300.0)"));
                assert!(m.refused <= known_refusals(name), "{name}: {} pieces refused", m.refused);
                assert_eq!((m.overlap_mm, m.screws_outside), (0.0, 0), "{name}");
            }
            None => skipped(name),
        }
    }
    if let Some(path) = shared("sdq/costa_genus1.obj") {
        let m = accepted_pieces_are_printable(&format!("Import(path: \"{path}\", fit_mm: 300.0)"));
        assert_eq!((m.overlap_mm, m.screws_outside), (0.0, 0), "costa");
        assert!(m.refused <= known_refusals("costa_genus1.obj"), "costa: {} pieces refused", m.refused);
    }
}

/// The shared SDQ meshes (`sdq/` of the shared data).
const SHARED_MESHES: [&str; 10] = [
    "enneper_d6.obj",
    "six_2xd6.off",
    "costa_genus1.obj",
    "conical1.obj",
    "evolute_tube.obj",
    "gnet1_annulus.obj",
    "complete01_8xd6.obj",
    "inspired_conjugate.off",
    "wave_cablenet.obj",
    "bar2d_flat.off",
];

/// At fit 1,000 mm, every shared mesh and every generator (saved, then imported with `fit_mm`):
/// every accepted piece measured printable, and no more refused than known. Several
/// minutes in a release build: `cargo test --release --test printable -- --ignored at_fit_1000`.
#[test]
#[ignore]
fn at_fit_1000_mm_the_accepted_pieces_of_every_generator_and_shared_mesh_measure_printable_and_no_more_are_refused_than_known(
) {
    for generator in [
        "Torus",
        "Catenoid",
        "EllipsoidUmbilic(resolution: 8",
        "EllipsoidUmbilic(resolution: 12",
        "Enneper(order: 2, size_mm: 300.0, resolution: 8",
        "Enneper(order: 3, size_mm: 300.0, resolution: 8",
    ] {
        let dir = tempfile::tempdir().unwrap();
        let node = if generator.contains('(') {
            format!("{generator}, save: \"m.obj\")")
        } else {
            format!("{generator}(save: \"m.obj\")")
        };
        let out = run_graph(dir.path(), &format!("Graph(version: 1, nodes: {{ \"m\": {node} }})"));
        assert!(out.status.success(), "{generator}: {}", String::from_utf8_lossy(&out.stderr));
        let m = accepted_pieces_in(dir.path(), "Import(path: \"m.obj\", fit_mm: 1000.0)");
        assert!(m.refused <= known_refusals_at_1000(generator), "{generator} at 1000 mm: {} pieces refused", m.refused);
        assert_eq!((m.overlap_mm, m.screws_outside), (0.0, 0), "{generator} at 1000 mm");
    }
    for name in SHARED_MESHES {
        match shared(&format!("sdq/{name}")) {
            Some(path) => {
                let m = accepted_pieces_are_printable(&format!("Import(path: \"{path}\", fit_mm: 1000.0)"));
                assert!(m.refused <= known_refusals_at_1000(name), "{name} at 1000 mm: {} pieces refused", m.refused);
                assert_eq!((m.overlap_mm, m.screws_outside), (0.0, 0), "{name} at 1000 mm");
            }
            None => skipped(name),
        }
    }
}

/// [`known_refusals`] at fit 1,000 mm (generators by the start of their node): one piece each of
/// six (U03) and of wave_cablenet (V12), whose layers run down into a valley 50 mm deep and back
/// up: the tool body meets the far arm between sampled points, and on six the lean that clears
/// it turns the tool by 56° between two poses.
fn known_refusals_at_1000(mesh: &str) -> usize {
    known_in(mesh, &[("six_2xd6.off", 1), ("wave_cablenet.obj", 1)])
}

/// The count `known` lists for `mesh`, 0 where it lists none.
fn known_in(mesh: &str, known: &[(&str, usize)]) -> usize {
    known.iter().find(|(name, _)| *name == mesh).map_or(0, |&(_, n)| n)
}

/// A shared mesh's path (forward slashes, for a graph file), if the shared data is here.
fn shared(name: &str) -> Option<String> {
    let root = std::env::var_os("SHELLFLOW_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let path = root.join(name);
    path.is_file().then(|| path.to_string_lossy().replace('\\', "/"))
}

fn skipped(name: &str) {
    use std::io::Write;
    assert!(std::env::var_os("SHELLFLOW_REQUIRE_SHARED_DATA").is_none_or(|v| v != "1"), "shared file {name} missing");
    let _ = writeln!(std::io::stderr(), "printable: shared file {name} not found, its measurement skips");
}
