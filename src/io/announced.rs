//! What a mesh file announces in its header, before it is read: the counts the memory
//! guard ([`crate::limits::check_counts`]) weighs against the limit.

use super::Format;

/// The vertex and face counts that `data` announces: the header's (PLY, OFF), the
/// record count (binary STL; ASCII STL: its `facet`s), the `v` and `f` lines (OBJ).
/// Unreadable headers give `(0, 0)` (the reader then says what is wrong).
pub fn announced_counts(data: &[u8], format: Format) -> (u64, u64) {
    match format {
        Format::Ply => ply_counts(data),
        Format::Off => off_counts(data),
        Format::Stl => stl_counts(data),
        Format::Obj => obj_counts(data),
    }
}

fn ply_counts(data: &[u8]) -> (u64, u64) {
    let end = find(data, b"end_header").unwrap_or(data.len().min(1 << 16));
    let header = String::from_utf8_lossy(&data[..end]);
    let (mut vertices, mut faces) = (0u64, 0u64);
    for line in header.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if let ["element", name, count] = words[..] {
            let n: u64 = count.parse().unwrap_or(0);
            match name {
                "vertex" => vertices = vertices.saturating_add(n),
                "face" | "tristrips" => faces = faces.saturating_add(n),
                _ => {}
            }
        }
    }
    (vertices, faces)
}

fn off_counts(data: &[u8]) -> (u64, u64) {
    let head = String::from_utf8_lossy(&data[..data.len().min(1 << 12)]);
    let mut numbers = head
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(|l| l.split_whitespace())
        .skip_while(|w| w.chars().any(|c| c.is_ascii_alphabetic()))
        .map(|w| w.parse::<u64>().unwrap_or(0));
    (numbers.next().unwrap_or(0), numbers.next().unwrap_or(0))
}

fn stl_counts(data: &[u8]) -> (u64, u64) {
    let ascii = data.trim_ascii_start().starts_with(b"solid") && find(data, b"facet").is_some();
    let faces = if !ascii && data.len() >= 84 {
        u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as u64
    } else {
        count(data, b"endfacet")
    };
    (faces.saturating_mul(3), faces)
}

fn obj_counts(data: &[u8]) -> (u64, u64) {
    let (mut vertices, mut faces) = (0u64, 0u64);
    for line in data.split(|&b| b == b'\n') {
        match line.trim_ascii_start() {
            [b'v', b' ' | b'\t', ..] => vertices += 1,
            [b'f', b' ' | b'\t', ..] => faces += 1,
            _ => {}
        }
    }
    (vertices, faces)
}

fn find(data: &[u8], needle: &[u8]) -> Option<usize> {
    data.windows(needle.len()).position(|w| w == needle)
}

fn count(data: &[u8], needle: &[u8]) -> u64 {
    data.windows(needle.len()).filter(|w| *w == needle).count() as u64
}
