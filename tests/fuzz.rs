//! Mutation fuzzing of the readers (OBJ, PLY, STL, OFF) and of `fill_holes`, `clean` and
//! `repair` on arbitrary index and position arrays.
//!
//! Each target starts from its seed corpus in `fuzz/corpus/<target>/` and runs mutations of
//! it (bit flips, byte and token insertions, deletions, splices, truncations, interesting
//! numbers written over digits) drawn from a fixed seed, for `FUZZ_SECONDS` seconds per
//! target (default: 8, the short pass of `make test`; `make fuzz` runs longer). An input that
//! panics, or whose output breaks an invariant, is written to `target/fuzz-crashes/` and
//! fails the test (an input that runs for more than 20 s is a hang: saved, and the test
//! process exits); a fixed crash becomes a file in the corpus (its regression test).
//! `FUZZ_SEED` changes the mutations. The executions per target are printed
//! (`--nocapture`). This is the stable pass that runs without coverage feedback; the
//! coverage-guided libFuzzer targets (nightly, `make fuzz`) live in `fuzz/` and share the
//! decoding and the invariants of `fuzz/src/lib.rs` with it (docs/HARDENING.md).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use holefill::io::{read_mesh_from_bytes, write_mesh_to_bytes, Format};

// the decoding of the inputs and the invariants, shared with the coverage-guided targets
#[path = "../fuzz/src/lib.rs"]
mod targets;
use targets::{mesh_target, read_target};

/// splitmix64: a small seeded generator (the mutations must be reproducible).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Numbers that find edge cases of parsers: counts at type limits, huge, tiny, signed.
const INTERESTING: &[&str] = &[
    "0", "-1", "1", "2", "3", "255", "256", "65535", "65536", "2147483647", "2147483648", "4294967295", "4294967296",
    "-2147483649", "1000000000000", "18446744073709551615", "99999999999999999999999", "1e308", "1e-308", "-0",
    "nan", "inf", "-inf", "1e9", "1e-12", "0x10", "+", "-", ".", "e", "1e", "//", "#",
];

/// Tokens of the four formats, inserted to reach deeper parser states.
const TOKENS: &[&str] = &[
    "v ", "vt ", "vn ", "f ", "/", "//", "o ", "g ", "usemtl ", "mtllib ", "\n", " ", "\r\n", "\t", "ply\n",
    "format ascii 1.0\n", "format binary_little_endian 1.0\n", "format binary_big_endian 1.0\n",
    "element vertex ", "element face ", "property float x\n", "property double y\n", "property uchar red\n",
    "property list uchar int vertex_indices\n", "property list uint8 uint32 vertex_index\n", "end_header\n",
    "comment ", "OFF\n", "COFF\n", "NOFF\n", "solid ", "facet normal ", "outer loop\n", "vertex ", "endloop\n",
    "endfacet\n", "endsolid\n",
];

