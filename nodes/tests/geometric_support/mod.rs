//! Helpers shared by the geometric partitioning tests: the test meshes (files and generators)
//! fitted to a size, the topological cut, the full size → angle pipeline, and the checks every
//! result must pass.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use shellflow_nodes::generate::{self, HeightShape};
use shellflow_nodes::geometric::{
    angle_cut, measure_partition, pca, size_cut, AngleOptions, AngleReport, SizeOptions, SizeReport, Strategy,
};
use shellflow_nodes::mesh::{BuildOptions, ImportOptions, RawMesh, SdqMesh};
use shellflow_nodes::partition::{check_feasibility, topological_cut, Partition, TopoOptions};

#[path = "../common/mod.rs"]
pub mod common;

pub const D_Q: u32 = 3;

/// A test mesh: a name and how to make it at a given size.
#[derive(Clone, Debug)]
pub enum Source {
    File(PathBuf),
    Generated(&'static str),
}

impl Source {
    pub fn name(&self) -> String {
        match self {
            Source::File(p) => p.file_stem().unwrap().to_string_lossy().into_owned(),
            Source::Generated(n) => format!("{n} (gen)"),
        }
    }

    /// The mesh scaled so its largest bounding-box extent is `fit_mm`.
    pub fn mesh(&self, fit_mm: f64) -> SdqMesh {
        match self {
            Source::File(p) => load_fit(p, fit_mm),
            Source::Generated(n) => build_fit(generated(n), fit_mm),
        }
    }
}

/// The generator meshes the tests use, by name.
pub fn generated(name: &str) -> RawMesh {
    match name {
        "enneper_d6" => generate::enneper(2, 1.0, 8),
        "enneper_d8" => generate::enneper(3, 1.0, 6),
        "ellipsoid_d2" => generate::ellipsoid_umbilic([3.0, 2.0, 1.0], 0.8, 10, 1.0),
        "catenoid" => generate::catenoid(1.0, 2.0, 24, 12),
        "torus" => generate::torus(3.0, 1.0, 32, 12),
        "half_cylinder" => generate::cylinder(1.0, 2.0, 180.0, 24, 16),
        "tube" => generate::cylinder(1.0, 3.0, 360.0, 24, 16),
        "flat" => generate::height_field(HeightShape::Flat, 20, 20, 1.0, 0.0),
        "saddle" => generate::height_field(HeightShape::Saddle, 20, 20, 1.0, 0.4),
        "dome" => generate::height_field(HeightShape::Dome, 20, 20, 1.0, 0.4),
        "wave" => generate::height_field(HeightShape::Wave, 24, 24, 1.0, 0.3),
        other => panic!("no generator {other}"),
    }
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

pub const GENERATED: [&str; 11] = [
    "enneper_d6",
    "enneper_d8",
    "ellipsoid_d2",
    "catenoid",
    "torus",
    "half_cylinder",
    "tube",
    "flat",
    "saddle",
    "dome",
    "wave",
];

/// Scales `raw` so its largest bounding-box extent is `fit_mm` and builds it.
pub fn build_fit(mut raw: RawMesh, fit_mm: f64) -> SdqMesh {
    raw.fit_mm(fit_mm);
    SdqMesh::build(raw, &BuildOptions::default()).expect("a valid SDQ mesh")
}

pub fn load_fit(path: &Path, fit_mm: f64) -> SdqMesh {
    common::load_with(path, &ImportOptions { fit_mm: Some(fit_mm), ..Default::default() })
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A mesh file by name: from the shared data folder, else the project's MIT copies; `None`
/// (with a note) when neither has it.
pub fn data_file(name: &str) -> Option<PathBuf> {
    common::sdq_file(name)
}

/// Every real mesh file: the shared folder's when present, else the project's copies.
pub fn data_files() -> Vec<PathBuf> {
    let dir = common::shared_dir("sdq").unwrap_or_else(|| common::repo_data().join("sdq"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
}

/// Every test mesh: the files, then the generators.
pub fn sources() -> Vec<Source> {
    let mut out: Vec<Source> = data_files().into_iter().map(Source::File).collect();
    out.extend(GENERATED.iter().map(|&n| Source::Generated(n)));
    out
}

pub fn topo(mesh: SdqMesh) -> Partition {
    let mesh = Arc::new(mesh);
    topological_cut(&mesh, &TopoOptions { d_q: D_Q, ..Default::default() }).expect("topological cut")
}

pub fn size_opts(box_mm: f64, strategy: Strategy) -> SizeOptions {
    SizeOptions { box_mm: [box_mm; 3], strategy, ..Default::default() }
}

pub fn angle_opts(gamma_deg: f64, box_mm: f64, strategy: Strategy) -> AngleOptions {
    AngleOptions { gamma_deg, strategy, box_mm: Some([box_mm; 3]), ..Default::default() }
}

/// Size cut then angle cut.
pub fn pipeline(
    topo: &Partition,
    box_mm: f64,
    gamma_deg: f64,
    strategy: Strategy,
) -> (Partition, SizeReport, AngleReport) {
    let (sized, sr) = size_cut(topo, &size_opts(box_mm, strategy)).unwrap_or_else(|e| panic!("size cut: {e}"));
    let (angled, ar) =
        angle_cut(&sized, &angle_opts(gamma_deg, box_mm, strategy)).unwrap_or_else(|e| panic!("angle cut: {e}"));
    (angled, sr, ar)
}

/// Every constraint of the paper's Section 3.2 on a geometric partition: topologically feasible
/// (`check_feasibility` with the D2 bound scaled by the refinements), every stack alternating
/// sides (checked from the geometry, independently of the check), every patch inside the box
/// along its principal axes, every patch's A_max ≤ γ (when given), and no edge cut on both sides
/// beyond what the topological partition `topo` shared (mapped through the refinements).
pub fn assert_constraints(
    what: &str,
    topo: &Partition,
    p: &Partition,
    d_q_factor: u32,
    box_mm: f64,
    gamma_deg: Option<f64>,
) {
    let report = check_feasibility(p, D_Q * d_q_factor);
    assert!(
        report.is_feasible(),
        "{what}: not feasible: {:?}",
        report.problems.iter().take(5).map(|x| x.to_string()).collect::<Vec<_>>()
    );
    common::assert_stacks_alternate(what, p);
    let bounds = pca::sorted_box([box_mm; 3]);
    for (k, side) in measure_partition(p).iter().enumerate() {
        for (i, m) in side.iter().enumerate() {
            assert!(
                pca::fits(&m.extents_mm, &bounds),
                "{what}: side {k} patch {i} ({} faces) measures {:?} mm, box {box_mm}",
                m.faces,
                m.extents_mm
            );
            if let Some(g) = gamma_deg {
                assert!(
                    pca::within(m.angle_variation_deg, g),
                    "{what}: side {k} patch {i} ({} faces) has A_max {:.2}° > γ {g}°",
                    m.faces,
                    m.angle_variation_deg
                );
            }
        }
    }
    // Shared edges: only those the topological cut shared (as many, times the refinement).
    assert_eq!(
        p.shared_edges.len(),
        topo.shared_edges.len() * d_q_factor as usize,
        "{what}: the geometric cuts share edges with the other side"
    );
}
