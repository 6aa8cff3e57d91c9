//! ASCII OFF and its variants `[ST][C][N]OFF`: vertex lines `x y z [nx ny nz] [colour]
//! [s t]`, face lines `k i1 .. ik [colour]` with 0-based indices, `#` comments. NOFF normals
//! become `normal`, COFF colours `color` (integers as uchar, otherwise float), STOFF texture
//! coordinates `uv`; face colours are not read.

use super::column::{write_f64, write_int, Column, ScalarType};
use super::text::{parse_f64, parse_i64, quote, tokens};
use super::{fail, triangulate_fans, Attributes, MeshFile, Parsed, Property};
use crate::error::Result;

/// `(texture, colour, normal)` of a header keyword such as `STCNOFF`, or `None`.
fn variant(keyword: &str) -> Option<(bool, bool, bool)> {
    let mut rest = keyword.strip_suffix("OFF")?;
    let mut take = |prefix: &str| {
        let found = rest.starts_with(prefix);
        if found {
            rest = &rest[prefix.len()..];
        }
        found
    };
    let flags = (take("ST"), take("C"), take("N"));
    rest.is_empty().then_some(flags)
}

fn is_integer(token: &[u8]) -> bool {
    let digits = token.strip_prefix(b"-").or_else(|| token.strip_prefix(b"+")).unwrap_or(token);
    !digits.is_empty() && digits.iter().all(u8::is_ascii_digit)
}

pub(crate) fn read(data: &[u8]) -> Result<Parsed> {
    if data.contains(&0) {
        return fail("contains binary data, not OFF text");
    }
    let mut lines = data
        .split(|&b| b == b'\n')
        .map(|raw| match raw.iter().position(|&b| b == b'#') {
            Some(cut) => &raw[..cut],
            None => raw,
        })
        .filter(|line| tokens(line).next().is_some());
    let Some(first) = lines.next() else { return fail("contains no OFF data") };
    let head: Vec<&[u8]> = tokens(first).collect();
    let keyword = String::from_utf8_lossy(head[0]).to_uppercase();
    let Some((texture, color, normal)) = variant(&keyword) else {
        if keyword.ends_with("OFF") {
            return fail(format!("unsupported OFF variant '{}'", String::from_utf8_lossy(head[0])));
        }
        return fail("not an OFF file (it does not start with 'OFF')");
    };
    if head.get(1).is_some_and(|t| t.eq_ignore_ascii_case(b"BINARY")) {
        return fail("binary OFF is not supported");
    }
    let counts_line: Vec<&[u8]> = if head.len() > 1 {
        head[1..].to_vec()
    } else {
        match lines.next() {
            Some(line) => tokens(line).collect(),
            None => return fail("OFF file has no counts line"),
        }
    };
    let count = |i: usize| counts_line.get(i).and_then(|t| parse_i64(t));
    let (Some(nv), Some(nf)) = (count(0), count(1)) else {
        return fail("bad OFF counts line (expected 'vertices faces edges')");
    };
    if nv < 0 || nf < 0 {
        return fail(format!("bad OFF counts {nv} {nf}"));
    }
    let (nv, nf) = (nv as usize, nf as usize);
    // nothing is reserved from the counts: a hostile header must not allocate
    let bound = data.len() / 2;
    let mut positions = Vec::with_capacity(nv.min(bound));
    let mut normals: Vec<f64> = Vec::new();
    let mut colors: Vec<&[u8]> = Vec::new();
    let mut color_width = 0usize;
    let mut uv: Vec<f64> = Vec::new();
    let mut toks: Vec<&[u8]> = Vec::new();
    for j in 0..nv {
        let Some(line) = lines.next() else {
            return fail(format!("file is truncated (expected {nv} vertices, got {j})"));
        };
        toks.clear();
        toks.extend(tokens(line));
        let value = |k: usize| toks.get(k).and_then(|t| parse_f64(t));
        let (Some(x), Some(y), Some(z)) = (value(0), value(1), value(2)) else {
            return fail(format!("bad vertex {j}: {}", quote(line)));
        };
        positions.push([x, y, z]);
        let mut at = 3;
        if normal {
            for k in 0..3 {
                normals.push(value(at + k).unwrap_or(0.0));
            }
            at += 3;
        }
        let extra = toks.len().saturating_sub(at + if texture { 2 } else { 0 });
        if color {
            if j == 0 {
                color_width = if extra >= 4 { 4 } else { 3 };
            }
            if extra >= color_width && color_width > 0 {
                colors.extend_from_slice(&toks[at..at + color_width]);
            } else {
                color_width = 0;
            }
            at += extra;
        }
        if texture {
            for k in 0..2 {
                uv.push(value(at + k).unwrap_or(0.0));
            }
        }
    }
    let mut counts = Vec::with_capacity(nf.min(bound));
    let mut flat: Vec<u32> = Vec::with_capacity(nf.min(bound).saturating_mul(3));
    for j in 0..nf {
        let Some(line) = lines.next() else {
            return fail(format!("file is truncated (expected {nf} faces, got {j})"));
        };
        toks.clear();
        toks.extend(tokens(line));
        let bad = || fail(format!("bad face {j}: {}", quote(line)));
        let Some(k) = toks.first().and_then(|t| parse_i64(t)) else { return bad() };
        if k < 0 || toks.len() < k as usize + 1 {
            return bad();
        }
        for t in &toks[1..=k as usize] {
            let Some(i) = parse_i64(t) else { return bad() };
            if i < 0 {
                return fail(format!("face {j} has a negative vertex index {i}"));
            }
            if i >= nv as i64 {
                return fail(format!("face {j} uses vertex index {i}, but there are only {nv} vertices"));
            }
            flat.push(i as u32);
        }
        counts.push(k as u32);
    }
    let mut triangles = Vec::with_capacity(flat.len() / 3);
    triangulate_fans(&flat, &counts, "face", &mut triangles, None, None)?;

    let mut attributes = Attributes::default();
    let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    if normal {
        attributes.vertex.push(Property { key: "normal".into(), names: names(&["nx", "ny", "nz"]), values: Column::F64(normals) });
    }
    if color && color_width > 0 {
        let integers = colors.iter().all(|t| is_integer(t));
        let mut values = Column::with_capacity(if integers { ScalarType::U8 } else { ScalarType::F64 }, colors.len());
        for t in &colors {
            values.push(parse_f64(t).unwrap_or(0.0));
        }
        let channel = ["red", "green", "blue", "alpha"];
        attributes.vertex.push(Property { key: "color".into(), names: names(&channel[..color_width]), values });
    }
    if texture {
        attributes.vertex.push(Property { key: "uv".into(), names: names(&["s", "t"]), values: Column::F64(uv) });
    }
    Ok(Parsed { positions, triangles, attributes })
}

