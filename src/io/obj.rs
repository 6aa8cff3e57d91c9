//! Wavefront OBJ: `v` (with the `v x y z r g b` colour extension), `vt`, `vn` and `f`
//! lines; everything else (groups, materials, lines, smoothing) is ignored.
//!
//! Face corners may be `v`, `v/t`, `v/t/n` or `v//n`; positive indices are 1-based, negative
//! ones count back from the last element defined before the face line, a vertex index 0 is an
//! error; texture and normal indices that do not resolve leave the corner without one.
//! Texture coordinates stay per corner (`texcoords` + `corner_texcoords`); a vertex's normal
//! is the `vn` of the first corner that uses the vertex (zero where none does).

use super::column::{write_f64, write_int, Column};
use super::text::{parse_f64, parse_i64, quote, tokens};
use super::{fail, triangulate_fans, Attributes, MeshFile, Parsed, Property};
use crate::error::Result;

/// Joins lines ending in a backslash with the next one.
fn join_continuations(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len());
    let mut i = 0;
    while i < data.len() {
        if data[i] == b'\\' {
            if data.get(i + 1) == Some(&b'\n') {
                out.push(b' ');
                i += 2;
                continue;
            }
            if data.get(i + 1) == Some(&b'\r') && data.get(i + 2) == Some(&b'\n') {
                out.push(b' ');
                i += 3;
                continue;
            }
        }
        out.push(data[i]);
        i += 1;
    }
    out
}

/// One index of a face corner, resolved against the `defined` elements so far: 0-based,
/// or the error message's reason.
enum Index {
    Absent,
    At(i64),
}

fn corner_index(part: Option<&[u8]>, defined: usize, line: usize, text: &[u8]) -> Result<Index> {
    let part = match part {
        None | Some([]) => return Ok(Index::Absent),
        Some(p) => p,
    };
    let Some(value) = parse_i64(part) else {
        return fail(format!("bad face index at line {line}: {}", quote(text)));
    };
    if value == 0 {
        return fail(format!("face at line {line} uses index 0 (OBJ indices start at 1)"));
    }
    if value.unsigned_abs() >= 1 << 62 {
        return fail(format!("face at line {line} has an index out of range: {}", quote(text)));
    }
    Ok(Index::At(if value < 0 { defined as i64 + value } else { value - 1 }))
}

fn numbers<const N: usize>(toks: &[&[u8]]) -> Option<[f64; N]> {
    let mut out = [0.0; N];
    for k in 0..N {
        out[k] = parse_f64(toks.get(k)?)?;
    }
    Some(out)
}

