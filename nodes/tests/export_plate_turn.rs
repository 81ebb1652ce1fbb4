//! A piece the arm cannot print where Orient placed it is turned on the build plate about the
//! plate's normal until its preflight passes (`RobotOptions::turn_on_plate`): the manifest names
//! the turn, and every exported file is of the turned piece, which assembles into the same model.

mod export_util;

use export_util::enneper;
use serde_json::Value;
use shellflow_nodes::export::{export, Export, ExportOptions, Format, RobotOptions};

/// The export of the Enneper D6 pieces with the plate `distance_m` off the base's axis, every
/// piece written whatever its preflight says.
fn export_at(distance_m: f64, turn_on_plate: bool) -> Export {
    let robot = RobotOptions { plate_origin_m: [distance_m, 0.0, 0.9], turn_on_plate, ..RobotOptions::default() };
    let opts = ExportOptions {
        formats: vec![Format::UrScript, Format::PrintPoints],
        robot,
        strict: false,
        ..Default::default()
    };
    export(enneper(), &opts).expect("the export runs")
}

fn file(e: &Export, path: &str) -> Value {
    let f = e.files.iter().find(|f| f.path.to_string_lossy().replace('\\', "/") == path).expect(path);
    serde_json::from_slice(&f.bytes).unwrap()
}

/// Every print point of `piece` carried into model coordinates by the manifest's
/// `print_to_model`.
fn model_points(e: &Export, piece: &str) -> Vec<[f64; 3]> {
    let manifest = file(e, "manifest.json");
    let entry = manifest["pieces"].as_array().unwrap().iter().find(|p| p["name"] == piece).unwrap();
    let m = &entry["print_to_model"];
    let r: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| m["rotation"][i][j].as_f64().unwrap()).collect()).collect();
    let t: Vec<f64> = (0..3).map(|i| m["translation"][i].as_f64().unwrap()).collect();
    let points = file(e, &format!("{piece}/{piece}_printpoints.json"));
    let points = points.as_object().unwrap();
    (0..points.len())
        .map(|k| {
            let p = &points[&k.to_string()]["point"];
            let p: Vec<f64> = (0..3).map(|i| p[i].as_f64().unwrap()).collect();
            std::array::from_fn(|i| (0..3).map(|j| r[i][j] * p[j]).sum::<f64>() + t[i])
        })
        .collect()
}

fn turn_of(e: &Export, piece: &str) -> f64 {
    let manifest = file(e, "manifest.json");
    let entry = manifest["pieces"].as_array().unwrap().iter().find(|p| p["name"] == piece).unwrap();
    entry["plate_turn_deg"].as_f64().unwrap()
}

#[test]
fn a_piece_out_of_reach_where_it_was_placed_is_turned_on_the_plate_until_its_preflight_passes_and_assembles_the_same() {
    // 1.05 m off the base's axis (0.65 m by default) the arm stretches straight to reach the
    // far side of most pieces as placed (measured: 4 of 6 fail); along their shorter side it
    // reaches.
    let distance = 1.05;
    let placed = export_at(distance, false);
    let failing: Vec<&String> = placed.preflight.iter().filter(|(_, p)| !p.passed).map(|(name, _)| name).collect();
    assert!(!failing.is_empty(), "some piece fails its preflight as placed, 1.05 m off the base's axis");
    let turned = export_at(distance, true);
    for (name, preflight) in &turned.preflight {
        assert!(preflight.passed, "{name}: {:?}", preflight.failures.first());
        let turn = turn_of(&turned, name);
        if failing.contains(&name) {
            assert!([90.0, 180.0, 270.0].contains(&turn), "{name} turned by {turn}°");
        } else {
            assert_eq!(turn, 0.0, "{name} passed as placed and stays there");
        }
        // The same print, turned: its points assemble into the same model.
        let (a, b) = (model_points(&placed, name), model_points(&turned, name));
        assert_eq!(a.len(), b.len(), "{name}");
        let worst =
            a.iter().zip(&b).map(|(p, q)| (0..3).map(|i| (p[i] - q[i]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
        assert!(worst < 1e-6, "{name}: a point assembles {worst} mm off");
    }
    eprintln!("{} of {} pieces turned on the plate, every preflight passes", failing.len(), turned.preflight.len());
}