pub(crate) fn write(file: &MeshFile) -> Vec<u8> {
    let mesh = &file.mesh;
    let a = &file.attributes;
    let normal = a.vertex_property("normal").filter(|p| p.width() == 3);
    let color = a.vertex_property("color").filter(|p| p.width() >= 3);
    let uv = a.vertex_property("uv").filter(|p| p.width() == 2);
    let mut out = Vec::with_capacity(mesh.positions.len() * 40 + mesh.triangles.len() * 20);
    let keyword = format!(
        "{}{}{}OFF\n",
        if uv.is_some() { "ST" } else { "" },
        if color.is_some() { "C" } else { "" },
        if normal.is_some() { "N" } else { "" }
    );
    out.extend_from_slice(keyword.as_bytes());
    out.extend_from_slice(format!("{} {} 0\n", mesh.positions.len(), mesh.triangles.len()).as_bytes());
    for (i, p) in mesh.positions.iter().enumerate() {
        write_f64(p[0], &mut out);
        for c in &p[1..] {
            out.push(b' ');
            write_f64(*c, &mut out);
        }
        for prop in [normal, color, uv].into_iter().flatten() {
            let w = prop.width();
            for k in 0..w {
                out.push(b' ');
                prop.values.write_text_f64(i * w + k, &mut out);
            }
        }
        out.push(b'\n');
    }
    for t in &mesh.triangles {
        out.push(b'3');
        for &v in t {
            out.push(b' ');
            write_int(v as i64, &mut out);
        }
        out.push(b'\n');
    }
    out
}
