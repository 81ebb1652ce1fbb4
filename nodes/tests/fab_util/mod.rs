//! Helpers of the fabrication specs: the meshes they run on (shared data, the project's MIT
//! copies, generators), the whole fabrication chain in one call, and where pictures go.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use shellflow_nodes::fab::{
    self, FabError, FabricatedPieces, Layout, OffsetOptions, OrientOptions, OrientedPieces, PathOptions, PathSet,
    RibOptions, Shells, SupportOptions, SupportedPieces, ToleranceOptions,
};
use shellflow_nodes::generate;
use shellflow_nodes::geometric::{angle_cut, size_cut, AngleOptions, SizeOptions};
use shellflow_nodes::mesh::{BuildOptions, ImportOptions, SdqMesh};
use shellflow_nodes::partition::{topological_cut, TopoOptions};

#[path = "../common/mod.rs"]
pub mod common;

/// Every stage's output.
pub struct Chain {
    pub layout: Layout,
    pub paths: PathSet,
    pub shells: Shells,
    pub gaps: Shells,
    pub oriented: OrientedPieces,
    pub supported: SupportedPieces,
    pub fab: FabricatedPieces,
}

/// All options of the chain.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    pub paths: PathOptions,
    pub offset: OffsetOptions,
    pub tolerance: ToleranceOptions,
    pub orient: OrientOptions,
    pub support: SupportOptions,
    pub ribs: RibOptions,
}

/// Runs every stage from a layout.
pub fn run_layout(layout: Layout, o: &Options) -> Result<Chain, FabError> {
    let paths = fab::paths(&layout, &o.paths)?;
    let shells = fab::offset(&paths, &o.offset)?;
    let gaps = fab::tolerance(&shells, &o.tolerance)?;
    let oriented = fab::orient(&gaps, &o.orient)?;
    let supported = fab::support(&oriented, &o.support)?;
    let fab = fab::ribs(&supported, &o.ribs)?;
    Ok(Chain { layout, paths, shells, gaps, oriented, supported, fab })
}

/// The topological cut, then every stage.
pub fn run(mesh: SdqMesh, o: &Options) -> Chain {
    let mesh = Arc::new(mesh);
    let p = topological_cut(&mesh, &TopoOptions::default()).expect("topological cut");
    run_layout(Layout::from_partition(&p), o).expect("fabrication chain")
}

/// The topological cut, the size cut (default box) and the angle cut at `gamma_deg` (the
/// paper's rules), as a layout.
pub fn cut(mesh: SdqMesh, gamma_deg: f64) -> Layout {
    let mesh = Arc::new(mesh);
    let p = topological_cut(&mesh, &TopoOptions::default()).expect("topological cut");
    let (p, _) = size_cut(&p, &SizeOptions::default()).expect("size cut");
    let (p, _) = angle_cut(&p, &AngleOptions { gamma_deg, ..Default::default() }).expect("angle cut");
    Layout::from_partition(&p)
}

/// [`cut`], then every stage.
pub fn run_cut(mesh: SdqMesh, gamma_deg: f64, o: &Options) -> Chain {
    run_layout(cut(mesh, gamma_deg), o).expect("fabrication chain")
}

/// A mesh file fitted to `fit_mm`.
pub fn load_fit(path: &std::path::Path, fit_mm: f64) -> SdqMesh {
    common::load_with(path, &ImportOptions { fit_mm: Some(fit_mm), ..Default::default() }).unwrap()
}

/// The shared SDQ meshes (when present) and the project's copies, sorted by name; copies of a
/// shared file are left out.
pub fn mesh_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = Vec::new();
    if let Some(dir) = common::shared_dir("sdq") {
        for e in std::fs::read_dir(dir).unwrap() {
            files.push(e.unwrap().path());
        }
    }
    for e in std::fs::read_dir(common::repo_data().join("sdq")).unwrap() {
        let p = e.unwrap().path();
        if !files.iter().any(|f| f.file_name() == p.file_name()) {
            files.push(p);
        }
    }
    files.sort_by_key(|p| p.file_name().map(|n| n.to_owned()));
    files
}

/// The Enneper D6 test mesh: the shared file fitted to 300 mm, or (without the shared data)
/// the generator's order-2 surface at the same size.
pub fn enneper_d6() -> (String, SdqMesh) {
    if let Some(p) = common::shared_file("sdq/enneper_d6.obj") {
        return ("enneper_d6.obj".into(), load_fit(&p, 300.0));
    }
    eprintln!("note: enneper_d6.obj not found, using the generated order-2 Enneper surface");
    ("enneper(2, 300, 8)".into(), build(generate::enneper(2, 300.0, 8).unwrap()))
}

pub fn build(raw: shellflow_nodes::mesh::RawMesh) -> SdqMesh {
    SdqMesh::build(raw, &BuildOptions::default()).unwrap()
}

/// Generated surfaces at printable sizes.
pub fn generated() -> Vec<(&'static str, SdqMesh)> {
    use generate::HeightShape;
    vec![
        ("enneper2", build(generate::enneper(2, 300.0, 6).unwrap())),
        ("enneper3", build(generate::enneper(3, 300.0, 5).unwrap())),
        ("ellipsoid_d2", build(generate::ellipsoid_umbilic([3.0, 2.0, 1.0], 0.7, 8, 250.0).unwrap())),
        ("catenoid", build(generate::catenoid(60.0, 150.0, 32, 12).unwrap())),
        ("torus", build(generate::torus(120.0, 45.0, 36, 16).unwrap())),
        ("tube", build(generate::cylinder(60.0, 200.0, 360.0, 32, 16).unwrap())),
        ("vault", build(generate::cylinder(100.0, 240.0, 180.0, 20, 16).unwrap())),
        ("saddle", build(generate::height_field(HeightShape::Saddle, 16, 16, 300.0, 80.0).unwrap())),
        ("wave", build(generate::height_field(HeightShape::Wave, 20, 20, 300.0, 60.0).unwrap())),
    ]
}

/// Where pictures go: `shellflow-renders/fab` in the system temp folder or `$SHELLFLOW_RENDER_DIR/fab`.
pub fn render_dir() -> PathBuf {
    let base = std::env::var_os("SHELLFLOW_RENDER_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shellflow-renders"));
    let dir = base.join("fab");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The resolutions the opt-in timing tests run at: `$SHELLFLOW_FAB_PERF_SIZES` (comma-separated,
/// per sector side; faces = 6 r²), else about 10k, 100k and 1M quads.
pub fn perf_sizes() -> Vec<u32> {
    std::env::var("SHELLFLOW_FAB_PERF_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![41, 129, 408])
}

/// The timing tests' Enneper D6 surface at resolution `r`, scaled so that its quads are about
/// 6 mm at every size (three 2 mm layers per strip): the same work per quad.
pub fn perf_mesh(r: u32) -> SdqMesh {
    // 300 mm at resolution 8 gives quads of about 15 mm.
    let size = 300.0 * (r as f64 / 8.0) * (6.0 / 15.0);
    build(generate::enneper(2, size, r).unwrap())
}
