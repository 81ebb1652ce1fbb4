//! An OFF file's bytes through everything the `Import` node does with them (read, fit, weld,
//! validate): it returns a mesh or an error, never panics, and stays within 64 bytes of memory
//! per byte of input (plus the fixed allowance).
#![no_main]

use libfuzzer_sys::fuzz_target;
use shellflow_nodes::mesh::{import, ImportOptions, MeshFormat};

fuzz_target!(|data: &[u8]| {
    let options = ImportOptions { fit_mm: Some(300.0), ..ImportOptions::default() };
    let result = shellflow_fuzz::bounded(data.len(), 64, || import(data, MeshFormat::Off, &options));
    if let Err(e) = result {
        let _ = e.to_string();
    }
});
