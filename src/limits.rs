//! The memory guard of the readers: a file whose size or whose header's record counts need
//! more memory than the limit is refused with one line before it is read in full (counts
//! that the file cannot even hold are the reader's to refuse, as truncated).
//!
//! The limit is `HOLEFILL_MAX_MEMORY` (bytes, or with a `K`, `M`, `G` or `T` suffix; the
//! command line's `--max-memory` sets it) or, when unset, the machine's physical memory.
//! The estimate is the file's bytes plus [`BYTES_PER_VERTEX`] per vertex and
//! [`BYTES_PER_FACE`] per face, an estimate of what reading and filling a mesh take.
//!
//! ```
//! use holefill::limits::{check_counts, parse_size};
//! assert_eq!(parse_size("2G").unwrap(), 2 << 30);
//! assert!(check_counts(1_000_000_000_000, 0, 0, 1 << 30).is_err());
//! assert!(check_counts(1000, 2000, 50_000, 1 << 30).is_ok());
//! ```

use crate::error::{Error, Result};

/// Bytes per vertex that reading and filling a mesh take at least (positions, the half-edge
/// view, the face index, patches): an estimate, not a measured peak (docs/HARDENING.md).
pub const BYTES_PER_VERTEX: u64 = 160;
/// Peak bytes per face, as [`BYTES_PER_VERTEX`].
pub const BYTES_PER_FACE: u64 = 160;

/// The most boundary edges of a hole that the fill takes on; a larger one is left open
/// with [`largest_hole_reason`]. The work grows faster than the loop (an annulus's inner
/// loop of 10,000 edges fills in 3.4 s, one of 20,000 in 22 s, one of 100,000 did not
/// finish in 300 s on the loaded 2-core test machine), so the limit keeps every fill
/// bounded (docs/HARDENING.md).
pub const LARGEST_HOLE_EDGES: usize = 20_000;

/// Why a hole of `edges` boundary edges above [`LARGEST_HOLE_EDGES`] is left open.
pub fn largest_hole_reason(edges: usize) -> String {
    format!(
        "{edges} boundary edges exceed the {LARGEST_HOLE_EDGES} that a fill takes on (the work grows faster than \
         the loop); fill it in parts or with another tool"
    )
}

/// Bytes of a size written as `123`, `512K`, `1.5G`, `2T` (powers of 1024).
///
/// ```
/// use holefill::limits::parse_size;
/// assert_eq!(parse_size("512K").unwrap(), 512 * 1024);
/// assert_eq!(parse_size("1.5G").unwrap(), 3 << 29);
/// assert!(parse_size("lots").is_err());
/// ```
pub fn parse_size(text: &str) -> Result<u64> {
    let t = text.trim();
    let (number, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((i, _)) => (&t[..i], t[i..].to_ascii_uppercase()),
        None => (t, String::new()),
    };
    let shift = match unit.trim_end_matches(['B', 'I']) {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => return Err(invalid(text)),
    };
    let value: f64 = number.trim().parse().map_err(|_| invalid(text))?;
    if !(value > 0.0) || !value.is_finite() || value * (1u64 << shift) as f64 >= u64::MAX as f64 {
        return Err(invalid(text));
    }
    Ok((value * (1u64 << shift) as f64) as u64)
}

fn invalid(text: &str) -> Error {
    Error::InvalidOption {
        name: "max_memory",
        reason: format!("'{text}' is not a size (a positive number of bytes, optionally with K, M, G or T)"),
    }
}

/// The limit in bytes: `HOLEFILL_MAX_MEMORY`, else the physical memory (16 GiB where it
/// cannot be read).
pub fn max_memory() -> Result<u64> {
    match std::env::var("HOLEFILL_MAX_MEMORY") {
        Ok(text) if !text.trim().is_empty() => parse_size(&text),
        _ => Ok(physical_memory().unwrap_or(16 << 30)),
    }
}

fn physical_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// A size for messages: `1.5 GiB`.
fn shown(bytes: f64) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < units.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{value:.0} {}", units[0])
    } else {
        format!("{value:.1} {}", units[unit])
    }
}

/// Refuses a file of `file_bytes` whose header announces `vertices` and `faces` when the
/// estimate of the memory they need exceeds `max_memory`.
pub fn check_counts(vertices: u64, faces: u64, file_bytes: u64, max_memory: u64) -> Result<()> {
    let needed = file_bytes as f64 + vertices as f64 * BYTES_PER_VERTEX as f64 + faces as f64 * BYTES_PER_FACE as f64;
    if needed > max_memory as f64 {
        return Err(Error::TooLarge(format!(
            "{vertices} vertices and {faces} faces would need about {}, above the memory limit of {} \
             (--max-memory or HOLEFILL_MAX_MEMORY)",
            shown(needed),
            shown(max_memory as f64)
        )));
    }
    Ok(())
}

/// Refuses a file larger than `max_memory` before it is read.
pub fn check_file_size(file_bytes: u64, max_memory: u64) -> Result<()> {
    if file_bytes > max_memory {
        return Err(Error::TooLarge(format!(
            "the file's {} exceed the memory limit of {} (--max-memory or HOLEFILL_MAX_MEMORY)",
            shown(file_bytes as f64),
            shown(max_memory as f64)
        )));
    }
    Ok(())
}