pub(crate) fn read(data: &[u8]) -> Result<Parsed> {
    if data.contains(&0) {
        return fail("contains binary data, not OBJ text");
    }
    let joined;
    let data = if data.contains(&b'\\') {
        joined = join_continuations(data);
        &joined[..]
    } else {
        data
    };
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut colors: Vec<[f64; 3]> = Vec::new();
    let mut texcoords: Vec<[f64; 2]> = Vec::new();
    let mut normals: Vec<[f64; 3]> = Vec::new();
    // per polygon: its number of corners
    let mut counts: Vec<u32> = Vec::new();
    // per corner: the 0-based (possibly still out-of-range) indices, -1 where absent
    let mut corner_v: Vec<i64> = Vec::new();
    let mut corner_t: Vec<i64> = Vec::new();
    let mut corner_n: Vec<i64> = Vec::new();
    let mut any_texcoord = false;
    let mut any_normal = false;
    let mut seen_element = false;
    let mut toks: Vec<&[u8]> = Vec::with_capacity(16);
    for (number, raw) in data.split(|&b| b == b'\n').enumerate() {
        let line = number + 1;
        let content = match raw.iter().position(|&b| b == b'#') {
            Some(cut) => &raw[..cut],
            None => raw,
        };
        toks.clear();
        toks.extend(tokens(content));
        let Some((&head, rest)) = toks.split_first() else { continue };
        match head {
            b"v" => {
                seen_element = true;
                let Some(p) = numbers::<3>(rest) else {
                    return fail(format!("bad vertex at line {line}: {}", quote(raw)));
                };
                positions.push(p);
                // the colour extension: exactly six numbers
                if rest.len() == 6 && colors.len() + 1 == positions.len() {
                    if let Some(c) = numbers::<3>(&rest[3..]) {
                        colors.push(c);
                    }
                }
            }
            b"vt" => {
                let Some(u) = rest.first().and_then(|t| parse_f64(t)) else {
                    return fail(format!("bad texture coordinate at line {line}: {}", quote(raw)));
                };
                let v = match rest.get(1) {
                    None => 0.0,
                    Some(t) => match parse_f64(t) {
                        Some(v) => v,
                        None => return fail(format!("bad texture coordinate at line {line}: {}", quote(raw))),
                    },
                };
                texcoords.push([u, v]);
            }
            b"vn" => {
                let Some(n) = numbers::<3>(rest) else {
                    return fail(format!("bad normal at line {line}: {}", quote(raw)));
                };
                normals.push(n);
            }
            b"f" => {
                seen_element = true;
                if rest.len() < 3 {
                    return fail(format!("face at line {line} has fewer than 3 corners: {}", quote(raw)));
                }
                let j = counts.len();
                for corner in rest {
                    let mut parts = corner.split(|&b| b == b'/');
                    let v = match corner_index(parts.next(), positions.len(), line, raw)? {
                        Index::At(v) => v,
                        Index::Absent => return fail(format!("bad face index at line {line}: {}", quote(raw))),
                    };
                    if v < 0 {
                        let given = v - positions.len() as i64;
                        return fail(format!(
                            "face {j} has a relative index that reaches before the first vertex ({given} with {} vertices defined so far)",
                            positions.len()
                        ));
                    }
                    corner_v.push(v);
                    // texture and normal indices that do not resolve leave the corner without one
                    for (target, defined, any) in
                        [(&mut corner_t, texcoords.len(), &mut any_texcoord), (&mut corner_n, normals.len(), &mut any_normal)]
                    {
                        let index = match parts.next().and_then(parse_i64) {
                            Some(i) if i < 0 => defined as i64 + i,
                            Some(i) => i - 1,
                            None => -1,
                        };
                        target.push(index);
                        *any |= index >= 0;
                    }
                }
                counts.push(rest.len() as u32);
            }
            _ => {}
        }
    }
    if !seen_element {
        return fail("contains no OBJ vertex ('v') or face ('f') lines");
    }
    let nv = positions.len();
    let mut start = 0usize;
    for (j, &k) in counts.iter().enumerate() {
        let k = k as usize;
        for c in start..start + k {
            if corner_v[c] as usize >= nv {
                return fail(format!(
                    "face {j} uses vertex {} (1-based), but the file has only {nv} vertices",
                    corner_v[c] + 1
                ));
            }
        }
        start += k;
    }
    for (target, total) in [(&mut corner_t, texcoords.len()), (&mut corner_n, normals.len())] {
        for index in target.iter_mut().filter(|i| **i >= total as i64) {
            *index = -1;
        }
    }
    let any_texcoord = any_texcoord && corner_t.iter().any(|&i| i >= 0);
    let any_normal = any_normal && corner_n.iter().any(|&i| i >= 0);

    let flat: Vec<u32> = corner_v.iter().map(|&v| v as u32).collect();
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(flat.len() / 3);
    let mut triangle_corners: Vec<[u32; 3]> = Vec::new();
    let keep_corners = any_texcoord || any_normal;
    triangulate_fans(&flat, &counts, "face", &mut triangles, None, keep_corners.then_some(&mut triangle_corners))?;

    let mut attributes = Attributes::default();
    if !colors.is_empty() && colors.len() == nv {
        attributes.vertex.push(Property {
            key: "color".into(),
            names: vec!["red".into(), "green".into(), "blue".into()],
            values: Column::F64(colors.into_iter().flatten().collect()),
        });
    }
    if any_normal {
        let mut per_vertex = vec![[0.0f64; 3]; nv];
        let mut set = vec![false; nv];
        for (tri, corners) in triangles.iter().zip(&triangle_corners) {
            for k in 0..3 {
                let (v, n) = (tri[k] as usize, corner_n[corners[k] as usize]);
                if n >= 0 && !set[v] {
                    per_vertex[v] = normals[n as usize];
                    set[v] = true;
                }
            }
        }
        attributes.vertex.push(Property {
            key: "normal".into(),
            names: vec!["nx".into(), "ny".into(), "nz".into()],
            values: Column::F64(per_vertex.into_iter().flatten().collect()),
        });
    }
    if any_texcoord {
        attributes.corner_texcoords = triangle_corners.iter().map(|c| c.map(|c| corner_t[c as usize])).collect();
        attributes.texcoords = texcoords;
    }
    Ok(Parsed { positions, triangles, attributes })
}

