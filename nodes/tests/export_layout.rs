//! `RobotExport(layout: ...)`: where each piece's print points go. The default keeps every file
//! of a piece in its folder, named after it; `CompasSlicer` writes the same bytes where
//! compas_slicer's Grasshopper loader looks (`<piece>/output/out_printpoints.json`), moves no
//! other file, and the manifest lists the paths written. On the tube's pieces.
//!
//! `compas_slicer_layout_is_written_where_shellflow_export_dir_says` writes that export to
//! `$SHELLFLOW_EXPORT_DIR` (default `<tmp>/shellflow-export/tube-compas-slicer`); the Python spec
//! `tests/python/test_gh_loader.py` runs it and loads every piece with compas_slicer's own
//! `compas_slicer_ghpython.visualization.load_printpoints`.

mod export_util;

use std::collections::BTreeMap;
use std::path::PathBuf;

use export_util::tube;
use shellflow_nodes::export::{export, piece_name, ExportOptions, Layout};

/// Path (with `/`) to content, of the tube's export in `layout`.
fn files(layout: Layout) -> BTreeMap<String, Vec<u8>> {
    let opts = ExportOptions { layout, strict: false, ..ExportOptions::default() };
    let files = export(tube(), &opts).expect("export").files;
    files.into_iter().map(|f| (f.path.to_string_lossy().replace('\\', "/"), f.bytes)).collect()
}

#[test]
fn the_default_layout_names_print_points_after_their_piece() {
    assert_eq!(ExportOptions::default().layout, Layout::PerPiece);
    let files = files(Layout::PerPiece);
    for piece in &tube().pieces {
        let n = piece_name(piece);
        assert!(files.contains_key(&format!("{n}/{n}_printpoints.json")), "{n}");
        assert!(!files.contains_key(&format!("{n}/output/out_printpoints.json")), "{n}");
    }
}

#[test]
fn the_compas_slicer_layout_moves_the_print_points_and_nothing_else() {
    let per_piece = files(Layout::PerPiece);
    let compas = files(Layout::CompasSlicer);
    assert_eq!(per_piece.len(), compas.len());
    for piece in &tube().pieces {
        let n = piece_name(piece);
        let moved = compas.get(&format!("{n}/output/out_printpoints.json")).unwrap_or_else(|| panic!("{n}"));
        assert_eq!(moved, &per_piece[&format!("{n}/{n}_printpoints.json")], "{n}: the same print points");
        assert!(!compas.contains_key(&format!("{n}/{n}_printpoints.json")), "{n}: not written twice");
    }
    for (path, bytes) in &per_piece {
        if !path.ends_with("_printpoints.json") && path != "manifest.json" {
            assert_eq!(compas.get(path), Some(bytes), "{path} is where it was, unchanged");
        }
    }
}

#[test]
fn the_manifest_lists_the_paths_written_in_either_layout() {
    for layout in Layout::ALL {
        let files = files(layout);
        let manifest: serde_json::Value = serde_json::from_slice(&files["manifest.json"]).unwrap();
        let listed: Vec<&str> = manifest["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
        let written: Vec<&str> = files.keys().map(String::as_str).filter(|p| *p != "manifest.json").collect();
        let mut listed_sorted = listed.clone();
        listed_sorted.sort();
        assert_eq!(listed_sorted, written, "{layout:?}");
        for (piece, entry) in tube().pieces.iter().zip(manifest["pieces"].as_array().unwrap()) {
            let expected = layout.printpoints_path(&piece_name(piece)).to_string_lossy().replace('\\', "/");
            let files: Vec<&str> = entry["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
            assert!(files.contains(&expected.as_str()), "{layout:?}: {files:?}");
        }
    }
}

#[test]
fn layouts_have_names_for_graphs() {
    for layout in Layout::ALL {
        assert_eq!(Layout::from_name(layout.name()), Some(layout));
    }
    assert_eq!(Layout::from_name("compas_slicer"), None);
    assert_eq!(Layout::CompasSlicer.printpoints_path("V03"), PathBuf::from("V03/output/out_printpoints.json"));
}

#[test]
fn compas_slicer_layout_is_written_where_shellflow_export_dir_says() {
    let dir = std::env::var_os("SHELLFLOW_EXPORT_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shellflow-export").join("tube-compas-slicer"));
    let files = files(Layout::CompasSlicer);
    for (path, bytes) in &files {
        let p = dir.join(path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, bytes).unwrap();
    }
    eprintln!("{} files in {}", files.len(), dir.display());
}
