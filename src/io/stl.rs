//! STL, binary and ASCII. STL stores a soup of triangles: corners with bit-identical
//! positions (`-0.0` counted as `0.0`) are merged, numbered in order of first appearance; no
//! tolerance is applied. Facet normals are recomputed on writing; STL carries no attributes.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use super::column::write_f64;
use super::text::{parse_f64, tokens};
use super::{fail, Attributes, Parsed};
use crate::error::Result;
use crate::mesh::Mesh;

/// The 21 tokens of an ASCII facet; `None` where a number goes.
const FACET: [Option<&[u8]>; 21] = [
    Some(b"facet"),
    Some(b"normal"),
    None,
    None,
    None,
    Some(b"outer"),
    Some(b"loop"),
    Some(b"vertex"),
    None,
    None,
    None,
    Some(b"vertex"),
    None,
    None,
    None,
    Some(b"vertex"),
    None,
    None,
    None,
    Some(b"endloop"),
    Some(b"endfacet"),
];
const XYZ: [usize; 9] = [8, 9, 10, 12, 13, 14, 16, 17, 18];

/// A multiply-rotate hash for the bit patterns of positions, cheaper than the default SipHash
/// (benches/io.rs measures the STL reader).
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }

    #[inline]
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(26) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }

    #[inline]
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }
}

fn read_binary(data: &[u8], count: usize) -> Vec<[f64; 3]> {
    let mut corners = Vec::with_capacity(count * 3);
    for record in data[84..].chunks_exact(50).take(count) {
        for k in 0..3 {
            let at = 12 + 12 * k;
            let c = |i: usize| {
                let b = &record[at + 4 * i..at + 4 * i + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64
            };
            corners.push([c(0), c(1), c(2)]);
        }
    }
    corners
}

fn read_ascii(data: &[u8]) -> Result<Vec<[f64; 3]>> {
    let lowered = data.to_ascii_lowercase();
    let mut toks: Vec<&[u8]> = Vec::new();
    let mut has_end = false;
    for line in lowered.split(|&b| b == b'\n') {
        let mut words = tokens(line).peekable();
        match words.peek() {
            Some(w) if w.starts_with(b"endsolid") => has_end = true,
            Some(w) if w.starts_with(b"solid") => {}
            _ => toks.extend(words),
        }
    }
    if !has_end {
        let started = toks.iter().filter(|t| *t == b"facet").count();
        return fail(format!("file is truncated (no 'endsolid'; {started} facets started)"));
    }
    if toks.is_empty() {
        return fail("STL file contains no triangles");
    }
    let mut corners = Vec::with_capacity(toks.len() / 7);
    for (j, facet) in toks.chunks(21).enumerate() {
        let good = facet.len() == 21 && FACET.iter().zip(facet).all(|(word, t)| word.is_none_or(|w| w == *t));
        let values: Option<Vec<f64>> = if good { XYZ.iter().map(|&c| parse_f64(facet[c])).collect() } else { None };
        let Some(values) = values else {
            return fail(format!(
                "bad ASCII STL facet {j} (expected 'facet normal n n n', 'outer loop', 3 'vertex x y z' lines, 'endloop', 'endfacet')"
            ));
        };
        for k in 0..3 {
            corners.push([values[3 * k], values[3 * k + 1], values[3 * k + 2]]);
        }
    }
    Ok(corners)
}

pub(crate) fn read(data: &[u8]) -> Result<Parsed> {
    let mut corners = None;
    if data.len() >= 84 {
        let count = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as usize;
        if data.len() as u64 == 84 + 50 * count as u64 {
            if count == 0 {
                return fail("STL file contains no triangles");
            }
            corners = Some(read_binary(data, count));
        }
    }
    let corners = match corners {
        Some(c) => c,
        None => {
            let start = data.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(data.len());
            let text = &data[start..];
            if !text.get(..5).is_some_and(|s| s.eq_ignore_ascii_case(b"solid")) || data.contains(&0) {
                if data.len() >= 84 {
                    let count = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as usize;
                    let held = (data.len() - 84) / 50;
                    let why = if held < count { "truncated" } else { "corrupt" };
                    return fail(format!(
                        "binary STL is {why} or not an STL file (the header announces {count} triangles, the file holds {held}; not ASCII STL either)"
                    ));
                }
                return fail("not an STL file (too short for binary, not ASCII 'solid')");
            }
            read_ascii(text)?
        }
    };
    if let Some(bad) = corners.chunks(3).position(|t| !t.iter().flatten().all(|c| c.is_finite())) {
        return fail(format!("triangle {bad} has a non-finite coordinate"));
    }
    // weld bit-identical positions, numbered by first appearance
    let mut ids: HashMap<[u64; 3], u32, BuildHasherDefault<BitsHasher>> =
        HashMap::with_capacity_and_hasher(corners.len() / 2, Default::default());
    let mut positions = Vec::with_capacity(corners.len() / 2);
    let mut triangles = Vec::with_capacity(corners.len() / 3);
    for tri in corners.chunks_exact(3) {
        let mut t = [0u32; 3];
        for k in 0..3 {
            let p = tri[k].map(|c| c + 0.0);
            let next = positions.len() as u32;
            t[k] = *ids.entry(p.map(f64::to_bits)).or_insert_with(|| {
                positions.push(p);
                next
            });
        }
        triangles.push(t);
    }
    Ok(Parsed { positions, triangles, attributes: Attributes::default() })
}

fn unit_normal(mesh: &Mesh, t: [u32; 3]) -> [f64; 3] {
    let [a, b, c] = t.map(|v| mesh.point(v));
    let n = (b - a).cross(c - a);
    let length = n.length();
    if length > 0.0 { (n / length).to_array() } else { [0.0; 3] }
}

pub(crate) fn write(mesh: &Mesh, ascii: bool) -> Vec<u8> {
    if ascii {
        let mut out = Vec::with_capacity(mesh.triangles.len() * 250);
        out.extend_from_slice(b"solid holefill\n");
        let xyz = |out: &mut Vec<u8>, prefix: &[u8], p: [f64; 3]| {
            out.extend_from_slice(prefix);
            for c in p {
                out.push(b' ');
                write_f64(c, out);
            }
            out.push(b'\n');
        };
        for &t in &mesh.triangles {
            xyz(&mut out, b"facet normal", unit_normal(mesh, t));
            out.extend_from_slice(b"outer loop\n");
            for v in t {
                xyz(&mut out, b"vertex", mesh.positions[v as usize]);
            }
            out.extend_from_slice(b"endloop\nendfacet\n");
        }
        out.extend_from_slice(b"endsolid holefill\n");
        return out;
    }
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    let mut header = [b' '; 80];
    header[..20].copy_from_slice(b"written by holefill ");
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for &t in &mesh.triangles {
        for c in unit_normal(mesh, t) {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
        for v in t {
            for c in mesh.positions[v as usize] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}