/// A colour channel as a fraction of full intensity (OBJ colours are 0..1).
fn unit_color(values: &Column, i: usize) -> f64 {
    match values {
        Column::U8(v) => v[i] as f64 / 255.0,
        Column::U16(v) => v[i] as f64 / 65535.0,
        other => other.get(i),
    }
}

/// Appends `rows` lines `prefix values`.
fn write_rows(out: &mut Vec<u8>, prefix: &[u8], rows: usize, values: impl Fn(usize, &mut Vec<u8>)) {
    for i in 0..rows {
        out.extend_from_slice(prefix);
        values(i, out);
        out.push(b'\n');
    }
}

pub(crate) fn write(file: &MeshFile) -> Vec<u8> {
    let mesh = &file.mesh;
    let attributes = &file.attributes;
    let color = attributes.vertex_property("color").filter(|p| p.width() >= 3);
    let normal = attributes.vertex_property("normal").filter(|p| p.width() == 3);
    let uv = attributes.vertex_property("uv").filter(|p| p.width() == 2);
    let corners = !attributes.corner_texcoords.is_empty();
    let mut out = Vec::with_capacity(mesh.positions.len() * 40 + mesh.triangles.len() * 24);
    out.extend_from_slice(b"# written by holefill\n");
    for (i, p) in mesh.positions.iter().enumerate() {
        out.extend_from_slice(b"v");
        for c in p {
            out.push(b' ');
            write_f64(*c, &mut out);
        }
        if let Some(color) = color {
            let w = color.width();
            for k in 0..3 {
                out.push(b' ');
                write_f64(unit_color(&color.values, i * w + k), &mut out);
            }
        }
        out.push(b'\n');
    }
    if let Some(normal) = normal {
        write_rows(
            &mut out,
            b"vn",
            mesh.positions.len(),
            |i, out| {
                for k in 0..3 {
                    out.push(b' ');
                    normal.values.write_text_f64(i * 3 + k, out);
                }
            },
        );
    }
    if corners {
        let tc = &attributes.texcoords;
        write_rows(&mut out, b"vt", tc.len(), |i, out| {
            for k in 0..2 {
                out.push(b' ');
                write_f64(tc[i][k], out);
            }
        });
    } else if let Some(uv) = uv {
        write_rows(&mut out, b"vt", mesh.positions.len(), |i, out| {
            for k in 0..2 {
                out.push(b' ');
                uv.values.write_text_f64(i * 2 + k, out);
            }
        });
    }
    for (f, tri) in mesh.triangles.iter().enumerate() {
        out.push(b'f');
        let texcoord: Option<[i64; 3]> = if corners {
            Some(attributes.corner_texcoords[f]).filter(|c| c.iter().all(|&t| t >= 0))
        } else if uv.is_some() {
            Some(tri.map(|v| v as i64))
        } else {
            None
        };
        for k in 0..3 {
            out.push(b' ');
            write_int(tri[k] as i64 + 1, &mut out);
            match (texcoord, normal.is_some()) {
                (Some(t), with_normal) => {
                    out.push(b'/');
                    write_int(t[k] + 1, &mut out);
                    if with_normal {
                        out.push(b'/');
                        write_int(tri[k] as i64 + 1, &mut out);
                    }
                }
                (None, true) => {
                    out.extend_from_slice(b"//");
                    write_int(tri[k] as i64 + 1, &mut out);
                }
                (None, false) => {}
            }
        }
        out.push(b'\n');
    }
    out
}
