//! Bakes the digest of the sources behind the node kinds into the crate (`SHELLFLOW_SOURCE_DIGEST`),
//! for the build id every node identity includes (`shellflow_nodes::BUILD_ID`).

#[path = "build/source_id.rs"]
mod source_id;

fn main() {
    let crate_dir = std::path::PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let (base, roots) = source_id::source_roots(&crate_dir);
    for root in &roots {
        println!("cargo:rerun-if-changed={}", root.display());
    }
    println!("cargo:rustc-env=SHELLFLOW_SOURCE_DIGEST={}", source_id::source_digest(&base, &roots));
}