/// One mutation of `data` (the corpus gives `pool`, other inputs to splice from).
fn mutate(rng: &mut Rng, data: &[u8], pool: &[Vec<u8>]) -> Vec<u8> {
    let mut out = data.to_vec();
    for _ in 0..1 + rng.below(4) {
        let n = out.len();
        match rng.below(9) {
            0 if n > 0 => {
                let i = rng.below(n);
                out[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                out[i] = rng.next() as u8;
            }
            2 if n > 0 => {
                let (a, len) = (rng.below(n), 1 + rng.below(16));
                out.drain(a..(a + len).min(n));
            }
            3 => {
                let tok = TOKENS[rng.below(TOKENS.len())].as_bytes();
                let at = rng.below(n + 1);
                out.splice(at..at, tok.iter().copied());
            }
            4 => {
                // write an interesting number over a run of digits (or anywhere)
                let num = INTERESTING[rng.below(INTERESTING.len())].as_bytes();
                let digits: Vec<usize> = (0..n).filter(|&i| out[i].is_ascii_digit()).collect();
                let at = if digits.is_empty() { rng.below(n + 1) } else { digits[rng.below(digits.len())] };
                let mut end = at;
                while end < n && (out[end].is_ascii_digit() || out[end] == b'.') {
                    end += 1;
                }
                out.splice(at..end, num.iter().copied());
            }
            5 if n > 0 => out.truncate(rng.below(n)),
            6 if n > 0 => {
                // duplicate a chunk (repeats lines, records)
                let (a, len) = (rng.below(n), 1 + rng.below(64));
                let chunk: Vec<u8> = out[a..(a + len).min(n)].to_vec();
                let at = rng.below(n + 1);
                out.splice(at..at, chunk);
            }
            7 if !pool.is_empty() => {
                let other = &pool[rng.below(pool.len())];
                let cut = rng.below(n + 1);
                let from = rng.below(other.len() + 1);
                out.truncate(cut);
                out.extend_from_slice(&other[from..]);
            }
            8 if n >= 4 => {
                // a 32-bit little-endian integer at a type limit (binary counts, indices)
                let v: u32 = [0, 1, u32::MAX, i32::MAX as u32, 0x8000_0000, 3, 0xffff][rng.below(7)];
                let i = rng.below(n - 3);
                out[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
            _ => {}
        }
    }
    out
}

fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("seed corpus {} missing: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let seeds: Vec<Vec<u8>> = files.iter().map(|p| std::fs::read(p).unwrap()).collect();
    assert!(!seeds.is_empty(), "seed corpus {} is empty", dir.display());
    seeds
}

/// Seconds one execution may take before the watchdog calls it a hang.
const HANG_SECONDS: u64 = 20;

/// Writes a failing input to `target/fuzz-crashes/<target>-<execution>`.
fn save_failure(name: &str, execution: u64, input: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-crashes");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}-{execution}"));
    std::fs::write(&path, input).unwrap();
    path
}

fn seconds() -> f64 {
    std::env::var("FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(8.0)
}

/// Runs `target` on every corpus input and then on mutations for the set time; saves and
/// reports the first input that panics or breaks an invariant.
fn fuzz(name: &str, target: impl Fn(&[u8]) -> Result<(), String>) {
    let seeds = corpus(name);
    let seed: u64 = std::env::var("FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut rng = Rng(seed ^ name.bytes().fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(b as u64)));
    let started = Instant::now();
    let deadline = started + Duration::from_secs_f64(seconds());
    // keep the panic hook quiet while inputs are expected to fail; the failure is reported below
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    // a watchdog: an input that runs for more than HANG_SECONDS is a hang, saved and reported
    let current = std::sync::Arc::new(std::sync::Mutex::new((0u64, Vec::new())));
    let watched = std::sync::Arc::clone(&current);
    let target_name = name.to_string();
    std::thread::spawn(move || {
        let mut last = u64::MAX;
        loop {
            std::thread::sleep(Duration::from_secs(HANG_SECONDS));
            let (count, input) = watched.lock().map(|g| g.clone()).unwrap_or_default();
            if count == last && count != u64::MAX {
                let path = save_failure(&target_name, count, &input);
                eprintln!("fuzz {target_name}: input {count} runs for over {HANG_SECONDS} s (a hang); saved to {}", path.display());
                std::process::exit(101);
            }
            last = count;
        }
    });
    let mut pool = seeds.clone();
    let mut executions = 0u64;
    let mut failure = None;
    let mut k = 0usize;
    loop {
        let input = if k < seeds.len() {
            seeds[k].clone()
        } else {
            if Instant::now() >= deadline {
                break;
            }
            let base = &pool[rng.below(pool.len())];
            mutate(&mut rng, base, &seeds)
        };
        k += 1;
        executions += 1;
        if let Ok(mut slot) = current.lock() {
            *slot = (executions, input.clone());
        }
        let outcome = catch_unwind(AssertUnwindSafe(|| target(&input)));
        let problem = match outcome {
            Ok(Ok(())) => None,
            Ok(Err(problem)) => Some(problem),
            Err(panic) => Some(format!(
                "panic: {}",
                panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default()
            )),
        };
        if let Some(problem) = problem {
            failure = Some((problem, input));
            break;
        }
        // inputs that passed feed later mutations (bounded, so that the pool stays varied)
        if pool.len() < 256 && input.len() < 1 << 16 && rng.below(8) == 0 {
            pool.push(input);
        }
    }
    if let Ok(mut slot) = current.lock() {
        slot.0 = u64::MAX; // done: the watchdog stands down
    }
    std::panic::set_hook(hook);
    println!("fuzz {name}: {executions} executions in {:.1} s", started.elapsed().as_secs_f64());
    if let Some((problem, input)) = failure {
        let path = save_failure(name, executions, &input);
        panic!("fuzz {name}: {problem} (input saved to {})", path.display());
    }
}

#[test]
fn fuzz_obj_reader() {
    fuzz("obj", |d| read_target(Format::Obj, d));
}

#[test]
fn fuzz_ply_reader() {
    fuzz("ply", |d| read_target(Format::Ply, d));
}

#[test]
fn fuzz_stl_reader() {
    fuzz("stl", |d| read_target(Format::Stl, d));
}

#[test]
fn fuzz_off_reader() {
    fuzz("off", |d| read_target(Format::Off, d));
}

#[test]
fn fuzz_fill_clean_repair_on_arrays() {
    fuzz("arrays", mesh_target);
}

/// Regression of the first crash of the `stl` target: an ASCII STL with a coordinate of
/// 1e308 read fine, but binary STL wrote it as float32 infinity, a file that did not read
/// back; the writer now refuses it in one line (the input is in the corpus).
#[test]
fn binary_stl_refuses_coordinates_beyond_float32() {
    let data = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/stl/crash_1e308_ascii.stl")).unwrap();
    let file = read_mesh_from_bytes(&data, Format::Stl).unwrap();
    let err = write_mesh_to_bytes(&file, Format::Stl, false).unwrap_err().to_string();
    assert!(err.contains("beyond the float32 range of binary STL"), "{err}");
    let ascii = write_mesh_to_bytes(&file, Format::Stl, true).unwrap();
    assert_eq!(read_mesh_from_bytes(&ascii, Format::Stl).unwrap().mesh.positions, file.mesh.positions);
}

/// Regression of the first hang of the `ply` target: an element without properties whose
/// count is 2^64 - 1 was read record by record, for ever; such records are skipped now (the
/// input is in the corpus).
#[test]
fn ply_skips_elements_without_properties_at_once() {
    let data = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/ply/hang_empty_element_2e64.ply")).unwrap();
    // the rest of the file is binary data under an ascii header: an error, in one line
    let err = read_mesh_from_bytes(&data, Format::Ply).unwrap_err().to_string();
    assert!(!err.contains('\n'), "{err}");
}
