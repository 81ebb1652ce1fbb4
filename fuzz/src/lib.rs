//! What every fuzz target shares: the memory bound. Each input runs under an allocation limit
//! of a stated factor of its size plus a fixed allowance, enforced by the global allocator
//! ([`cap`]): an allocation past it fails, the process aborts, and libFuzzer records the input
//! as a crash. So "no panic, no abort, memory bounded" is one check per input.
//!
//! This crate bounds and runs; what each target feeds to shellflow is in [`targets`] (shared
//! with the workspace test that replays the seeds under `cargo test`).

use std::alloc::System;

use cap::Cap;

pub mod targets;

#[global_allocator]
static ALLOCATOR: Cap<System> = Cap::new(System, usize::MAX);

/// The fixed allowance every input gets besides its factor (a few small tables, thread-local
/// buffers, the first growth of each vector).
pub const FIXED_ALLOWANCE: usize = 1 << 20;

/// Runs `f` with at most `per_byte` × `input_len` + [`FIXED_ALLOWANCE`] bytes more allocated
/// at any moment than before it; then lifts the limit again.
pub fn bounded<T>(input_len: usize, per_byte: usize, f: impl FnOnce() -> T) -> T {
    let allowance = input_len.saturating_mul(per_byte).saturating_add(FIXED_ALLOWANCE);
    ALLOCATOR.set_limit(ALLOCATOR.allocated().saturating_add(allowance)).expect("a limit above what is allocated");
    let out = f();
    ALLOCATOR.set_limit(usize::MAX).expect("lifting the limit");
    out
}
