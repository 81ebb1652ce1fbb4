//! An OFF file's bytes through everything the `Import` node does with them: it returns a value or
//! an error, never panics, and stays within 64 bytes of memory per byte of input (plus the fixed
//! allowance).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    shellflow_fuzz::bounded(data.len(), 64, || shellflow_fuzz::targets::off_import(data));
});
