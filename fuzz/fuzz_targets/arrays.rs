//! Coverage-guided fuzzing of `fill_holes`, `clean` and `repair` on arbitrary index and
//! position arrays decoded from the bytes (`holefill_fuzz::mesh_target`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(problem) = holefill_fuzz::mesh_target(data) {
        panic!("{problem}");
    }
});
