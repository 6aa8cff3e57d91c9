//! Coverage-guided fuzzing of the OFF reader: arbitrary bytes read as OFF; a mesh read must
//! validate and read back from what the writer makes of it (`holefill_fuzz::read_target`).
#![no_main]

use holefill::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(problem) = holefill_fuzz::read_target(Format::Off, data) {
        panic!("{problem}");
    }
});
