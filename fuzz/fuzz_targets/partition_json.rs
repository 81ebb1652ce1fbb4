//! A `partition.json` file's bytes through `read_partition_json` and the feasibility check: it
//! returns a value or an error, never panics, and stays within 16 bytes of memory per byte of input
//! (plus the fixed allowance).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    shellflow_fuzz::bounded(data.len(), 16, || shellflow_fuzz::targets::partition_json(data));
});
