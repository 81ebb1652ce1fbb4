//! Looking at a stage's output: cut a generated Enneper surface (one D6) and render both sides'
//! patches and cuts to a PNG contact sheet (iso, top and front views).
//!
//! `cargo run --release --example render_partition -- [out.png] [order]`

use std::sync::Arc;

use shellflow_nodes::generate;
use shellflow_nodes::mesh::{BuildOptions, Family, SdqMesh};
use shellflow_nodes::partition::{side_scene, topological_cut};
use shellflow_nodes::render::{render_sheet, View};

fn main() {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "partition.png".to_string());
    let order: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(2);
    let raw = generate::enneper(order, 300.0, 8).expect("valid parameters");
    let mesh = Arc::new(SdqMesh::build(raw, &BuildOptions::default()).expect("an SDQ mesh"));
    let partition = topological_cut(&mesh, &Default::default()).expect("a feasible partition");
    let [u, v] = partition.patch_counts();
    println!(
        "Enneper order {order}: {} singular vertex, {u} patches on side U, {v} on side V",
        mesh.singularities.len()
    );
    for family in Family::BOTH {
        let scene = side_scene(&partition, family);
        let png = render_sheet(&scene, &[View::Iso, View::Top, View::Front], 3, 480, 400).expect("render");
        let path = out.replace(".png", &format!("_{}.png", family.name()));
        std::fs::write(&path, png).expect("write the PNG");
        println!("wrote {path}");
    }
}
