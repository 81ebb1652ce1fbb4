//! Pictures of geometric partitions for looking at them: per case and strategy, one contact
//! sheet per side (iso, top, front, side views) with faces coloured by patch, the side's strip
//! edges thin, topological cuts thick red, geometric cuts thick black, shared (D2) edges cyan.
//! Written to `$SHELLFLOW_RENDER_DIR/geometric`, by default to `shellflow-renders/geometric` in the
//! system's temporary folder.

mod geometric_support;

use std::path::PathBuf;

use geometric_support as gs;
use shellflow_nodes::geometric::Strategy;
use shellflow_nodes::mesh::Family;
use shellflow_nodes::partition::{side_scene, Partition};
use shellflow_nodes::render::{render_sheet, View};

fn out_dir() -> PathBuf {
    let base = std::env::var_os("SHELLFLOW_RENDER_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shellflow-renders"));
    let dir = base.join("geometric");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes one sheet per side of `p`; cuts of `p` that `topo` does not have are drawn black.
fn save(name: &str, topo: &Partition, p: &Partition) {
    for side in Family::BOTH {
        let mut scene = side_scene(p, side);
        let before = &topo.side(side).cut;
        let same_mesh = topo.mesh.num_edges() == p.mesh.num_edges();
        for &e in &p.side(side).cut {
            if same_mesh && before.binary_search(&e).is_ok() {
                continue;
            }
            if !same_mesh {
                continue;
            }
            let [a, b] = p.mesh.edges[e as usize];
            scene.add_line(p.mesh.positions[a as usize], p.mesh.positions[b as usize], [0, 0, 0, 255], 3.5);
        }
        let png = render_sheet(&scene, &[View::Iso, View::Top, View::Front, View::Side], 2, 640, 480).unwrap();
        assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{name}: not a real picture");
        let path = out_dir().join(format!("{name}_{}.png", side.name()));
        std::fs::write(&path, png).unwrap();
        eprintln!("wrote {}", path.display());
    }
}

fn case(name: &str, mesh: shellflow_nodes::mesh::SdqMesh, gamma: f64) {
    let topo = gs::topo(mesh);
    for strategy in [Strategy::Paper, Strategy::Greedy] {
        let (p, sr, ar) = gs::pipeline(&topo, 500.0, gamma, strategy);
        gs::assert_constraints(name, &topo, &p, sr.d_q_factor * ar.d_q_factor, 500.0, Some(gamma));
        eprintln!(
            "{name} {strategy:?}: pieces {:?} (size cuts {:?}, angle cuts {:?}, refinements {})",
            ar.pieces,
            sr.cuts,
            ar.cuts,
            sr.refinements.len() + ar.refinements.len()
        );
        save(&format!("{name}_{}", strategy.name()), &topo, &p);
    }
}

#[test]
fn pictures_of_the_enneper_surface_at_1000_mm() {
    if let Some(path) = gs::data_file("enneper_d6.obj") {
        case("enneper_d6_1000mm_g90", gs::load_fit(&path, 1000.0), 90.0);
    }
}

#[test]
fn pictures_of_the_flat_bar_at_2000_mm() {
    if let Some(path) = gs::data_file("bar2d_flat.off") {
        case("bar2d_2000mm", gs::load_fit(&path, 2000.0), 90.0);
    }
}

#[test]
fn pictures_of_the_half_cylinder_at_gamma_90() {
    case("half_cylinder_300mm_g90", gs::build_fit(gs::generated("half_cylinder"), 300.0), 90.0);
}

#[test]
#[ignore = "more pictures, for looking at harder cases: cargo test --test geometric_render -- --ignored"]
fn pictures_of_harder_cases() {
    for (file, fit) in [("gnet1_annulus.obj", 2000.0), ("complete01_8xd6.obj", 1000.0), ("costa_genus1.obj", 1000.0)] {
        if let Some(path) = gs::data_file(file) {
            let stem = file.trim_end_matches(".obj");
            case(&format!("{stem}_{fit}mm_g90"), gs::load_fit(&path, fit), 90.0);
        }
    }
    case("torus_2000mm_g90", gs::build_fit(gs::generated("torus"), 2000.0), 90.0);
}
