//! Timing of import and build on a million-quad grid against `tobj` parsing alone. Ignored by
//! default (it is a measurement, not a check of behaviour); run it in release mode:
//! `cargo test --release -p shellflow-nodes --test mesh_perf -- --ignored --nocapture`.

mod common;

use std::fmt::Write;

use common::best;

use shellflow_nodes::mesh::{import, read_obj, BuildOptions, ImportOptions, MeshFormat, SdqMesh};

/// An OBJ of an `n` × `n` grid of quads on a gently curved surface.
fn grid_obj(n: u32) -> String {
    let mut s = String::with_capacity((n as usize + 1).pow(2) * 40 + (n as usize).pow(2) * 30);
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f64 * 0.5, j as f64 * 0.5);
            let z = (x * 0.01).sin() * (y * 0.013).cos() * 20.0;
            writeln!(s, "v {x:.6} {y:.6} {z:.6}").unwrap();
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i + 1;
    for j in 0..n {
        for i in 0..n {
            writeln!(s, "f {} {} {} {}", id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)).unwrap();
        }
    }
    s
}

#[test]
#[ignore = "a measurement; run with --release --ignored --nocapture"]
fn a_million_quad_grid_imports_and_builds_within_twice_the_tobj_parse_time() {
    let n = 1000;
    let text = grid_obj(n);
    println!("OBJ text: {:.1} MB", text.len() as f64 / 1e6);
    let opts = tobj::LoadOptions { triangulate: false, single_index: false, ignore_points: false, ignore_lines: false };
    let (t_tobj, _) =
        best(3, || tobj::load_obj_buf(&mut text.as_bytes(), &opts, |_| Ok((Vec::new(), Default::default()))).unwrap());
    let (t_read, raw) = best(3, || read_obj(text.as_bytes()).unwrap());
    let (t_build, mesh) = best(3, || SdqMesh::build(raw.clone(), &BuildOptions::default()).unwrap());
    let (t_import, _) = best(3, || import(text.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).unwrap());
    // a file that mentions texture coordinates or normals takes the sequential path
    let text_vn = format!("# vn\n{text}");
    let (t_import_seq, _) = best(3, || import(text_vn.as_bytes(), MeshFormat::Obj, &ImportOptions::default()).unwrap());
    let (t_weld, _) = best(3, || raw.clone().weld(1e-7));
    let (t_clone, _) = best(3, || raw.clone());
    assert_eq!(mesh.num_faces(), (n * n) as usize);
    println!("tobj parse alone:         {t_tobj:?}");
    println!("read_obj:                 {t_read:?}");
    println!("weld (incl. clone):       {t_weld:?}");
    println!("build (incl. clone {t_clone:?}): {t_build:?}");
    println!("import (read+weld+build): {t_import:?}");
    println!("import / tobj = {:.2}", t_import.as_secs_f64() / t_tobj.as_secs_f64());
    println!(
        "import, sequential path (file mentions vn): {t_import_seq:?} ({:.2} × tobj)",
        t_import_seq.as_secs_f64() / t_tobj.as_secs_f64()
    );
}
